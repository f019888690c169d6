// Level-set union with OpenVDB: meshToLevelSet per part, csgUnion, volumeToMesh.
#include "solid/volumetric.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <cmath>
#include <mutex>
#include <string>

#include "core/error.h"
#include "eval/topology.h"

namespace anthesis::solid {

namespace {

bool clean(const core::TriangleMesh& m) {
  const eval::TopologyReport r = eval::analyze_topology(m, {.weld = true, .self_intersections = false});
  return r.closed() && r.edge_manifold() && r.vertex_manifold() && r.oriented() && r.degenerate_faces == 0;
}

/// The zero iso-surface, or a slightly outer one where the zero one pinches into non-manifold
/// edges or degenerate triangles (two parts meeting within a voxel).
core::TriangleMesh level_set_surface(const openvdb::FloatGrid& grid, double adaptivity) {
  const double voxel = grid.voxelSize()[0];
  core::TriangleMesh out;
  for (const auto& [iso, adapt] : {std::pair{0.0, adaptivity}, {0.0, 0.0}, {0.1 * voxel, 0.0}, {0.25 * voxel, 0.0}, {0.4 * voxel, 0.0}}) {
    if (adapt == 0.0 && iso == 0.0 && adaptivity == 0.0 && !out.empty()) continue;  // the first try was this one
    out = core::TriangleMesh{};
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, adapt);
    out.positions.reserve(points.size());
    for (const auto& p : points) out.positions.emplace_back(p.x(), p.y(), p.z());
    for (const auto& t : triangles) out.add_triangle(static_cast<int>(t.x()), static_cast<int>(t.y()), static_cast<int>(t.z()));
    for (const auto& q : quads) {
      // Split along the shorter diagonal.
      const int a = static_cast<int>(q[0]), b = static_cast<int>(q[1]), c = static_cast<int>(q[2]), d = static_cast<int>(q[3]);
      if ((out.positions[a] - out.positions[c]).squaredNorm() <= (out.positions[b] - out.positions[d]).squaredNorm()) {
        out.add_triangle(a, b, c);
        out.add_triangle(a, c, d);
      } else {
        out.add_triangle(a, b, d);
        out.add_triangle(b, c, d);
      }
    }
    if (out.volume() < 0.0) out.flip_orientation();
    if (clean(out)) break;
  }
  out.compute_normals();
  return out;
}

}  // namespace

core::TriangleMesh volumetric_union(const std::vector<core::TriangleMesh>& parts, double voxel, int max_voxels_across, double adaptivity) {
  if (!(voxel > 0.0) || !std::isfinite(voxel)) throw InputError("volumetric union: voxel size must be positive");
  core::Bounds all;
  for (const auto& p : parts) all.add(p.bounds());
  if (all.empty()) return {};
  if (all.max_extent() / voxel > max_voxels_across)
    throw InputError("volumetric union: " + std::to_string(static_cast<long>(all.max_extent() / voxel)) + " voxels across exceeds " +
                     std::to_string(max_voxels_across) + "; use a larger voxel");
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  const openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(voxel);
  openvdb::FloatGrid::Ptr acc;
  for (const auto& part : parts) {
    if (part.empty()) continue;
    std::vector<openvdb::Vec3s> pts;
    std::vector<openvdb::Vec3I> tris;
    pts.reserve(part.positions.size());
    for (const core::Vec3& p : part.positions) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));  // world space
    for (const core::Triangle& t : part.triangles)
      tris.emplace_back(static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2]));
    openvdb::FloatGrid::Ptr g = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xf, pts, tris, 3.0f);
    if (!acc)
      acc = g;
    else
      openvdb::tools::csgUnion(*acc, *g);
  }
  if (!acc) return {};
  return level_set_surface(*acc, adaptivity);
}

}  // namespace anthesis::solid
