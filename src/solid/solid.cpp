#include "solid/solid.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/polyline.h"
#include "core/random.h"
#include "core/self_intersection.h"
#include "core/shapes.h"
#include "eval/topology.h"
#include "solid/boolean.h"
#include "solid/inflate.h"
#include "solid/volumetric.h"

namespace anthesis::solid {

using core::TriangleMesh;
using core::Vec3;
using flower::OrganKind;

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

namespace {

constexpr size_t kMaxExactPieces = 32;
constexpr size_t kMaxCrossingPairs = 1000000;  ///< where the final check's search stops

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

/// A capped cylinder of radius r from a (on the organ) to b (on its parent), reaching 1.5 r
/// back into the organ and 0.75 r on into the parent. Struts of neighbouring organs converge
/// inside the parent: reaching 1.5 r into it, the default flower's six petal struts crossed each
/// other and the pistil, and each took a layer of the union of its own (4,477 crossing
/// triangle pairs and 7 unions; now 4,020 and 6).
TriangleMesh strut(const Vec3& a, const Vec3& b, double r) {
  Vec3 dir = b - a;
  if (dir.norm() < 1e-12) dir = Vec3::UnitY();
  dir.normalize();
  core::Polyline axis;
  axis.points = {a - 1.5 * r * dir, b + 0.75 * r * dir};
  TriangleMesh m = core::sweep_tube(axis, {r}, {.segments = 12});
  TriangleMesh out;
  out.positions = m.positions;
  out.triangles = m.triangles;
  out.weld_exact();
  out.remove_unused_vertices();
  return out;
}

/// Struts that join every component of `m` but the largest to the nearest point of the
/// largest: the joins a person would make to keep a print in one piece.
std::vector<TriangleMesh> join_components(const TriangleMesh& m, double r) {
  std::vector<TriangleMesh> comps = core::split_components(m);
  if (comps.size() < 2) return {};
  std::vector<std::pair<double, size_t>> by_volume;
  for (size_t i = 0; i < comps.size(); ++i) by_volume.emplace_back(-std::abs(comps[i].volume()), i);
  std::sort(by_volume.begin(), by_volume.end());
  std::swap(comps[0], comps[by_volume.front().second]);  // the largest first
  std::vector<Vec3> queries;
  std::vector<size_t> owner;
  for (size_t i = 1; i < comps.size(); ++i) {
    const size_t step = std::max<size_t>(1, comps[i].positions.size() / 64);  // a sample of its vertices
    for (size_t v = 0; v < comps[i].positions.size(); v += step) {
      queries.push_back(comps[i].positions[v]);
      owner.push_back(i);
    }
  }
  const std::vector<Vec3> near = closest_points(comps.front(), queries);
  std::vector<double> best(comps.size(), std::numeric_limits<double>::infinity());
  std::vector<std::pair<Vec3, Vec3>> ends(comps.size());
  for (size_t q = 0; q < queries.size(); ++q) {
    const double d = (near[q] - queries[q]).norm();
    if (d < best[owner[q]]) best[owner[q]] = d, ends[owner[q]] = {queries[q], near[q]};
  }
  std::vector<TriangleMesh> out;
  for (size_t i = 1; i < comps.size(); ++i) out.push_back(strut(ends[i].first, ends[i].second, r));
  return out;
}

/// A small ball about a contact point, turned and shifted by a hair (seeded by `salt`) so that
/// none of its faces lines up with the surfaces it joins.
TriangleMesh contact_ball(const Vec3& c, double r, size_t salt) {
  core::Random rng(0x5eed + salt);
  const core::Quat q = core::Quat(Eigen::AngleAxisd(rng.uniform(0.0, 6.28), Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1.0).normalized()));
  const Vec3 shift = 1e-3 * r * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  TriangleMesh b = core::icosphere(r, 1);
  for (Vec3& p : b.positions) p = c + shift + q * p;
  return b;
}

/// Positions that vertices of two different parts share: where the parts would only touch.
std::vector<Vec3> shared_positions(const std::vector<TriangleMesh>& parts) {
  std::vector<std::pair<std::array<double, 3>, size_t>> keys;
  for (size_t i = 0; i < parts.size(); ++i)
    for (const Vec3& p : parts[i].positions) keys.push_back({{p.x(), p.y(), p.z()}, i});
  std::sort(keys.begin(), keys.end());
  std::vector<Vec3> out;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first && keys[i].second != keys[i - 1].second) {
      const Vec3 p(keys[i].first[0], keys[i].first[1], keys[i].first[2]);
      if (out.empty() || out.back() != p) out.push_back(p);
    }
  return out;
}

