#include "core/skinning.h"

#include <string>

#include "core/error.h"

namespace anthesis::core {

void skin(std::vector<Vec3>& positions, const std::vector<SkinWeights>& weights, const std::vector<BoneMotion>& bones) {
  if (weights.size() != positions.size())
    throw InputError("skin: " + std::to_string(weights.size()) + " weights for " + std::to_string(positions.size()) + " vertices");
  for (size_t i = 0; i < positions.size(); ++i) {
    const SkinWeights& w = weights[i];
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < w.count; ++k) {
      if (w.bone[k] < 0 || w.bone[k] >= static_cast<int>(bones.size()))
        throw InputError("skin: vertex " + std::to_string(i) + " uses bone " + std::to_string(w.bone[k]) + ", which does not exist");
      p += w.weight[k] * bones[w.bone[k]].apply(positions[i]);
    }
    positions[i] = p;
  }
}

}  // namespace anthesis::core
