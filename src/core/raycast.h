#pragma once
/// Rays against a plant's surfaces (Embree): the first hit, with the organ, triangle and
/// geometric normal, and occlusion tests: the renderer, the simulated instruments and the
/// reconstruction pipelines cast rays through it. Embree stays inside raycast.cpp.
#include <memory>
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

struct RayHit {
  bool hit = false;
  double t = 0;              ///< distance along the (unit) direction
  int mesh = -1;             ///< index into the meshes the caster was built from
  int triangle = -1;
  double u = 0, v = 0;       ///< barycentric coordinates of the hit on the triangle
  Vec3 normal = Vec3::Zero();  ///< geometric normal, unit, as the triangle winds
};

class RayCaster {
 public:
  /// Meshes in one frame; empty meshes are allowed and never hit, nor are those `leave_out`
  /// marks (it is empty or one flag a mesh), which keep their indices.
  explicit RayCaster(const std::vector<TriangleMesh>& meshes, const std::vector<bool>& leave_out = {});
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// The first surface along origin + t dir, tnear < t < tfar; `dir` need not be unit, t is
  /// measured in units of |dir|.
  RayHit intersect(const Vec3& origin, const Vec3& dir, double tfar = 1e30, double tnear = 0.0) const;
  /// True when any surface lies along the ray between tnear and tfar.
  bool occluded(const Vec3& origin, const Vec3& dir, double tfar, double tnear = 0.0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthesis::core