/// Positions held by more than one vertex of the mesh.
std::vector<Vec3> coincident_vertices(const TriangleMesh& m) {
  std::vector<std::pair<std::array<double, 3>, int>> keys(m.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) keys[i] = {{m.positions[i].x(), m.positions[i].y(), m.positions[i].z()}, static_cast<int>(i)};
  std::sort(keys.begin(), keys.end());
  std::vector<Vec3> out;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first && (out.empty() || (out.back() - m.positions[keys[i].second]).norm() > 0.0))
      out.push_back(m.positions[keys[i].second]);
  return out;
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

struct Check {
  bool ok = false;
  std::string why;
  std::vector<std::pair<int, int>> crossing;  ///< every pair of crossing triangles
  bool crossing_of_input = false;  ///< no vertices were welded: the pairs hold for the mesh as given
};

/// The checks a printer's solid must pass. With `crossing_free`, the caller has just shown that
/// no two triangles of `m` cross (nudge_apart tests every triangle it moved against all), and
/// the self-intersection search, the slow part, is left out unless welding changes the mesh.
Check check_solid(const TriangleMesh& m, bool crossing_free = false) {
  // The crossing pairs are kept for nudge_apart.
  TriangleMesh welded;
  welded.positions = m.positions;
  welded.triangles = m.triangles;
  Check c;
  c.crossing_of_input = welded.weld_exact() == 0;  // as analyze_topology judges it; the triangles keep their order
  if (!(crossing_free && c.crossing_of_input)) c.crossing = core::self_intersecting_pairs(welded, kMaxCrossingPairs);
  eval::TopologyReport r = eval::analyze_topology(welded, {.weld = false, .self_intersections = false});
  r.self_intersections = static_cast<int>(c.crossing.size());
  std::vector<std::string> p = r.problems(true);
  if (r.components != 1) p.push_back(std::to_string(r.components) + " components");
  c.ok = p.empty();
  for (size_t i = 0; i < p.size(); ++i) c.why += (i ? "; " : "") + p[i];
  return c;
}

}  // namespace

