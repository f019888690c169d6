// Any plant into one printable solid: the driver of the stages (organ pieces, joins, groups,
// the exact path and the volumetric path); the stages live in pieces, joins and repair.
#include "solid/solid.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/closest_point.h"
#include "core/mesh_edges.h"
#include "core/simplify.h"
#include "core/topology.h"
#include "solid/boolean.h"
#include "solid/cleanup.h"
#include "solid/joins.h"
#include "solid/pieces.h"
#include "solid/repair.h"
#include "solid/volumetric.h"

namespace anthesis::solid {

using core::TriangleMesh;
using core::Vec3;
using namespace detail;

core::TriangleMesh cap_holes(const TriangleMesh& mesh) {
  TriangleMesh m;
  m.positions = mesh.positions;
  m.triangles = mesh.triangles;
  for (const std::vector<int>& loop : core::boundary_loops(m)) {
    if (loop.size() < 3) continue;
    Vec3 c = Vec3::Zero();
    for (int v : loop) c += m.positions[v];
    const int ci = m.add_vertex(c / static_cast<double>(loop.size()));
    // The loop runs along its edges as their triangles traverse them; the cap runs back.
    for (size_t i = 0; i < loop.size(); ++i) m.add_triangle(loop[(i + 1) % loop.size()], loop[i], ci);
  }
  return m;
}

const core::OptionTable<SolidOptions>& solid_option_table() {
  using O = SolidOptions;
  static const core::OptionTable<O> table = {
      {"scale", &O::scale, 1e-4, 1e4, "", "Print scale (1 = life size; output in millimetres)"},
      {"min_thickness", &O::min_thickness, 0.05, 100.0, "mm", "Thinnest wall at print scale (a 0.4 mm nozzle prints about 0.8)"},
      {"inflation", &O::inflation, 0.01, 20.0, "", "Petal inflation ratio r (paper 002 Fig. 8)"},
      {"volumetric", &O::force_volumetric, 0, 0, "", "Use the level-set union instead of exact booleans"},
      {"voxel", &O::voxel, 0.0, 100.0, "mm", "Voxel size of the level-set union (default: a third of the min thickness)"},
      {"simplify_tolerance", &O::simplify_tolerance, -1.0, 100.0, "mm",
       "Largest deviation of the simplified level-set surface (default -1: half a voxel; 0: not simplified)"},
  };
  return table;
}

namespace {

/// What the stages after the organ pieces share.
struct Context {
  double wall;      ///< min_thickness, mm
  double diag;      ///< the diagonal of every part's box, mm
  core::Progress progress;
};

/// Every part made a clean operand: its corners snapped to one float32 grid (the exact union's
/// rationals stay short: a third less time for a flower; see operand_grid) where that keeps it
/// clean, else repaired (degenerate triangles removed), else remeshed alone as a level set, so
/// one bad part does not send the whole plant down the volumetric path. Returns the problem of
/// the first part no step makes clean, or "".
std::string make_operands(std::vector<TriangleMesh>& parts, const core::Bounds& all_box, double wall, SolidResult& res) {
  std::vector<char> clean(parts.size(), 0);  // tested in parallel; the few that fail are mended in turn
  // A part that the grid spoils (a sliver made degenerate) stays as it was: off the grid it
  // costs only time.
  const double grid = operand_grid(all_box);
  tbb::parallel_for(size_t{0}, parts.size(), [&](size_t i) {
    TriangleMesh snapped = parts[i];
    snap_to_grid(snapped, grid);
    if (is_boolean_operand(snapped)) {
      parts[i] = std::move(snapped);
      clean[i] = 1;
    } else {
      clean[i] = is_boolean_operand(parts[i]) ? 1 : 0;
    }
  });
  std::string why;
  for (size_t pi = 0; pi < parts.size(); ++pi) {
    TriangleMesh& p = parts[pi];
    if (clean[pi] || is_boolean_operand(p, &why)) continue;
    if (std::optional<TriangleMesh> fixed = repair_operand(p)) {
      p = std::move(*fixed);
      why.clear();
      ++res.repaired;
      continue;
    }
    const double v = std::max(wall > 0.0 ? wall / 3.0 : 0.0, p.bounds().max_extent() / 300.0);
    if (std::optional<TriangleMesh> remeshed = simplified_operand(volumetric_union({p}, v), 4.0 * p.triangle_count())) {
      p = std::move(*remeshed);
      why.clear();
      ++res.repaired;
      continue;
    }
    break;
  }
  return why;
}

/// Parts that touch in a single point (a stem's end on the pole of the receptacle) give a union
/// whose surface passes through that point twice: a ball there joins them. Then pieces that
/// touch nothing (a floret above the disc, a lobe beside its style) are joined to their nearest
/// neighbour. Each round unites the mended union with what it adds; nothing when a round fails.
std::optional<TriangleMesh> join_rounds(std::optional<TriangleMesh> u, const Context& ctx, SolidResult& res) {
  for (int round = 0; u && round < 3; ++round) {
    const std::vector<Vec3> contacts = coincident_vertices(*u);
    if (contacts.empty()) break;
    if (!mend_operand(*u, ctx.diag, res.fallback_reason)) return std::nullopt;
    std::vector<TriangleMesh> balls = {std::move(*u)};
    for (const Vec3& c : contacts) {
      balls.push_back(contact_ball(c, std::max(0.5 * ctx.wall, 1e-3 * ctx.diag), balls.size()));
      res.joins.append(balls.back());
    }
    res.contacts += static_cast<int>(contacts.size());
    u = exact_union_all(std::move(balls));
    if (u) *u = printable(*u, ctx.diag);
  }
  for (int round = 0; u && round < 2; ++round) {
    std::vector<TriangleMesh> joins = join_components(*u, std::max(0.75 * ctx.wall, 2e-3 * ctx.diag));
    if (joins.empty()) break;
    if (!mend_operand(*u, ctx.diag, res.fallback_reason)) return std::nullopt;
    res.connectors += static_cast<int>(joins.size());
    for (const TriangleMesh& j : joins) res.joins.append(j);
    joins.insert(joins.begin(), std::move(*u));
    u = exact_union_all(std::move(joins));
    if (u) *u = printable(*u, ctx.diag);
  }
  return u;
}

/// The exact path: clean operands, contact balls where parts share a corner, the grouped union
/// (each flower first), rounded as STL and 3MF hold it, the rounds of joins and the final
/// check with its repairs. True when `res.mesh` is the solid; else `res.fallback_reason` says
/// why. `parts` keeps the operands and balls made here, for the volumetric path.
bool exact_path(std::vector<TriangleMesh>& parts, const std::vector<int>& part_group, const core::Bounds& all_box, const Context& ctx,
                SolidResult& res, TriangleMesh& strut_joins) {
  const std::string why = make_operands(parts, all_box, ctx.wall, res);
  if (!why.empty()) {
    res.fallback_reason = "a part is " + why;
    return false;
  }
  ctx.progress.report(0.1);
  for (const Vec3& c : shared_positions(parts)) {
    parts.push_back(contact_ball(c, std::max(0.5 * ctx.wall, 1e-3 * ctx.diag), parts.size()));
    res.joins.append(parts.back());
    strut_joins.append(parts.back());
    ++res.contacts;
  }
  std::optional<TriangleMesh> u = exact_union_grouped(parts, part_group);
  ctx.progress.report(0.8);
  if (u) *u = printable(*u, ctx.diag);
  u = join_rounds(std::move(u), ctx, res);
  if (!u) {
    if (res.fallback_reason.empty()) res.fallback_reason = "exact union failed";
    return false;
  }
  ctx.progress.report(0.9);
  const Check c = mend_solid(*u, ctx.diag);
  if (!c.ok()) {
    res.fallback_reason = "exact union: " + c.why;
    return false;
  }
  res.mesh = std::move(*u);
  res.mesh.compute_normals();
  res.method = "exact";
  return true;
}

/// The volumetric path: every part as a level set, united, its crumbs dropped, pieces left
/// apart joined by struts. `res.failure` says why when even this is not a clean solid.
void volumetric_path(std::vector<TriangleMesh>& parts, const SolidOptions& opt, const Context& ctx, SolidResult& res,
                     const TriangleMesh& strut_joins) {
  const double t = ctx.wall;
  core::Bounds all;
  for (const auto& p : parts) all.add(p.bounds());
  double voxel = opt.voxel > 0.0 ? opt.voxel : std::max(t > 0.0 ? t / 3.0 : 0.0, all.max_extent() / 2000.0);
  if (voxel <= 0.0) voxel = all.max_extent() / 2000.0;
  // Crumbs smaller than a wall's cube (slivers of a sheet that the grid resolves as islands)
  // cannot print; they are dropped rather than each joined by a strut.
  const double crumb = std::max(t * t * t, std::pow(voxel, 3.0));
  res.joins = strut_joins;  // the exact rounds' balls and struts are not in this solid
  res.mesh = drop_crumbs(fill_voids(volumetric_union(parts, voxel)), crumb, res.dropped);
  for (int round = 0; round < 2; ++round) {
    std::vector<TriangleMesh> joins = join_components(res.mesh, std::max(0.75 * t, 2.0 * voxel));
    if (joins.empty()) break;
    res.connectors += static_cast<int>(joins.size());
    for (auto& j : joins) {
      res.joins.append(j);
      parts.push_back(std::move(j));
    }
    res.mesh = drop_crumbs(fill_voids(volumetric_union(parts, voxel)), crumb, res.dropped);
  }
  res.mesh = printable(res.mesh, ctx.diag);
  res.method = "volumetric";
  res.voxel = voxel;
  // A level set's surface has a vertex a voxel edge: far more triangles than its shape needs.
  // Simplified within the tolerance, and kept only when it is still a clean solid.
  const double tol = opt.simplify_tolerance < 0.0 ? 0.5 * voxel : opt.simplify_tolerance;
  if (tol > 0.0 && res.mesh.triangle_count() > 1000) {
    const double diag = res.mesh.bounds().diagonal();
    // meshoptimizer finds how far an error bound (half the tolerance, then a quarter) lets
    // the count fall; CGAL's edge collapse (quadric cost, link condition, bounded normal
    // change: it keeps the surface manifold) then makes that many triangles, and the result is
    // measured against the tolerance.
    core::SimplifyOptions so;
    so.ratio = 0.02;
    so.lock_border = false;
    const size_t pieces = core::split_components(res.mesh).size();
    for (const double share : {0.5, 0.25}) {
      so.max_error = share * tol / diag;
      const size_t target = static_cast<size_t>(core::simplify(res.mesh, so).mesh.triangle_count());
      if (target >= static_cast<size_t>(res.mesh.triangle_count())) break;
      std::optional<TriangleMesh> collapsed = simplify_closed(res.mesh, target);
      if (!collapsed) break;
      TriangleMesh simpler = printable(*collapsed, ctx.diag);
      simpler.normals.clear();
      if (!check_solid(simpler).ok() || core::split_components(simpler).size() != pieces) continue;
      // The bound is meshoptimizer's; what CGAL made is measured: every vertex of each surface
      // within the tolerance of the other.
      const core::SurfaceQuery to_simpler(simpler), to_level_set(res.mesh);
      const std::vector<double> d1 = to_simpler.distances(res.mesh.positions), d2 = to_level_set.distances(simpler.positions);
      const double dev = std::max(*std::max_element(d1.begin(), d1.end()), *std::max_element(d2.begin(), d2.end()));
      if (dev > tol) continue;
      res.simplified_within = dev;
      res.unsimplified_triangles = res.mesh.triangle_count();
      res.mesh = std::move(simpler);
      break;
    }
  }
  const Check c = check_solid(res.mesh);
  res.problems = c.problems;
  if (!c.ok())
    res.failure = (res.fallback_reason.empty() ? std::string() : res.fallback_reason + "; ") +
                  "the volumetric union is not a clean solid either: " + c.why;
}

}  // namespace

SolidResult make_solid(const flower::Plant& plant, const SolidOptions& opt) {
  core::check_options(opt, solid_option_table(), "solid: ");
  if (plant.organs.empty()) throw InputError("solid: the plant has no organs");
  const core::Progress progress(opt.progress);
  const double k = 1000.0 * opt.scale;  // metres to millimetres at print scale
  const core::Mat4 to_mm = core::Vec4(k, k, k, 1.0).asDiagonal();
  const double t = opt.min_thickness;

  // Each organ as closed pieces (mm).
  OrganPieces organs = organ_pieces(plant, opt, to_mm, progress.sub(0.0, 0.15));
  SolidResult res;
  res.volumetric_organs = organs.volumetric_organs;

  // Every organ must reach its parent; where it does not, a strut joins them.
  const size_t n = plant.organs.size();
  std::vector<TriangleMesh> joined(n);
  for (size_t i = 0; i < n; ++i)
    for (const auto& p : organs.pieces[i]) joined[i].append(p);
  std::vector<TriangleMesh> struts;
  for (auto& s : organ_struts(plant, joined, to_mm, t))
    if (s) {
      struts.push_back(std::move(*s));
      ++res.connectors;
    }
  progress.report(0.2);

  // Each flower of an inflorescence is united on its own first (hierarchical union).
  const std::vector<int> flower_of = flower_groups(plant);
  std::vector<TriangleMesh> parts;
  std::vector<int> part_group;
  for (size_t i = 0; i < n; ++i)
    for (auto& p : organs.pieces[i]) {
      parts.push_back(std::move(p));
      part_group.push_back(flower_of[i]);
    }
  if (parts.empty()) throw InputError("solid: no organ gives a closed piece (every mesh is empty or degenerate)");
  for (auto& s : struts) {
    res.joins.append(s);
    parts.push_back(std::move(s));
  }
  TriangleMesh strut_joins = res.joins;  // the joins that are parts: the volumetric path keeps them
  res.parts = static_cast<int>(parts.size());

  core::Bounds all_box;
  for (const auto& p : parts) all_box.add(p.bounds());
  const Context ctx{t, all_box.diagonal(), progress.sub(0.2, 1.0)};
  if (!opt.force_volumetric) {
    if (exact_path(parts, part_group, all_box, ctx, res, strut_joins)) {
      progress.report(1.0);
      return res;
    }
    if (!opt.volumetric_fallback) {
      res.failure = res.fallback_reason + " (volumetric fallback is off)";
      res.problems = core::Problem::Empty;  // the exact path left no mesh
      return res;
    }
  }
  volumetric_path(parts, opt, ctx, res, strut_joins);
  progress.report(1.0);
  return res;
}

}  // namespace anthesis::solid
