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
#include "core/mesh_edges.h"
#include "eval/topology.h"

namespace anthesis::solid {

namespace {

bool clean(const core::TriangleMesh& m) {
  const eval::TopologyReport r = eval::analyze_topology(m, {.weld = true, .self_intersections = false});
  return r.closed() && r.edge_manifold() && r.vertex_manifold() && r.oriented() && r.degenerate_faces == 0;
}

/// OpenVDB's mesh (points, triangles, quads) as triangles, each quad split along its shorter
/// diagonal.
core::TriangleMesh from_vdb_mesh(const std::vector<openvdb::Vec3s>& points, const std::vector<openvdb::Vec3I>& triangles,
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

/// The zero iso-surface, or a slightly outer one where the zero one pinches into non-manifold
/// edges or degenerate triangles (two parts meeting within a voxel).
core::TriangleMesh level_set_surface(const openvdb::FloatGrid& grid, double adaptivity) {
  const double voxel = grid.voxelSize()[0];
  core::TriangleMesh out;
  for (const auto& [iso, adapt] : {std::pair{0.0, adaptivity}, {0.0, 0.0}, {0.1 * voxel, 0.0}, {0.25 * voxel, 0.0}, {0.4 * voxel, 0.0}}) {
    if (adapt == 0.0 && iso == 0.0 && adaptivity == 0.0 && !out.empty()) continue;  // the first try was this one
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, adapt);
    out = from_vdb_mesh(points, triangles, quads);
    if (out.volume() < 0.0) out.flip_orientation();
    if (clean(out)) break;
  }
  out.compute_normals();
  return out;
}

}  // namespace

namespace {
/// The grid's transform; `what` names the caller in errors.
openvdb::math::Transform::Ptr grid_transform(const core::Bounds& all, double voxel, int max_voxels_across, const std::string& what) {
  if (!(voxel > 0.0) || !std::isfinite(voxel)) throw InputError(what + ": voxel size must be positive");
  if (all.max_extent() / voxel > max_voxels_across)
    throw InputError(what + ": " + std::to_string(static_cast<long>(all.max_extent() / voxel)) + " voxels across exceeds " +
                     std::to_string(max_voxels_across) + "; use a larger voxel");
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  return openvdb::math::Transform::createLinearTransform(voxel);
}

void to_vdb(const core::TriangleMesh& part, std::vector<openvdb::Vec3s>& pts, std::vector<openvdb::Vec3I>& tris) {
  pts.reserve(part.positions.size());
  for (const core::Vec3& p : part.positions) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));  // world space
  for (const core::Triangle& t : part.triangles) tris.emplace_back(static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2]));
}
}  // namespace

core::TriangleMesh thickened_sheet(const core::TriangleMesh& sheet, double half_thickness, double voxel, int max_voxels_across) {
  if (!(half_thickness > 0.0) || !std::isfinite(half_thickness)) throw InputError("thickened sheet: half thickness must be positive");
  if (sheet.empty()) return {};
  core::Bounds all = sheet.bounds();
  all.min.array() -= half_thickness;
  all.max.array() += half_thickness;
  const openvdb::math::Transform::Ptr xf = grid_transform(all, voxel, max_voxels_across, "thickened sheet");
  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  to_vdb(sheet, pts, tris);
  // The band reaches two voxels past the surface wanted.
  const float band = static_cast<float>(half_thickness / voxel + 2.0);
  openvdb::FloatGrid::Ptr g =
      openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xf, pts, tris, std::vector<openvdb::Vec4I>{}, band);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*g, points, triangles, quads, half_thickness, 0.0);
  const core::TriangleMesh out = from_vdb_mesh(points, triangles, quads);
  // A distance field grows outward: the outer shell faces away from the sheet, and shells
  // of the other sense bound pockets the sheet encloses (filled, as a print wants them).
  std::vector<core::TriangleMesh> shells = core::split_components(out);
  core::TriangleMesh solid;
  double total = 0.0;
  for (const core::TriangleMesh& s : shells) total += s.volume();
  const bool flip = total < 0.0;  // OpenVDB's winding for values above the iso is inward
  for (core::TriangleMesh& s : shells) {
    if (flip) s.flip_orientation();
    if (s.volume() > 0.0) solid.append(s);
  }
  solid.compute_normals();
  return solid;
}

core::TriangleMesh volumetric_union(const std::vector<core::TriangleMesh>& parts, double voxel, int max_voxels_across, double adaptivity) {
  if (!(voxel > 0.0) || !std::isfinite(voxel)) throw InputError("volumetric union: voxel size must be positive");  // before an empty return
  core::Bounds all;
  for (const auto& p : parts) all.add(p.bounds());
  if (all.empty()) return {};
  const openvdb::math::Transform::Ptr xf = grid_transform(all, voxel, max_voxels_across, "volumetric union");
  openvdb::FloatGrid::Ptr acc;
  for (const auto& part : parts) {
    if (part.empty()) continue;
    std::vector<openvdb::Vec3s> pts;
    std::vector<openvdb::Vec3I> tris;
    to_vdb(part, pts, tris);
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
