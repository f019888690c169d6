// The repair ladder: what the checks found (core::Problems bits) chooses the step.
#include "solid/repair.h"

#include <algorithm>
#include <cmath>

#include "core/mesh_edges.h"
#include "core/self_intersection.h"
#include "solid/boolean.h"
#include "solid/cleanup.h"

namespace anthesis::solid::detail {

using core::TriangleMesh;
using core::Vec3;

namespace {

/// How far triangle `a` reaches through the plane of triangle `b`: the lesser of its corners'
/// greatest distances on either side (zero when it does not straddle the plane).
double straddle(const TriangleMesh& m, int a, int b) {
  const core::Triangle& ta = m.triangles[static_cast<size_t>(a)];
  const core::Triangle& tb = m.triangles[static_cast<size_t>(b)];
  const Vec3& q = m.positions[static_cast<size_t>(tb[0])];
  const Vec3 n = (m.positions[static_cast<size_t>(tb[1])] - q).cross(m.positions[static_cast<size_t>(tb[2])] - q);
  if (n.norm() <= 0.0) return 0.0;
  double above = 0.0, below = 0.0;
  for (int v : ta) {
    const double d = (m.positions[static_cast<size_t>(v)] - q).dot(n) / n.norm();
    above = std::max(above, d);
    below = std::max(below, -d);
  }
  return std::min(above, below);
}

/// Moves the corners of crossing triangles inward along their normals by a few float32 steps
/// at the model's size, rounds again, and repeats; true when no crossing is left. Crossings
/// deeper than all the rounds can move (a triangle through another, not two surfaces a
/// rounding apart) are left at once when `crossing` is given: false. `crossing` is then every
/// crossing pair of `m` (the final check has just found them, and CGAL's repair follows), so
/// the first round need not look for them again. The depth is how far one triangle reaches
/// through the other's plane, which overstates a shallow crossing of two large triangles: only
/// that last path, which has a repair behind it, gives up early.
bool nudge_apart(TriangleMesh& m, double diag, const std::vector<std::pair<int, int>>* crossing = nullptr) {
  constexpr int kRounds = 6;
  auto step_of = [&](int round) { return 4e-7 * diag * (round + 1); };
  double reach = 0.0;  // how far both triangles of a pair move apart over all the rounds
  for (int round = 0; round < kRounds; ++round) reach += 2.0 * step_of(round);
  // Only triangles at moved corners can cross anew: after the first full test, the rounds test
  // those against all.
  const std::vector<std::vector<int>> faces_at = core::vertex_faces(m);
  std::vector<int> suspects;
  bool full = true;  // a first scan that hit its limit leaves crossings unseen: scan all again
  for (int round = 0; round < kRounds; ++round) {
    const auto pairs = round == 0 && crossing ? *crossing
                       : full                 ? core::self_intersecting_pairs(m, 10000)
                                              : core::self_intersecting_pairs_of(m, suspects, 10000);
    if (pairs.empty()) return true;
    if (round == 0 && crossing)
      for (const auto& [a, b] : pairs)
        if (std::min(straddle(m, a, b), straddle(m, b, a)) > 2.0 * reach) return false;  // twice: float rounding moves corners too
    full = pairs.size() >= 10000 && !(round == 0 && crossing);
    m.compute_normals();
    std::vector<char> moved(m.positions.size(), 0);
    const double step = step_of(round);
    suspects.clear();
    for (const auto& [a, b] : pairs)
      for (int t : {a, b})
        for (int v : m.triangles[t])
          if (!moved[v]) {
            moved[v] = 1;
            m.positions[v] = (m.positions[v] - step * m.normals[v]).cast<float>().cast<double>();
            suspects.insert(suspects.end(), faces_at[v].begin(), faces_at[v].end());
          }
    std::sort(suspects.begin(), suspects.end());
    suspects.erase(std::unique(suspects.begin(), suspects.end()), suspects.end());
  }
  return (full ? core::self_intersecting_pairs(m, 1) : core::self_intersecting_pairs_of(m, suspects, 1)).empty();
}

}  // namespace

/// A level set's surface, which has far more triangles than the part it stands for, simplified
/// toward `target` triangles (CGAL's edge collapses, which keep it closed and manifold; twice
/// the target where the first result is not a clean operand) where that is one; else the
/// surface itself if it is one; else nothing. (meshoptimizer's simplifier, used before, left
/// non-manifold edges on 14 of 16 thickened crumpled petals even at four times the target.)
std::optional<TriangleMesh> simplified_operand(TriangleMesh surface, double target) {
  surface.normals.clear();
  for (double f : {1.0, 2.0}) {
    std::optional<TriangleMesh> simpler = simplify_closed(surface, static_cast<size_t>(f * target));
    if (simpler && is_boolean_operand(*simpler)) return simpler;
  }
  if (is_boolean_operand(surface)) return surface;
  return std::nullopt;
}

/// The mesh without its inward-facing shells: voids the parts enclose (a ring of stamens
/// closing over the pistil) are filled, as a print wants them.
TriangleMesh fill_voids(const TriangleMesh& m) {
  std::vector<TriangleMesh> comps = core::split_components(m);
  if (comps.size() < 2) return m;
  TriangleMesh out;
  for (const TriangleMesh& c : comps)
    if (c.volume() > 0.0) out.append(c);
  return out;
}

/// The mesh as STL and 3MF will hold it: voids filled, short edges collapsed (under 1e-6 of
/// the size), needles and caps flipped or collapsed, positions rounded to float32; callers
/// check it in that form.
TriangleMesh printable(const TriangleMesh& m, double diag) {
  TriangleMesh out = tidy_for_float32(fill_voids(m), 1e-6 * diag, 1e-4 * diag);
  for (Vec3& p : out.positions) p = p.cast<float>().cast<double>();
  return out;
}

/// The mesh without its components of less than `min_volume` (the largest always stays).
TriangleMesh drop_crumbs(const TriangleMesh& m, double min_volume, int& dropped) {
  std::vector<TriangleMesh> parts = core::split_components(m);
  if (parts.size() < 2) return m;
  size_t largest = 0;
  for (size_t i = 1; i < parts.size(); ++i)
    if (std::abs(parts[i].volume()) > std::abs(parts[largest].volume())) largest = i;
  TriangleMesh out;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i != largest && std::abs(parts[i].volume()) < min_volume) {
      ++dropped;
      continue;
    }
    out.append(parts[i]);
  }
  return out;
}

