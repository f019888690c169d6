// Level sets with OpenVDB: meshToLevelSet, meshToUnsignedDistanceField, csgUnion, volumeToMesh.
#include "volume/level_set.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <mutex>
#include <string>

#include "core/error.h"

namespace anthesis::volume {

struct LevelSet::Impl {
  openvdb::FloatGrid::Ptr grid;
};

namespace {

void init_vdb() {
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
}

openvdb::math::Transform::Ptr grid_transform(const core::TriangleMesh& mesh, const LevelSetOptions& o, const char* what) {
  if (!(o.voxel > 0.0) || !std::isfinite(o.voxel)) throw InputError(std::string(what) + ": voxel size must be positive");
  if (!(o.half_band > 0.0) || !std::isfinite(o.half_band)) throw InputError(std::string(what) + ": the band must be positive");
  const core::Bounds all = mesh.bounds();
  if (!all.empty() && all.max_extent() / o.voxel > o.max_voxels_across)
    throw InputError(std::string(what) + ": " + std::to_string(static_cast<long>(all.max_extent() / o.voxel)) +
                     " voxels across exceeds " + std::to_string(o.max_voxels_across) + "; use a larger voxel");
  init_vdb();
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(o.voxel);
  if (o.origin != core::Vec3::Zero()) xf->postTranslate(openvdb::Vec3d(o.origin.x(), o.origin.y(), o.origin.z()));
  return xf;
}

void to_vdb(const core::TriangleMesh& m, std::vector<openvdb::Vec3s>& pts, std::vector<openvdb::Vec3I>& tris) {
  pts.reserve(m.positions.size());
  for (const core::Vec3& p : m.positions) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  tris.reserve(m.triangles.size());
  for (const core::Triangle& t : m.triangles) tris.emplace_back(static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2]));
}

}  // namespace

LevelSet::LevelSet(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LevelSet::LevelSet(LevelSet&&) noexcept = default;
LevelSet& LevelSet::operator=(LevelSet&&) noexcept = default;
LevelSet::~LevelSet() = default;

LevelSet LevelSet::signed_distance(const core::TriangleMesh& mesh, const LevelSetOptions& opt, const char* what) {
  const openvdb::math::Transform::Ptr xf = grid_transform(mesh, opt, what);
  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  to_vdb(mesh, pts, tris);
  auto impl = std::make_unique<Impl>();
  impl->grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xf, pts, tris, static_cast<float>(opt.half_band));
  return LevelSet(std::move(impl));
}

LevelSet LevelSet::unsigned_distance(const core::TriangleMesh& mesh, const LevelSetOptions& opt, const char* what) {
  const openvdb::math::Transform::Ptr xf = grid_transform(mesh, opt, what);
  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  to_vdb(mesh, pts, tris);
  auto impl = std::make_unique<Impl>();
  impl->grid = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xf, pts, tris, std::vector<openvdb::Vec4I>{},
                                                                                static_cast<float>(opt.half_band));
  return LevelSet(std::move(impl));
}

void LevelSet::unite(LevelSet&& other) { openvdb::tools::csgUnion(*impl_->grid, *other.impl_->grid); }

namespace {
/// OpenVDB's polygons as triangles, each quad split along its shorter diagonal.
core::TriangleMesh from_vdb(const std::vector<openvdb::Vec3s>& points, const std::vector<openvdb::Vec3I>& triangles,
                            const std::vector<openvdb::Vec4I>& quads) {
  core::TriangleMesh out;
  out.positions.reserve(points.size());
  for (const auto& p : points) out.positions.emplace_back(p.x(), p.y(), p.z());
  for (const auto& t : triangles) out.add_triangle(static_cast<int>(t.x()), static_cast<int>(t.y()), static_cast<int>(t.z()));
  for (const auto& q : quads) {
    const int a = static_cast<int>(q[0]), b = static_cast<int>(q[1]), c = static_cast<int>(q[2]), d = static_cast<int>(q[3]);
    if ((out.positions[a] - out.positions[c]).squaredNorm() <= (out.positions[b] - out.positions[d]).squaredNorm()) {
      out.add_triangle(a, b, c);
      out.add_triangle(a, c, d);
    } else {
      out.add_triangle(a, b, d);
      out.add_triangle(b, c, d);
    }
  }
  return out;
}
}  // namespace

core::TriangleMesh LevelSet::surface(double iso, double adaptivity) const {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*impl_->grid, points, triangles, quads, iso, adaptivity);
  return from_vdb(points, triangles, quads);
}

core::TriangleMesh iso_surface(const float* values, const std::array<int64_t, 3>& dims, double iso, float outside) {
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1 || values == nullptr)
    throw InputError("iso_surface: no values, or a grid of " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " +
                     std::to_string(dims[2]));
  if (dims[0] > INT32_MAX / 2 || dims[1] > INT32_MAX / 2 || dims[2] > INT32_MAX / 2) throw InputError("iso_surface: the grid is too large");
  init_vdb();
  // Values go straight into the tree: a registered ValueAccessor would instantiate the tree's
  // accessor registry here, and that copy, not libopenvdb's own, would then serve the library's
  // mesh-to-volume code (seen as a misaligned registry walk under the sanitizers).
  openvdb::FloatGrid grid(outside);
  openvdb::FloatTree& tree = grid.tree();
  size_t n = 0;
  for (int64_t k = 0; k < dims[2]; ++k)
    for (int64_t j = 0; j < dims[1]; ++j)
      for (int64_t i = 0; i < dims[0]; ++i, ++n)
        if (values[n] != outside) tree.setValue(openvdb::Coord(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)), values[n]);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, 0.0);
  return from_vdb(points, triangles, quads);
}

void LevelSet::for_each_in_band(const std::function<void(int, int, int, float)>& f) const {
  openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(impl_->grid->tree());
  leaves.foreach([&](const openvdb::FloatTree::LeafNodeType& leaf, size_t) {
    for (auto it = leaf.cbeginValueOn(); it; ++it) {
      const openvdb::Coord c = it.getCoord();
      f(c.x(), c.y(), c.z(), *it);
    }
  });
}

void LevelSet::for_each_in_box(const std::array<int64_t, 3>& lo, const std::array<int64_t, 3>& hi,
                               const std::function<void(int64_t, int64_t, int64_t, float)>& f) const {
  tbb::parallel_for(tbb::blocked_range<int64_t>(lo[2], hi[2] + 1), [&](const tbb::blocked_range<int64_t>& r) {
    auto acc = impl_->grid->getConstAccessor();
    for (int64_t k = r.begin(); k != r.end(); ++k)
      for (int64_t j = lo[1]; j <= hi[1]; ++j)
        for (int64_t i = lo[0]; i <= hi[0]; ++i)
          f(i, j, k, acc.getValue(openvdb::Coord(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k))));
  });
}

double LevelSet::voxel() const { return impl_->grid->voxelSize()[0]; }

}  // namespace anthesis::volume
