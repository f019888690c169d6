#pragma once
/// Narrow-band distance fields of triangle meshes and their iso-surfaces (OpenVDB, kept inside
/// level_set.cpp): a closed mesh's signed distance, any triangles' unsigned distance (a sheet,
/// open or crossing itself), unions, and meshes back from a field. Solids, the simulated CT and
/// the reconstruction pipelines share them. Lengths are the mesh's units.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>

#include "core/mesh.h"

namespace anthesis::volume {

struct LevelSetOptions {
  double voxel = 1.0;                            ///< voxel size, the mesh's units; positive
  core::Vec3 origin = core::Vec3::Zero();        ///< where voxel (0, 0, 0) sits
  double half_band = 3.0;                        ///< band each side of the surface, voxels
  int max_voxels_across = 4000;                  ///< a larger grid is refused (InputError)
};

class LevelSet {
 public:
  /// The signed distance of a closed, outward-oriented mesh: negative inside, and inside the
  /// band's reach the negative background. `what` names the caller in errors. Throws
  /// InputError for a voxel that is not positive or a mesh more than max_voxels_across wide.
  static LevelSet signed_distance(const core::TriangleMesh& mesh, const LevelSetOptions& opt, const char* what = "level set");
  /// The unsigned distance of any triangles, within the band.
  static LevelSet unsigned_distance(const core::TriangleMesh& mesh, const LevelSetOptions& opt, const char* what = "level set");

  LevelSet(LevelSet&&) noexcept;
  LevelSet& operator=(LevelSet&&) noexcept;
  ~LevelSet();

  /// This field becomes the union with `other` (the lesser signed distance; both signed and on
  /// the same voxel size).
  void unite(LevelSet&& other);
  /// The surface at distance `iso` as triangles (each of OpenVDB's quads split along its
  /// shorter diagonal), not yet oriented: callers orient by the sign of the volume.
  /// `adaptivity` in [0, 1] lets flat regions take larger polygons.
  core::TriangleMesh surface(double iso = 0.0, double adaptivity = 0.0) const;
  /// Calls `f(i, j, k, distance)` for every voxel held in the band, leaf by leaf on several
  /// threads (f must be safe for distinct voxels at once).
  void for_each_in_band(const std::function<void(int i, int j, int k, float distance)>& f) const;
  /// Calls `f(i, j, k, distance)` for every voxel of the box [lo, hi] (inclusive), slice by
  /// slice (k) on several threads; voxels outside the band give the (signed) background.
  void for_each_in_box(const std::array<int64_t, 3>& lo, const std::array<int64_t, 3>& hi,
                       const std::function<void(int64_t i, int64_t j, int64_t k, float distance)>& f) const;
  double voxel() const;

 private:
  struct Impl;
  explicit LevelSet(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The iso-surface at `iso` of a scalar field on a voxel grid (dims[0] * dims[1] * dims[2] values, i fastest) (marching cubes' job, done by
/// OpenVDB's volumeToMesh, quads split along the shorter diagonal), in the field's continuous
/// index space (voxel centres at integers). Voxels outside the grid count as `outside`. Not yet
/// oriented: callers orient by the sign of the volume.
core::TriangleMesh iso_surface(const float* values, const std::array<int64_t, 3>& dims, double iso, float outside = 0.0f);

}  // namespace anthesis::volume