/// The checks a printer's solid must pass. With `crossing_free`, the caller has just shown that
/// no two triangles of `m` cross (nudge_apart tests every triangle it moved against all), and
/// the self-intersection search, the slow part, is left out unless welding changes the mesh.
Check check_solid(const TriangleMesh& m, bool crossing_free) {
  // The crossing pairs are kept for nudge_apart.
  TriangleMesh welded;
  welded.positions = m.positions;
  welded.triangles = m.triangles;
  Check c;
  c.crossing_of_input = welded.weld_exact() == 0;  // as analyze_topology judges it; the triangles keep their order
  if (!(crossing_free && c.crossing_of_input)) c.crossing = core::self_intersecting_pairs(welded, kMaxCrossingPairs);
  core::TopologyReport r = core::analyze_topology(welded, {.weld = false, .self_intersections = false});
  r.self_intersections = static_cast<int>(c.crossing.size());
  c.problems = r.problem_set(true);
  std::vector<std::string> p = r.problems(true);
  if (r.components != 1) {
    c.problems |= core::Problem::Components;
    p.push_back(std::to_string(r.components) + " components");
  }
  for (size_t i = 0; i < p.size(); ++i) c.why += (i ? "; " : "") + p[i];
  return c;
}

bool mend_operand(TriangleMesh& m, double diag, std::string& reason) {
  using core::Problem;
  core::Problems p = operand_problems(m);
  if (p.none()) return true;
  const std::string problem = operand_problem_text(p);  // the union's own, for the fallback's reason
  TriangleMesh base = m;
  auto adopt = [&](TriangleMesh r) {
    if (!is_boolean_operand(r)) return false;
    m = std::move(r);
    return true;
  };
  if (p.has(Problem::Degenerate)) {
    if (std::optional<TriangleMesh> fixed = remove_degenerate(base)) {
      base = printable(*fixed, diag);
      p = operand_problems(base);
      if (p.none()) {
        m = base;
        return true;
      }
    }
  }
  if (p.has(Problem::SelfIntersecting)) {
    TriangleMesh nudged = base;
    if (nudge_apart(nudged, diag) && adopt(std::move(nudged))) return true;
    // Near the crossings first, then the whole mesh (as in the final check).
    const std::vector<std::pair<int, int>> crossing = core::self_intersecting_pairs(base, kMaxLocalRepairPairs + 1);
    if (std::optional<TriangleMesh> fixed = remove_self_intersections(base, &crossing))
      if (adopt(printable(*fixed, diag))) return true;
    if (std::optional<TriangleMesh> fixed = remove_self_intersections(base))
      if (adopt(printable(*fixed, diag))) return true;
  }
  reason = "the union, rounded, is " + problem;
  return false;
}

Check mend_solid(TriangleMesh& m, double diag) {
  using core::Problem;
  Check c = check_solid(m);
  // A mended mesh takes the union's place only if it passes the check (or, its degenerate
  // faces removed, fails it only by crossings, which the steps below then mend).
  auto adopt = [&](TriangleMesh r, bool crossing_free = false) {
    const Check c2 = check_solid(r, crossing_free);
    if (c2.ok()) {
      m = std::move(r);
      c = c2;
    }
  };
  if (c.problems.has(Problem::Degenerate))
    if (std::optional<TriangleMesh> fixed = remove_degenerate(m)) {
      TriangleMesh r = printable(*fixed, diag);
      Check c2 = check_solid(r);
      // Flips that fold a needle through its neighbour leave crossings to the steps below;
      // any other problem stays with the union as it was.
      if (c2.ok() || c2.problems.only(Problem::SelfIntersecting)) {
        m = std::move(r);
        c = std::move(c2);
      }
    }
  if (c.problems.has(Problem::SelfIntersecting)) {
    // Rounding to float32 made surfaces that nearly touch (a closed bud) cross: first move the
    // crossing triangles' corners inward by a few float steps, else let CGAL cut out and
    // refill the crossing patches.
    TriangleMesh nudged = m;
    // The nudge tests every triangle it moves against all: the check need not search again,
    // unless the check's own search stopped at its limit.
    if (nudge_apart(nudged, diag, c.crossing_of_input ? &c.crossing : nullptr)) adopt(std::move(nudged), c.crossing.size() < kMaxCrossingPairs);
  }
  if (c.problems.has(Problem::SelfIntersecting)) {
    // Near the known crossings first; CGAL's success there speaks only for the triangles it
    // worked on, so a result the check refuses is followed by the repair of the whole.
    if (c.crossing_of_input)
      if (std::optional<TriangleMesh> fixed = remove_self_intersections(m, &c.crossing)) adopt(printable(*fixed, diag));
    if (!c.ok())
      if (std::optional<TriangleMesh> fixed = remove_self_intersections(m)) adopt(printable(*fixed, diag));
  }
  return c;
}

}  // namespace anthesis::solid::detail
