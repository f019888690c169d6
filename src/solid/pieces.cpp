// Each organ as closed pieces (paper 002, "Forming a solid shape"): sheets inflated (Fig. 8) or
// thickened as their own offset surface, shafts thickened to the wall and capped.
#include "solid/pieces.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/self_intersection.h"
#include "solid/inflate.h"
#include "solid/repair.h"
#include "solid/volumetric.h"

namespace anthesis::solid::detail {

using core::TriangleMesh;
using core::Vec3;
using flower::OrganKind;

namespace {

constexpr size_t kMaxExactPieces = 32;

/// Pushes the vertices of a tube that lie closer than r to its axis out to r. Only a piece
/// that runs along the axis is a tube of it: one three quarters of whose vertices have their
/// nearest axis point inside the axis, not at an end (an anther that a filament's axis enters
/// has half of them beyond the axis' end). A vertex within a thousandth of r of the axis is on
/// it (a cap's centre) and stays: read back from float32 (a glTF), a cap's centre lies a hair
/// off the axis end, and pushing it out to r in that hair's direction folded the cap through
/// the tube's side.
void thicken_about(TriangleMesh& m, const std::vector<Vec3>& axis, double r) {
  if (axis.size() < 2 || r <= 0.0) return;
  std::vector<Vec3> feet(m.positions.size());
  std::vector<double> dist(m.positions.size());
  size_t inside = 0;
  for (size_t k = 0; k < m.positions.size(); ++k) {
    const Vec3& p = m.positions[k];
    double best = std::numeric_limits<double>::infinity();
    bool interior = false;
    for (size_t i = 1; i < axis.size(); ++i) {
      const Vec3 ab = axis[i] - axis[i - 1];
      const double t = std::clamp((p - axis[i - 1]).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
      const Vec3 f = axis[i - 1] + t * ab;
      const double d = (p - f).norm();
      if (d < best) {
        best = d, feet[k] = f;
        interior = !((i == 1 && t <= 0.0) || (i + 1 == axis.size() && t >= 1.0));
      }
    }
    dist[k] = best;
    inside += interior ? 1 : 0;
  }
  if (4 * inside < 3 * m.positions.size()) return;
  for (size_t k = 0; k < m.positions.size(); ++k)
    if (dist[k] < r && dist[k] > 1e-3 * r) m.positions[k] = feet[k] + (m.positions[k] - feet[k]) * (r / dist[k]);
}

TriangleMesh positions_only(const TriangleMesh& m) {
  TriangleMesh out;
  out.positions = m.positions;
  out.triangles = m.triangles;
  out.weld_exact();
  std::erase_if(out.triangles, [](const core::Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; });
  out.remove_unused_vertices();
  return out;
}

}  // namespace

OrganPieces organ_pieces(const flower::Plant& plant, const SolidOptions& opt, const core::Mat4& to_mm, const core::Progress& progress) {
  const size_t n = plant.organs.size();
  const double t = opt.min_thickness;
  OrganPieces out;
  out.pieces.resize(n);
  std::atomic<int> volumetric_organs{0};
  std::atomic<size_t> done{0};
  // Organs are independent here: built in parallel.
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    const flower::Organ& o = plant.organs[i];
    if (o.mesh.empty()) return;
    const core::Mat4 w = to_mm * plant.world_matrix(static_cast<int>(i));
    TriangleMesh m = positions_only(o.mesh);
    m.transform(w);
    const bool shaft = o.kind == OrganKind::Stem || o.kind == OrganKind::Stamen || o.kind == OrganKind::Pistil;
    std::vector<Vec3> axis;
    if (shaft && t > 0.0 && o.skeleton)
      for (const Vec3& p : o.skeleton->points) axis.push_back((w * p.homogeneous()).head<3>());
    for (TriangleMesh& c : core::split_components(m)) {
      thicken_about(c, axis, 0.5 * t);
      const bool open = !core::boundary_loops(c).empty();
      TriangleMesh s;
      if (open && (flower::is_sheet(o.kind) || o.kind == OrganKind::Other)) {
        // A tightly curled sheet (a bud's petal) can fold through itself when thickened: thin
        // it (down to an eighth of the ratio, never below the wall) and smooth the directions
        // it is offset along until it does not.
        const std::pair<double, int> tries[] = {{1.0, 0}, {0.5, 0}, {0.5, 8}, {0.25, 32}, {0.125, 128}};
        bool crossing = true;
        for (const auto& [f, smooth] : tries) {
          s = inflate_sheet(c, {.ratio = opt.inflation * f, .smooth_iterations = 8, .min_thickness = t, .normal_smoothing = smooth});
          crossing = !core::self_intersecting_pairs(s, 1).empty();
          if (!crossing) break;
        }
        // A crumpled sheet crosses itself already, and no inflation clears it; remeshed as a
        // level set, the crossing inflation fell into dozens of crumbs and voids each (a rose
        // of random petals: 1,412 struts, 1.14M triangles, 176 s). The sheet's own offset
        // surface cannot: half as thick as Fig. 8's peak (diagonal / 40 x r a side), never
        // thinner than the wall, with 2.7 voxels across it (at 5.3, the same rose took 12 s
        // against 7 s, for the same look and distances). Where it cannot be made (a sheet of
        // one point), the crossing inflation stays and the operand test below remeshes it.
        const double h = std::max(0.5 * t, 0.5 * c.bounds().diagonal() / 40.0 * opt.inflation);
        if (crossing && h > 0.0) {
          const double v = std::max(0.75 * h, c.bounds().diagonal() / 1000.0);
          try {
            if (std::optional<TriangleMesh> shell = simplified_operand(thickened_sheet(c, h, v), 4.0 * s.triangle_count()))
              s = std::move(*shell);
          } catch (const InputError&) {
          }
        }
      } else {
        s = open ? cap_holes(c) : c;
      }
      if (s.volume() < 0.0) s.flip_orientation();
      if (s.triangle_count() >= 4) out.pieces[i].push_back(std::move(s));
    }
    // Many small pieces (the florets of a capitulum) unite far faster, and as robustly, as
    // one level set; the organ then enters the exact union as one piece.
    if (out.pieces[i].size() > kMaxExactPieces) {
      core::Bounds b;
      for (const auto& p : out.pieces[i]) b.add(p.bounds());
      const double v = std::max(t > 0.0 ? t / 3.0 : 0.0, b.max_extent() / 600.0);
      TriangleMesh u = volumetric_union(out.pieces[i], v);  // adaptive meshing would be smaller but can self-intersect
      out.pieces[i] = core::split_components(u);
      // Shells facing inward are voids the pieces enclose: filled, as a print wants them.
      std::erase_if(out.pieces[i], [](const TriangleMesh& c) { return c.volume() <= 0.0; });
      volumetric_organs += 1;
    }
    done += 1;
    progress.report(static_cast<double>(done.load()) / static_cast<double>(n));
  });
  out.volumetric_organs = volumetric_organs.load();
  return out;
}

}  // namespace anthesis::solid::detail
