#pragma once
/// Linear blend skinning: every vertex follows a weighted blend of a few bones' rigid motions.
#include <array>
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

/// A bone's motion from its rest pose: rest point `origin` goes to `target`, directions turn
/// by `rotation`.
struct BoneMotion {
  Vec3 origin = Vec3::Zero();
  Vec3 target = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 apply(const Vec3& p) const { return target + rotation * (p - origin); }
};

/// Up to four bones a vertex; weights of a vertex sum to 1.
struct SkinWeights {
  std::array<int, 4> bone{{0, 0, 0, 0}};
  std::array<double, 4> weight{{1, 0, 0, 0}};
  int count = 1;
};

/// p' = sum_i w_i * M_i(p) for every vertex (positions only; recompute normals after).
/// Throws InputError when a weight names a bone that does not exist.
void skin(std::vector<Vec3>& positions, const std::vector<SkinWeights>& weights, const std::vector<BoneMotion>& bones);

}  // namespace anthesis::core
