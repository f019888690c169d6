// Level-set unions and thickened sheets on volume::LevelSet: a signed distance per part, their
// union, its iso-surface.
#include "solid/volumetric.h"

#include <cmath>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/topology.h"
#include "volume/level_set.h"

namespace anthesis::solid {

namespace {

bool clean(const core::TriangleMesh& m) {
  const core::TopologyReport r = core::analyze_topology(m, {.weld = true, .self_intersections = false});
  return r.closed() && r.edge_manifold() && r.vertex_manifold() && r.oriented() && r.degenerate_faces == 0;
}

/// The zero iso-surface, or a slightly outer one where the zero one pinches into non-manifold
/// edges or degenerate triangles (two parts meeting within a voxel).
core::TriangleMesh level_set_surface(const volume::LevelSet& field, double adaptivity) {
  const double voxel = field.voxel();
  core::TriangleMesh out;
  for (const auto& [iso, adapt] : {std::pair{0.0, adaptivity}, {0.0, 0.0}, {0.1 * voxel, 0.0}, {0.25 * voxel, 0.0}, {0.4 * voxel, 0.0}}) {
    if (adapt == 0.0 && iso == 0.0 && adaptivity == 0.0 && !out.empty()) continue;  // the first try was this one
    out = field.surface(iso, adapt);
    if (out.volume() < 0.0) out.flip_orientation();
    if (clean(out)) break;
  }
  out.compute_normals();
  return out;
}

/// Throws InputError, naming `what`, for a voxel that is not positive or a box more than
/// `max_voxels_across` voxels wide.
void check_grid(const core::Bounds& all, double voxel, int max_voxels_across, const std::string& what) {
  if (!(voxel > 0.0) || !std::isfinite(voxel)) throw InputError(what + ": voxel size must be positive");
  if (all.max_extent() / voxel > max_voxels_across)
    throw InputError(what + ": " + std::to_string(static_cast<long>(all.max_extent() / voxel)) + " voxels across exceeds " +
                     std::to_string(max_voxels_across) + "; use a larger voxel");
}

}  // namespace

core::TriangleMesh thickened_sheet(const core::TriangleMesh& sheet, double half_thickness, double voxel, int max_voxels_across) {
  if (!(half_thickness > 0.0) || !std::isfinite(half_thickness)) throw InputError("thickened sheet: half thickness must be positive");
  if (sheet.empty()) return {};
  core::Bounds all = sheet.bounds();
  all.min.array() -= half_thickness;
  all.max.array() += half_thickness;
  check_grid(all, voxel, max_voxels_across, "thickened sheet");
  // The band reaches two voxels past the surface wanted.
  const volume::LevelSet field = volume::LevelSet::unsigned_distance(
      sheet, {.voxel = voxel, .half_band = half_thickness / voxel + 2.0, .max_voxels_across = max_voxels_across},
      "thickened sheet");
  const core::TriangleMesh out = field.surface(half_thickness, 0.0);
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
  check_grid(all, voxel, max_voxels_across, "volumetric union");
  std::optional<volume::LevelSet> acc;
  for (const auto& part : parts) {
    if (part.empty()) continue;
    volume::LevelSet g = volume::LevelSet::signed_distance(part, {.voxel = voxel, .max_voxels_across = max_voxels_across}, "volumetric union");
    if (!acc)
      acc = std::move(g);
    else
      acc->unite(std::move(g));
  }
  if (!acc) return {};
  return level_set_surface(*acc, adaptivity);
}

}  // namespace anthesis::solid
