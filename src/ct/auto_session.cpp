#include "ct/auto_session.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/polyline.h"
#include "core/error.h"
#include "ct/level_sets.h"
#include "ct/session_index.h"

namespace anthesis::ct {
namespace {

/// The border component of V_f reaching deepest into it (the stem's cut), as seed voxels.
std::vector<int64_t> stem_cut(const Preprocessed& pre) {
  const auto& d = pre.grid.dims;
  const auto on_border = [&](int64_t i, int64_t j, int64_t k) {
    return i == 0 || j == 0 || k == 0 || i == d[0] - 1 || j == d[1] - 1 || k == d[2] - 1;
  };
  std::vector<uint8_t> seen(static_cast<size_t>(pre.grid.voxel_count()), 0);
  std::vector<int64_t> best;
  float best_depth = -1;
  const auto border_foreground = [&](int64_t w) {
    return pre.in_foreground(w) && on_border(w % d[0], (w / d[0]) % d[1], w / (d[0] * d[1]));
  };
  for (int64_t k = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t i = 0; i < d[0]; ++i) {
        // Only the border's voxels: jump across the interior of a row.
        if (!on_border(i, j, k) && i == 1) i = d[0] - 1;
        const int64_t v = i + d[0] * (j + d[1] * k);
        if (!pre.in_foreground(v) || seen[static_cast<size_t>(v)]) continue;
        std::vector<int64_t> comp = flood_component(pre.grid, v, seen, border_foreground);
        float depth = 0;
        for (const int64_t u : comp) depth = std::max(depth, pre.boundary.data[static_cast<size_t>(u)]);
        if (depth > best_depth || (depth == best_depth && comp.size() > best.size())) best_depth = depth, best = std::move(comp);
      }
  return best;
}

/// A point for the session: the component's centroid when it lies on V_f, else its voxel
/// nearest the centroid (a bent tube's centroid may fall outside it). Millimetres.
Vec3 session_point(const Preprocessed& pre, const LevelComponent& c) {
  const Vec3 r = c.centroid.array().round().matrix();
  const auto& d = pre.grid.dims;
  const int64_t v = static_cast<int64_t>(r.x()) + d[0] * (static_cast<int64_t>(r.y()) + d[1] * static_cast<int64_t>(r.z()));
  const bool on = pre.inside(c.centroid) && pre.in_foreground(v);
  return pre.grid.point_of(on ? c.centroid : pre.centre(c.nearest_voxel));
}

/// `count` indices spread evenly over [a, b].
std::vector<size_t> spread_indices(size_t a, size_t b, int count) {
  std::vector<size_t> out;
  for (int q = 0; q < count; ++q) {
    const size_t i = a + static_cast<size_t>(std::lround(static_cast<double>(b - a) * q / std::max(1, count - 1)));
    if (out.empty() || out.back() != i) out.push_back(i);
  }
  return out;
}

double median_of(std::vector<double> x) {
  if (x.empty()) return 0.0;
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

/// A branch's path and what it looks like.
struct Branch {
  std::vector<int> path;     ///< components from the trunk outward, the longest way
  double compact = 0.0;      ///< the fraction of its sections that are discs
  size_t head_start = 0;     ///< the path index where the head begins (path.size(): none)
  bool shaft = false;
  int64_t detached_head = -1;  ///< a voxel of a head the foreground holds apart from the shaft
  Vec3 end = Vec3::Zero(), direction = Vec3::Zero();  ///< its far end and the way it runs there (index space)
};

/// Gives each shaft without a head the unreached blob nearest its far end (within
/// max_head_gap_mm, ahead of it).
void attach_detached_heads(const Preprocessed& pre, const LevelGraph& g, const AutoOptions& opt, std::vector<Branch>& pistils,
                           std::vector<Branch>& stamens) {
  std::vector<Branch*> shafts;
  for (auto* group : {&pistils, &stamens})
    for (Branch& b : *group) {
      if (b.head_start < b.path.size()) continue;  // its head is on it already
      const size_t n = b.path.size();
      b.end = g.components[static_cast<size_t>(b.path.back())].centroid;
      b.direction = (b.end - g.components[static_cast<size_t>(b.path[n > 6 ? n - 6 : 0])].centroid).normalized();
      shafts.push_back(&b);
    }
  if (shafts.empty()) return;
  const double max_gap = opt.max_head_gap_mm / pre.grid.spacing.mean();
  std::vector<uint8_t> seen(static_cast<size_t>(pre.grid.voxel_count()), 0);
  std::vector<double> best(shafts.size(), max_gap);
  for (int64_t v = 0; v < pre.grid.voxel_count(); ++v) {
    if (!pre.in_foreground(v) || seen[static_cast<size_t>(v)] || std::isfinite(g.distance[static_cast<size_t>(v)])) continue;
    const std::vector<int64_t> blob = flood_component(pre.grid, v, seen, [&](int64_t w) { return pre.in_foreground(w); });
    Vec3 centroid = Vec3::Zero();
    std::vector<double> gap(shafts.size(), std::numeric_limits<double>::infinity());
    for (const int64_t u : blob) {
      const Vec3 p = pre.centre(u);
      centroid += p;
      for (size_t s = 0; s < shafts.size(); ++s) gap[s] = std::min(gap[s], (p - shafts[s]->end).norm());
    }
    if (static_cast<int64_t>(blob.size()) < opt.min_head_voxels) continue;
    centroid /= static_cast<double>(blob.size());
    int64_t nearest = blob.front();
    for (const int64_t u : blob)
      if ((pre.centre(u) - centroid).squaredNorm() < (pre.centre(nearest) - centroid).squaredNorm()) nearest = u;
    for (size_t s = 0; s < shafts.size(); ++s) {
      const Vec3 ahead = centroid - shafts[s]->end;
      if (gap[s] >= best[s] || ahead.norm() < 1e-9 || ahead.normalized().dot(shafts[s]->direction) < std::cos(75.0 * std::numbers::pi / 180.0)) continue;
      best[s] = gap[s];
      shafts[s]->detached_head = nearest;
    }
  }
}

/// The seeds of the level sets: the stem's cut, or (a flower head alone, floating) its thickest
/// voxel, the receptacle's core.
std::vector<int64_t> level_seeds(const Preprocessed& pre, AutoSession& out, bool& from_border) {
  std::vector<int64_t> seeds = stem_cut(pre);
  from_border = !seeds.empty();
  if (from_border) return seeds;
  int64_t deepest = -1;
  for (int64_t v = 0; v < pre.grid.voxel_count(); ++v)
    if (pre.in_foreground(v) && (deepest < 0 || pre.boundary.data[static_cast<size_t>(v)] > pre.boundary.data[static_cast<size_t>(deepest)])) deepest = v;
  if (deepest < 0) throw InputError("ct auto: the volume has no foreground");
  out.notes.push_back("the foreground does not meet the volume's border: no stem cut, so no stem; the level sets start at the thickest voxel");
  return {deepest};
}

/// The auto mode's steps on one volume, sharing its level graph.
class Finder {
 public:
  Finder(const Preprocessed& p, const AutoOptions& o, AutoSession& result)
      : pre(p), opt(o), out(result), s(result.session), voxel(p.grid.spacing.mean()),
        // Single-voxel components kept: a filament one voxel thin crosses each band in one voxel.
        g(level_graph(p, level_seeds(p, result, from_border), 1.0, 1)), comps(g.components) {
    s.voxel_mm = voxel;
    s.threshold = pre.input_min + pre.threshold * (pre.input_max - pre.input_min) / 255.0;
    s.w_dist_mm = opt.w_dist_voxels * voxel;
    if (comps.empty()) throw InputError("ct auto: the foreground reached from the stem is empty");
    // Each component's height: the levels above it along its longest way out.
    height.assign(comps.size(), 1);
    for (size_t c = comps.size(); c-- > 0;)
      for (const int a : comps[c].above) height[c] = std::max(height[c], height[static_cast<size_t>(a)] + 1);
    min_levels = std::max(3, static_cast<int>(std::lround(opt.min_branch_mm / voxel / g.step)));
  }

  /// The trunk: at each branching, the long child nearest the last section and compact; the
  /// others are branches. The receptacle's top: where the last long branch leaves it (above, the
  /// trunk is a pistil).
  void trunk_and_top() {
    int start = g.by_level.front().front();
    for (const int c : g.by_level.front())
      if (comps[static_cast<size_t>(c)].voxels > comps[static_cast<size_t>(start)].voxels) start = c;
    trunk = {start};
    while (true) {
      const LevelComponent& c = comps[static_cast<size_t>(trunk.back())];
      int next = -1;
      // The child nearest the last section and itself compact: a ring of sheets joined at their
      // bases has its centroid on the axis as a pistil does, but spreads far wider.
      const auto cost = [&](int a) { return (comps[static_cast<size_t>(a)].centroid - c.centroid).norm() + comps[static_cast<size_t>(a)].spread[0]; };
      // At a section wider than the stem's (a receptacle), the trunk goes on only into a disc: it
      // ends where its long children all ring it (a capitulum's rays and florets), and they branch
      // off at its top. Elsewhere (a stem whose section breaks up in noise, a style ending in
      // stigma lobes) it goes on into the nearest.
      double stem_area = 0;
      for (size_t i = 0; i < std::min<size_t>(trunk.size(), 5); ++i) stem_area = std::max(stem_area, static_cast<double>(comps[static_cast<size_t>(trunk[i])].voxels));
      const bool wide = static_cast<double>(c.voxels) >= opt.area_jump * stem_area;
      for (const int a : c.above)
        if (height[static_cast<size_t>(a)] >= min_levels && (!wide || is_disc(a)) && (next < 0 || cost(a) < cost(next))) next = a;
      if (next < 0) {
        if (wide)
          for (const int a : c.above)
            if (height[static_cast<size_t>(a)] >= min_levels) branch_starts.emplace_back(trunk.size() - 1, a);
        break;
      }
      for (const int a : c.above)
        if (a != next && height[static_cast<size_t>(a)] >= min_levels) branch_starts.emplace_back(trunk.size() - 1, a);
      trunk.push_back(next);
    }
    top = trunk.size() - 1;
    if (!branch_starts.empty()) {
      top = 0;
      for (const auto& [at, c] : branch_starts) top = std::max(top, at);
    } else {
      out.notes.push_back("no organ branches off the stem: the receptacle's top is the foreground's far end");
    }
  }

  /// The frame at the top: b1 the trunk's direction below it, over 6 mm.
  void frame() {
    const size_t w = static_cast<size_t>(std::max(2, static_cast<int>(std::lround(3.0 / voxel))));
    // Below the top only: above it the trunk may run up a stamen.
    const size_t a = top > 2 * w ? top - 2 * w : 0, b = top;
    Vec3 mean = Vec3::Zero();
    for (size_t i = a; i <= b; ++i) mean += pre.grid.point_of(comps[static_cast<size_t>(trunk[i])].centroid);
    mean /= static_cast<double>(b - a + 1);
    Mat3 scatter = Mat3::Zero();
    for (size_t i = a; i <= b; ++i) {
      const Vec3 q = pre.grid.point_of(comps[static_cast<size_t>(trunk[i])].centroid) - mean;
      scatter += q * q.transpose();
    }
    Vec3 b1 = Eigen::SelfAdjointEigenSolver<Mat3>(scatter).eigenvectors().col(2);
    const Vec3 along = pre.grid.point_of(comps[static_cast<size_t>(trunk[b])].centroid) - pre.grid.point_of(comps[static_cast<size_t>(trunk[a])].centroid);
    if (along.norm() > 1e-9 && b - a >= 2) {
      if (b1.dot(along) < 0) b1 = -b1;
    } else {
      b1 = Vec3::UnitZ();
    }
    s.frame.receptacle_top = session_point(pre, comps[static_cast<size_t>(trunk[top])]);
    s.frame.b1 = b1.normalized();
    s.frame.b2 = s.frame.b1.unitOrthogonal();
    s.frame.b3 = s.frame.b1.cross(s.frame.b2);
  }

  /// The stem and receptacle: the trunk up to the top, split where its section jumps.
  void stem() {
    std::vector<double> stem_area;
    for (size_t i = 0; i <= std::max<size_t>(1, top / 5) && i < trunk.size(); ++i) stem_area.push_back(static_cast<double>(comps[static_cast<size_t>(trunk[i])].voxels));
    const double area = median_of(stem_area);
    size_t jump = top + 1;
    for (size_t i = 0; i <= top; ++i)
      if (static_cast<double>(comps[static_cast<size_t>(trunk[i])].voxels) > opt.area_jump * area) {
        jump = i;
        break;
      }
    if (top >= 2 && from_border) {
      for (const size_t i : spread_indices(0, top, opt.stem_points)) s.stem.control_points.push_back(session_point(pre, comps[static_cast<size_t>(trunk[i])]));
      s.stem.split = jump <= top ? std::clamp(static_cast<double>(jump) / static_cast<double>(top), 0.05, 0.95) : 0.5;
    }
    AutoOrgan stem{"stem", flower::OrganKind::Stem, 0.0, ""};
    stem.confidence = from_border ? (jump <= top ? 1.0 : 0.7) : 0.3;
    stem.basis = std::string(from_border ? "cut at the volume's border" : "no cut at the border") +
                 (jump <= top ? ", receptacle where the section grows " + std::to_string(opt.area_jump).substr(0, 3) + "x"
                              : ", no jump in section: split left at half");
    if (!s.stem.control_points.empty()) out.organs.push_back(stem);
  }

  /// A branch the longest way out of `c`.
  std::vector<int> follow(int c) const {
    std::vector<int> path;
    while (true) {
      path.push_back(c);
      int next = -1;
      for (const int a : comps[static_cast<size_t>(c)].above)
        if (next < 0 || height[static_cast<size_t>(a)] > height[static_cast<size_t>(next)]) next = a;
      if (next < 0) return path;
      c = next;
    }
  }

  /// A branch's sections: whether it is a shaft, and where its head starts.
  Branch describe(std::vector<int> path) const {
    Branch b;
    if (path.empty()) return b;  // not a shaft
    // A shaft that runs into a sheet (a filament touching a petal) ends there: at the first
    // three sections in a row that are not discs, past its first three (where it leaves the
    // organ it grew from, its sections may be irregular).
    for (size_t i = 3; i + 2 < path.size(); ++i)
      if (!is_disc(path[i]) && !is_disc(path[i + 1]) && !is_disc(path[i + 2])) {
        path.resize(i);
        break;
      }
    b.path = std::move(path);
    int compact = 0;
    std::vector<double> areas;
    for (const int c : b.path) {
      compact += is_disc(c);
      areas.push_back(static_cast<double>(comps[static_cast<size_t>(c)].voxels));
    }
    b.compact = compact / static_cast<double>(b.path.size());
    b.shaft = static_cast<int>(b.path.size()) >= min_levels && b.compact >= opt.compact_fraction;
    const double filament = median_of(std::vector<double>(areas.begin(), areas.begin() + static_cast<std::ptrdiff_t>(std::max<size_t>(1, areas.size() * 6 / 10))));
    b.head_start = b.path.size();
    for (size_t i = areas.size() * 4 / 10; i < areas.size(); ++i)
      if (areas[i] > opt.head_growth * filament) {
        b.head_start = i;
        break;
      }
    return b;
  }

  /// A branch as the session's shaft: control points along it, the head seed.
  flower::CtShaft to_shaft(const Branch& b) const {
    flower::CtShaft sh;
    const size_t end = std::max<size_t>(1, std::min(b.head_start, b.path.size() - 1));
    for (const size_t i : spread_indices(0, end, opt.shaft_points)) sh.control_points.push_back(session_point(pre, comps[static_cast<size_t>(b.path[i])]));
    if (b.detached_head >= 0) {
      sh.head_seeds.push_back(pre.grid.point_of(pre.centre(b.detached_head)));
      return sh;
    }
    size_t head = b.path.size() - 1;
    for (size_t i = b.head_start; i < b.path.size(); ++i)
      if (comps[static_cast<size_t>(b.path[i])].voxels > comps[static_cast<size_t>(b.path[head])].voxels) head = i;
    sh.head_seeds.push_back(pre.grid.point_of(pre.centre(comps[static_cast<size_t>(b.path[head])].nearest_voxel)));
    return sh;
  }

  AutoOrgan shaft_organ(const Branch& b, const std::string& name, flower::OrganKind kind) const {
    const bool head = b.head_start < b.path.size() || b.detached_head >= 0;
    AutoOrgan o{name, kind, b.compact * (head ? 1.0 : 0.8), ""};
    o.basis = std::to_string(static_cast<int>(std::lround(100 * b.compact))) + "% of its sections are discs, " +
              (b.detached_head >= 0 ? "its head a blob apart" : b.head_start < b.path.size() ? "a head where they grow" : "no head found (seeded at its end)");
    return o;
  }

  /// The pistil and stamens.
  void shafts() {
    // The pistil: the trunk above the receptacle, when it is a tube.
    std::vector<Branch> pistils, stamens;
    if (top + 1 < trunk.size()) {
      Branch pistil = describe(std::vector<int>(trunk.begin() + static_cast<std::ptrdiff_t>(top + 1), trunk.end()));
      if (pistil.shaft)
        pistils.push_back(std::move(pistil));
      else
        out.notes.push_back("the trunk above the receptacle is not a tube: no pistil");
    }
    // Stamens: long branches off the trunk, and off other branches above the receptacle (a
    // stamen whose base the level sets join to the petals' separates from them higher up),
    // whose sections stay discs. Where several such paths share sections, the longest stands; a
    // path that runs within the pistil's girth is a lobe of it (an ovary's, a stigma's).
    std::vector<int> starts;
    for (const auto& bs : branch_starts) starts.push_back(bs.second);
    std::vector<uint8_t> on_trunk(comps.size(), 0);
    for (const int c : trunk) on_trunk[static_cast<size_t>(c)] = 1;
    const int top_level = comps[static_cast<size_t>(trunk[top])].level;
    for (size_t p = 0; p < comps.size(); ++p) {
      if (on_trunk[p] || comps[p].level < top_level) continue;
      int main = -1;
      for (const int a : comps[p].above)
        if (main < 0 || height[static_cast<size_t>(a)] > height[static_cast<size_t>(main)]) main = a;
      for (const int a : comps[p].above)
        if (a != main && !on_trunk[static_cast<size_t>(a)] && height[static_cast<size_t>(a)] >= min_levels) starts.push_back(a);
    }
    const auto path_points = [&](const Branch& b) {
      std::vector<Vec3> pts;
      for (const int c : b.path) pts.push_back(comps[static_cast<size_t>(c)].centroid);
      return pts;
    };
    const auto girth = [&](const Branch& b) {  // the median cross-section radius, voxels
      std::vector<double> r;
      for (const int c : b.path) r.push_back(std::sqrt(static_cast<double>(comps[static_cast<size_t>(c)].voxels) / std::numbers::pi));
      return median_of(r);
    };
    const auto mean_distance = [&](const Branch& b, const std::vector<Vec3>& line) {
      double sum = 0;
      for (const int c : b.path) sum += core::distance_to_polyline(comps[static_cast<size_t>(c)].centroid, line);
      return sum / static_cast<double>(b.path.size());
    };
    std::vector<Branch> candidates;
    for (const int c : starts) {
      Branch b = describe(follow(c));
      if (b.shaft) candidates.push_back(std::move(b));
    }
    std::sort(candidates.begin(), candidates.end(), [](const Branch& a, const Branch& b) { return a.path.size() > b.path.size(); });
    std::vector<uint8_t> taken(comps.size(), 0);
    for (const Branch& b : pistils)
      for (const int c : b.path) taken[static_cast<size_t>(c)] = 1;
    for (Branch& b : candidates) {
      size_t shared = 0;
      for (const int c : b.path) shared += taken[static_cast<size_t>(c)];
      if (2 * shared > b.path.size()) continue;
      if (shared > 0) {
        // It joins a shaft already taken (two touching anthers): it ends where it meets it.
        const auto cut = std::find_if(b.path.begin(), b.path.end(), [&](int c) { return taken[static_cast<size_t>(c)] != 0; });
        if (cut == b.path.begin()) continue;
        b = describe(std::vector<int>(b.path.begin(), cut));
        if (!b.shaft) continue;
      }
      if (!pistils.empty() && mean_distance(b, path_points(pistils.front())) < 1.5 * girth(pistils.front()) + 1.0) continue;
      for (const int c : b.path) taken[static_cast<size_t>(c)] = 1;
      stamens.push_back(std::move(b));
    }
    choose_pistil(pistils, stamens);
    // Heads the level sets never reach: an anther or stigma on a filament too thin for the
    // foreground to hold whole is a blob of its own. The blob nearest a shaft's far end, ahead
    // of it, is its head.
    attach_detached_heads(pre, g, opt, pistils, stamens);
    for (const Branch& b : pistils) {
      s.pistils.push_back(to_shaft(b));
      out.organs.push_back(shaft_organ(b, shaft_name(s.pistils.back(), true, s.pistils.size() - 1), flower::OrganKind::Pistil));
    }
    for (const Branch& b : stamens) {
      s.stamens.push_back(to_shaft(b));
      out.organs.push_back(shaft_organ(b, shaft_name(s.stamens.back(), false, s.stamens.size() - 1), flower::OrganKind::Stamen));
    }
  }

  /// The pistil stands on the receptacle's axis: of the shafts, the one running most nearly along
  /// b1 (the trunk's continuation may have been a stamen, the pistil a branch).
  void choose_pistil(std::vector<Branch>& pistils, std::vector<Branch>& stamens) const {
    if (!pistils.empty() || !stamens.empty()) {
      const auto along = [&](const Branch& b) {
        const Vec3 d = comps[static_cast<size_t>(b.path.back())].centroid - comps[static_cast<size_t>(b.path.front())].centroid;
        return d.norm() > 0 ? pre.grid.direction * d.cwiseProduct(pre.grid.spacing) / (pre.grid.direction * d.cwiseProduct(pre.grid.spacing)).norm() : Vec3(Vec3::Zero());
      };
      int best = -1;  // -1: the trunk's
      double best_cos = pistils.empty() ? -2.0 : along(pistils.front()).dot(s.frame.b1);
      // With no pistil on the trunk, a stamen is the pistil only when it runs nearly along b1.
      if (pistils.empty()) best_cos = 0.8;
      for (size_t i = 0; i < stamens.size(); ++i)
        if (const double c = along(stamens[i]).dot(s.frame.b1); c > best_cos + 0.05) best_cos = c, best = static_cast<int>(i);
      if (best >= 0) {
        Branch chosen = std::move(stamens[static_cast<size_t>(best)]);
        stamens.erase(stamens.begin() + best);
        if (!pistils.empty()) stamens.insert(stamens.begin(), std::move(pistils.front()));
        pistils.assign(1, std::move(chosen));
      }
    }
  }

  /// The sheets, traced on sections.
  void sheets() {
    const ForegroundExtent extent = foreground_extent(pre, s.frame);
    out.upright = extent.upright;
    const TraceResult traced = trace_sheets(pre, s.frame, extent, opt.trace);
    for (const TracedSheet& t : traced.sheets) {
      flower::CtSheet sh;
      sh.kind = flower::OrganKind::Petal;
      sh.beam_curves = t.beams;
      sh.sheet_top_points = t.top_points;
      if (sh.beam_curves.empty()) continue;
      s.petals.push_back(std::move(sh));
      AutoOrgan o{sheet_name(s.petals.back(), s.petals.size() - 1), flower::OrganKind::Petal, t.confidence, ""};
      o.basis = "found on " + std::to_string(t.sections_found) + " of the " + std::to_string(t.last_section - t.first_section + 1) +
                " sections it spans, " + std::to_string(static_cast<int>(std::lround(100 * t.free_ends))) + "% of its arcs' ends free";
      out.organs.push_back(o);
    }
    if (traced.rings > 0)
      out.notes.push_back(std::to_string(traced.rings) + " of the sections cross a ring of sheets pressed edge to edge all round the axis; "
                          "what lies only in such rings (a calyx, a bud's petals) is not traced: click it in the studio");
    if (s.petals.empty()) out.notes.push_back("no sheet was traced on the " + std::string(out.upright ? "planar" : "spherical") + " sections");
  }

 private:
  const Preprocessed& pre;
  const AutoOptions& opt;
  AutoSession& out;
  flower::CtSession& s;
  double voxel;
  bool from_border = false;
  LevelGraph g;
  const std::vector<LevelComponent>& comps;
  std::vector<int> height;
  int min_levels = 3;
  std::vector<int> trunk;
  std::vector<std::pair<size_t, int>> branch_starts;  ///< (trunk index it leaves at, component)
  size_t top = 0;

  /// A disc: not much wider than a disc of its area, and round (a short arc of a sheet's tip is as
  /// small, but flat).
  bool is_disc(int c) const {
    const LevelComponent& lc = comps[static_cast<size_t>(c)];
    const double disc = 0.5 * std::sqrt(static_cast<double>(lc.voxels) / std::numbers::pi);
    return lc.spread[0] <= 1.0 || (lc.spread[0] <= std::max(2.0, opt.compact_ratio * disc) && lc.spread[1] >= opt.round_ratio * lc.spread[0]);
  }
};

}  // namespace

AutoSession auto_session(const Preprocessed& pre, const AutoOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  AutoSession out;
  Finder f(pre, opt, out);
  f.trunk_and_top();
  f.frame();
  f.stem();
  f.shafts();
  f.sheets();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace anthesis::ct