SolidResult make_solid(const flower::Plant& plant, const SolidOptions& opt) {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(opt.scale)) throw InputError("solid: scale must be positive");
  if (!(opt.min_thickness >= 0.0) || !std::isfinite(opt.min_thickness)) throw InputError("solid: min_thickness must be >= 0 mm");
  if (!positive(opt.inflation)) throw InputError("solid: inflation must be positive");
  if (!(opt.voxel >= 0.0) || !std::isfinite(opt.voxel)) throw InputError("solid: voxel must be >= 0 mm");
  if (plant.organs.empty()) throw InputError("solid: the plant has no organs");
  const double k = 1000.0 * opt.scale;  // metres to millimetres at print scale
  const core::Mat4 to_mm = core::Vec4(k, k, k, 1.0).asDiagonal();
  const double t = opt.min_thickness;

  // Each organ as closed pieces (mm).
  const size_t n = plant.organs.size();
  std::vector<std::vector<TriangleMesh>> pieces(n);
  SolidResult res;
  std::atomic<int> volumetric_organs{0};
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
      if (s.triangle_count() >= 4) pieces[i].push_back(std::move(s));
    }
    // Many small pieces (the florets of a capitulum) unite far faster, and as robustly, as
    // one level set; the organ then enters the exact union as one piece.
    if (pieces[i].size() > kMaxExactPieces) {
      core::Bounds b;
      for (const auto& p : pieces[i]) b.add(p.bounds());
      const double v = std::max(t > 0.0 ? t / 3.0 : 0.0, b.max_extent() / 600.0);
      TriangleMesh u = volumetric_union(pieces[i], v);  // adaptive meshing would be smaller but can self-intersect
      pieces[i] = core::split_components(u);
      // Shells facing inward are voids the pieces enclose: filled, as a print wants them.
      std::erase_if(pieces[i], [](const TriangleMesh& c) { return c.volume() <= 0.0; });
      volumetric_organs += 1;
    }
  });
  res.volumetric_organs = volumetric_organs.load();

  // Every organ must reach its parent; where it does not, a strut joins them.
  std::vector<TriangleMesh> struts;
  std::vector<TriangleMesh> joined(n);
  for (size_t i = 0; i < n; ++i) {
    TriangleMesh all;
    for (const auto& p : pieces[i]) all.append(p);
    joined[i] = std::move(all);
  }
  std::vector<std::optional<TriangleMesh>> strut_of(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    const int p = plant.organs[i].parent;
    if (p < 0 || joined[i].empty() || joined[p].empty()) return;
    if (solids_touch(joined[i], joined[p])) return;
    const Vec3 origin = (to_mm * plant.world_matrix(static_cast<int>(i)) * core::Vec4(0, 0, 0, 1)).head<3>();
    const Vec3 b = closest_point(joined[p], origin), a = closest_point(joined[i], b);
    strut_of[i] = strut(a, b, std::max(0.75 * t, 0.04 * joined[i].bounds().diagonal()));
  });
  for (auto& s : strut_of)
    if (s) {
      struts.push_back(std::move(*s));
      ++res.connectors;
    }

  // Each flower of an inflorescence is united on its own first (hierarchical union).
  // A receptacle in no named flower roots one of its own: a plant read from a glTF names no
  // flowers, and a scene may join such a plant to generated ones. A flower's organs hang from
  // its receptacle; in no flower, its dozens of organs counted as crowded stems and were united
  // as a balanced tree, at twice the time of the fold into the receptacle. (Parents come before
  // their children, so one pass reaches every organ.)
  std::vector<int> flower_of(n, -1);
  int flowers = 0;
  for (const flower::FlowerUnit& f : plant.inflorescence.flowers) {
    if (f.root >= 0 && f.root < static_cast<int>(n)) flower_of[static_cast<size_t>(f.root)] = flowers;
    ++flowers;
  }
  for (size_t i = 0; i < n; ++i) {
    if (flower_of[i] >= 0) continue;
    const int parent = plant.organs[i].parent;
    if (parent >= 0) flower_of[i] = flower_of[static_cast<size_t>(parent)];
    if (flower_of[i] < 0 && plant.organs[i].kind == OrganKind::Receptacle) flower_of[i] = flowers++;
  }
  std::vector<TriangleMesh> parts;
  std::vector<int> part_group;
  for (size_t i = 0; i < n; ++i)
    for (auto& p : pieces[i]) {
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
  const double all_diag = all_box.diagonal();
  if (!opt.force_volumetric) {
    // Every part must be a clean operand; one that is not is repaired (degenerate triangles
    // removed) or else remeshed alone as a level set, so one bad part does not send the whole
    // plant down the volumetric path.
    std::string why;
    std::vector<char> clean(parts.size(), 0);  // tested in parallel; the few that fail are mended in turn
    // Each part's corners on one grid of float32 steps: the exact union's rationals stay short
    // (a third less time for a flower; see operand_grid). A part that the grid spoils (a sliver
    // made degenerate) stays as it was: off the grid it costs only time.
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
    for (size_t pi = 0; pi < parts.size(); ++pi) {
      TriangleMesh& p = parts[pi];
      if (clean[pi] || is_boolean_operand(p, &why)) continue;
      if (std::optional<TriangleMesh> fixed = repair_operand(p)) {
        p = std::move(*fixed);
        why.clear();
        ++res.repaired;
        continue;
      }
      const double v = std::max(t > 0.0 ? t / 3.0 : 0.0, p.bounds().max_extent() / 300.0);
      if (std::optional<TriangleMesh> remeshed = simplified_operand(volumetric_union({p}, v), 4.0 * p.triangle_count())) {
        p = std::move(*remeshed);
        why.clear();
        ++res.repaired;
        continue;
      }
      break;
    }
    if (why.empty()) {
      for (const Vec3& c : shared_positions(parts)) {
        parts.push_back(contact_ball(c, std::max(0.5 * t, 1e-3 * all_diag), parts.size()));
        res.joins.append(parts.back());
        strut_joins.append(parts.back());
        ++res.contacts;
      }
      std::optional<TriangleMesh> u = exact_union_grouped(parts, part_group);
      if (u) *u = printable(*u, all_diag);
      // A further union takes the rounded mesh as an operand: only if it is a clean one.
      // Rounding can leave needles whose corners became collinear (CGAL's degenerate-face
      // removal flips or collapses them) or surfaces that nearly touch crossing (their corners
      // are nudged apart, else CGAL cuts out and refills the crossing patches); each mended
      // mesh is rounded and checked again. A flip can fold a needle through its neighbour:
      // the mesh without degenerate triangles goes on to the crossing steps (the bellflower
      // raceme's union, one crossing pair after its two needles were flipped, went down the
      // volumetric path: 984k triangles and 8.5 s).
      auto operand = [&](std::optional<TriangleMesh>& m) {
        if (!m) return false;
        std::string w;
        if (is_boolean_operand(*m, &w)) return true;
        const std::string problem = w;  // the union's own, for the fallback's reason
        TriangleMesh base = *m;
        auto adopt = [&](TriangleMesh r) {
          if (!is_boolean_operand(r, &w)) return false;
          *m = std::move(r);
          return true;
        };
        if (w.find("degenerate") != std::string::npos) {
          std::optional<TriangleMesh> fixed = remove_degenerate(base);
          if (fixed) {
            base = printable(*fixed, all_diag);
            if (adopt(base)) return true;
          }
        }
        if (w.find("self-intersecting") != std::string::npos) {
          TriangleMesh nudged = base;
          if (nudge_apart(nudged, all_diag) && adopt(std::move(nudged))) return true;
          // Near the crossings first, then the whole mesh (as in the final check below).
          const std::vector<std::pair<int, int>> crossing = core::self_intersecting_pairs(base, kMaxLocalRepairPairs + 1);
          if (std::optional<TriangleMesh> fixed = remove_self_intersections(base, &crossing))
            if (adopt(printable(*fixed, all_diag))) return true;
          if (std::optional<TriangleMesh> fixed = remove_self_intersections(base))
            if (adopt(printable(*fixed, all_diag))) return true;
        }
        res.fallback_reason = "the union, rounded, is " + problem;
        return false;
      };
      // Parts that touch in a single point (a stem's end on the pole of the receptacle) give
      // a union whose surface passes through that point twice: a ball there joins them.
      for (int round = 0; u && round < 3; ++round) {
        const std::vector<Vec3> contacts = coincident_vertices(*u);
        if (contacts.empty()) break;
        if (!operand(u)) {
          u.reset();
          break;
        }
        std::vector<TriangleMesh> balls = {std::move(*u)};
        for (const Vec3& c : contacts) {
          balls.push_back(contact_ball(c, std::max(0.5 * t, 1e-3 * all_diag), balls.size()));
          res.joins.append(balls.back());
        }
        res.contacts += static_cast<int>(contacts.size());
        u = exact_union_all(std::move(balls));
        if (u) *u = printable(*u, all_diag);
      }
      // Pieces that touch nothing (a floret above the disc, a lobe beside its style) are
      // joined to their nearest neighbour.
      for (int round = 0; u && round < 2; ++round) {
        std::vector<TriangleMesh> joins = join_components(*u, std::max(0.75 * t, 2e-3 * all_diag));
        if (joins.empty()) break;
        if (!operand(u)) {
          u.reset();
          break;
        }
        res.connectors += static_cast<int>(joins.size());
        for (const TriangleMesh& j : joins) res.joins.append(j);
        joins.insert(joins.begin(), std::move(*u));
        u = exact_union_all(std::move(joins));
        if (u) *u = printable(*u, all_diag);
      }
      if (u) {
        Check c = check_solid(*u);
        // A mended mesh takes the union's place only if it passes the check (or, its degenerate
        // faces removed, fails it only by crossings, which the steps below then mend).
        auto adopt = [&](TriangleMesh r, bool crossing_free = false) {
          const Check c2 = check_solid(r, crossing_free);
          if (c2.ok) {
            *u = std::move(r);
            c = c2;
          }
        };
        if (!c.ok && c.why.find("degenerate") != std::string::npos)
          if (std::optional<TriangleMesh> fixed = remove_degenerate(*u)) {
            TriangleMesh r = printable(*fixed, all_diag);
            Check c2 = check_solid(r);
            // Flips that fold a needle through its neighbour leave crossings to the steps below;
            // any other problem stays with the union as it was.
            const bool only_crossings = c2.why.find("; ") == std::string::npos && c2.why.find("self-intersecting") != std::string::npos;
            if (c2.ok || only_crossings) {
              *u = std::move(r);
              c = std::move(c2);
            }
          }
        if (!c.ok && c.why.find("self-intersecting") != std::string::npos) {
          // Rounding to float32 made surfaces that nearly touch (a closed bud) cross: first
          // move the crossing triangles' corners inward by a few float steps, else let CGAL
          // cut out and refill the crossing patches.
          TriangleMesh nudged = *u;
          // The nudge tests every triangle it moves against all: the check need not search
          // again, unless the check's own search stopped at its limit.
          if (nudge_apart(nudged, all_diag, c.crossing_of_input ? &c.crossing : nullptr))
            adopt(std::move(nudged), c.crossing.size() < kMaxCrossingPairs);
        }
        if (!c.ok && c.why.find("self-intersecting") != std::string::npos) {
          // Near the known crossings first; CGAL's success there speaks only for the triangles
          // it worked on, so a result the check refuses is followed by the repair of the whole.
          if (c.crossing_of_input)
            if (std::optional<TriangleMesh> fixed = remove_self_intersections(*u, &c.crossing)) adopt(printable(*fixed, all_diag));
          if (!c.ok)
            if (std::optional<TriangleMesh> fixed = remove_self_intersections(*u)) adopt(printable(*fixed, all_diag));
        }
        if (c.ok) {
          res.mesh = std::move(*u);
          res.mesh.compute_normals();
          res.method = "exact";
          return res;
        }
        res.fallback_reason = "exact union: " + c.why;
      } else if (res.fallback_reason.empty()) {
        res.fallback_reason = "exact union failed";
      }
    } else {
      res.fallback_reason = "a part is " + why;
    }
    if (!opt.volumetric_fallback) throw FormatError("solid: " + res.fallback_reason + " (volumetric fallback is off)");
  }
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
  res.mesh = printable(res.mesh, all_diag);
  res.method = "volumetric";
  res.voxel = voxel;
  const Check c = check_solid(res.mesh);
  if (!c.ok)
    throw FormatError("solid: " + (res.fallback_reason.empty() ? std::string() : res.fallback_reason + "; ") +
                      "the volumetric union is not a clean solid either: " + c.why);
  return res;
}

}  // namespace anthesis::solid
