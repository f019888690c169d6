#include "ct/sheet_tracing.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace anthesis::ct {
namespace {

/// A run of foreground samples along one column: a sheet's crossing (or a split part of two
/// pressed ones).
struct Run {
  int lo = 0, hi = 0;     ///< sample indices, inclusive
  double ridge = 0.0;     ///< the intensity-weighted centre, a continuous sample index
  bool bulk = false;      ///< too thick to be a sheet
  int arc = -1;           ///< the arc it belongs to
};

/// One section's columns of runs.
struct SectionRuns {
  double size = 0.0;                  ///< plane: height above the top along b1; sphere: radius (mm)
  std::vector<std::vector<Run>> columns;
};

/// A chain of runs linked across columns within a section.
struct Arc {
  int section = 0;
  std::vector<int> columns;           ///< in chain order (increasing azimuth, cyclic)
  std::vector<Vec3> ridge;            ///< mm, a point a column
  double length_mm = 0.0;
  double thickness = 0.0;             ///< mean run thickness, samples
  int free_ends = 0;                  ///< 0-2 ends that end in air
  int next = -1, prev = -1;           ///< the tracked arc on a later / earlier section
};

struct Geometry {
  Vec3 top, b1, b2, b3;
  bool upright = true;
  double sample_mm = 0.1;
  double max_polar = 0.0;  ///< radians
  int samples = 0;         ///< along a column
  /// The point (mm) of sample `t` of column `theta` on the section of size `s`.
  Vec3 point(double s, double theta, double t) const {
    const Vec3 out = std::cos(theta) * b2 + std::sin(theta) * b3;
    if (upright) return top + s * b1 + t * sample_mm * out;
    const double phi = t * sample_mm / s;
    return top + s * (std::cos(phi) * b1 + std::sin(phi) * out);
  }
};

/// Splits a run at the intensity dips between pressed sheets: interior minima of the profile
/// (smoothed over three samples) that fall `dip` below the maxima on both sides.
void split_at_dips(const std::vector<float>& profile, int lo, int hi, double dip, std::vector<Run>& out) {
  const auto value = [&](int t) {
    const float a = profile[static_cast<size_t>(std::max(lo, t - 1))], b = profile[static_cast<size_t>(t)],
                c = profile[static_cast<size_t>(std::min(hi, t + 1))];
    return (a + 2 * b + c) / 4.0f;
  };
  std::vector<int> cuts;
  int start = lo;
  for (int t = lo + 1; t < hi; ++t) {
    const float v = value(t);
    if (!(v <= value(t - 1) && v < value(t + 1))) continue;
    float left = 0, right = 0;
    for (int u = start; u < t; ++u) left = std::max(left, value(u));
    for (int u = t + 1; u <= hi; ++u) right = std::max(right, value(u));
    if (v < (1.0 - dip) * std::min(left, right)) cuts.push_back(t), start = t + 1;
  }
  cuts.push_back(hi + 1);
  // The parts between cuts; a cut's own sample, the dip's bottom, goes to neither.
  int a = lo;
  for (const int c : cuts) {
    const int end = std::min(c - 1, hi);
    if (end >= a) {
      Run r;
      r.lo = a, r.hi = end;
      double w = 0, s = 0;
      for (int u = a; u <= end; ++u) w += profile[static_cast<size_t>(u)], s += u * static_cast<double>(profile[static_cast<size_t>(u)]);
      r.ridge = w > 0 ? s / w : 0.5 * (a + end);
      out.push_back(r);
    }
    a = c + 1;
  }
}

int overlap(const Run& a, const Run& b) { return std::min(a.hi, b.hi) - std::max(a.lo, b.lo) + 1; }

/// Step 1: each section's runs, the sections sampled in parallel.
std::vector<SectionRuns> section_runs(const Preprocessed& pre, const Geometry& geo, const std::vector<double>& sizes, int columns,
                                      double reach, const TraceOptions& opt) {
  // Sample counts a column: the radial reach (planes) or the polar range at the section's radius.
  const auto samples_of = [&](double s) {
    return geo.upright ? static_cast<int>(std::ceil(reach / geo.sample_mm)) + 1 : static_cast<int>(std::ceil(s * geo.max_polar / geo.sample_mm)) + 1;
  };
  std::vector<SectionRuns> sections(sizes.size());
  tbb::parallel_for(size_t{0}, sizes.size(), [&](size_t k) {
    SectionRuns& sec = sections[k];
    sec.size = sizes[k];
    sec.columns.resize(static_cast<size_t>(columns));
    const int count = samples_of(sec.size);
    std::vector<float> profile(static_cast<size_t>(count));
    std::vector<uint8_t> fg(static_cast<size_t>(count));
    for (int c = 0; c < columns; ++c) {
      const double theta = 2 * std::numbers::pi * c / columns;
      for (int t = 0; t < count; ++t) {
        const Vec3 idx = pre.grid.index_of(geo.point(sec.size, theta, t));
        fg[static_cast<size_t>(t)] = 0;
        profile[static_cast<size_t>(t)] = 0;
        if (!pre.inside(idx)) continue;
        const auto& d = pre.grid.dims;
        const int64_t i = std::clamp<int64_t>(std::llround(idx.x()), 0, d[0] - 1), j = std::clamp<int64_t>(std::llround(idx.y()), 0, d[1] - 1),
                      kk = std::clamp<int64_t>(std::llround(idx.z()), 0, d[2] - 1);
        fg[static_cast<size_t>(t)] = pre.foreground.data[static_cast<size_t>(i + d[0] * (j + d[1] * kk))];
        profile[static_cast<size_t>(t)] = static_cast<float>(pre.intensity.sample(idx));
      }
      for (int t = 0; t < count;) {
        if (!fg[static_cast<size_t>(t)]) {
          ++t;
          continue;
        }
        int e = t;
        while (e + 1 < count && fg[static_cast<size_t>(e + 1)]) ++e;
        split_at_dips(profile, t, e, opt.dip, sec.columns[static_cast<size_t>(c)]);
        t = e + 1;
      }
    }
  });
  return sections;
}

/// Step 2: the sheets' median thickness (samples; 0 when no run), and the runs too thick to be
/// one marked bulk.
double mark_bulk(std::vector<SectionRuns>& sections, const TraceOptions& opt) {
  // A run from a column's first sample crosses b1 itself (planes) or the pole (spheres): a
  // pistil or the receptacle, never a sheet, and left out of the median.
  std::vector<int> widths;
  for (const SectionRuns& sec : sections)
    for (const auto& col : sec.columns)
      for (const Run& r : col)
        if (r.lo > 0) widths.push_back(r.hi - r.lo + 1);
  if (widths.empty()) return 0.0;
  std::nth_element(widths.begin(), widths.begin() + static_cast<std::ptrdiff_t>(widths.size() / 2), widths.end());
  const double median = std::max(1, widths[widths.size() / 2]);
  for (SectionRuns& sec : sections)
    for (auto& col : sec.columns)
      for (Run& r : col) r.bulk = r.lo == 0 || r.hi - r.lo + 1 > opt.max_run_thickness * median;
  return median;
}

/// Step 3: arcs, runs linked across neighbouring columns (cyclic) where each is the other's best
/// overlap; a run whose best is taken by another ends its chain at a junction.
std::vector<Arc> section_arcs(std::vector<SectionRuns>& sections, const Geometry& geo, int columns, double min_arc_mm, int& rings) {
  std::vector<Arc> arcs;
  for (size_t k = 0; k < sections.size(); ++k) {
    SectionRuns& sec = sections[k];
    auto& cols = sec.columns;
    const auto best = [&](const Run& a, const std::vector<Run>& other) {
      int b = -1, score = 0;
      for (size_t q = 0; q < other.size(); ++q) {
        if (other[q].bulk) continue;
        const int o = overlap(a, other[q]);
        if (o > score) score = o, b = static_cast<int>(q);
      }
      return b;
    };
    // next[c][r]: the run of column c + 1 that run r links to; prev likewise.
    std::vector<std::vector<int>> next(static_cast<size_t>(columns)), prev(static_cast<size_t>(columns));
    for (int c = 0; c < columns; ++c) {
      next[static_cast<size_t>(c)].assign(cols[static_cast<size_t>(c)].size(), -1);
      prev[static_cast<size_t>(c)].assign(cols[static_cast<size_t>(c)].size(), -1);
    }
    for (int c = 0; c < columns; ++c) {
      const int d = (c + 1) % columns;
      auto& A = cols[static_cast<size_t>(c)];
      auto& B = cols[static_cast<size_t>(d)];
      for (size_t a = 0; a < A.size(); ++a) {
        if (A[a].bulk) continue;
        const int b = best(A[a], B);
        if (b >= 0 && best(B[static_cast<size_t>(b)], A) == static_cast<int>(a)) {
          next[static_cast<size_t>(c)][a] = b;
          prev[static_cast<size_t>(d)][static_cast<size_t>(b)] = static_cast<int>(a);
        }
      }
    }
    const auto touches = [&](const Run& r, int c) {  // any run (bulk too) of column c overlapping r
      for (const Run& o : cols[static_cast<size_t>((c + columns) % columns)])
        if (overlap(r, o) > 0) return true;
      return false;
    };
    const auto walk = [&](int c0, int r0) {
      Arc arc;
      arc.section = static_cast<int>(k);
      int c = c0, r = r0, last_r = r0;
      double thick = 0;
      while (true) {
        Run& run = cols[static_cast<size_t>(c)][static_cast<size_t>(r)];
        if (run.arc != -1) break;  // a closed ring, back at its start
        run.arc = static_cast<int>(arcs.size());
        last_r = r;
        arc.columns.push_back(c);
        arc.ridge.push_back(geo.point(sec.size, 2 * std::numbers::pi * c / columns, run.ridge));
        thick += run.hi - run.lo + 1;
        const int nr = next[static_cast<size_t>(c)][static_cast<size_t>(r)];
        if (nr < 0) break;
        c = (c + 1) % columns, r = nr;
      }
      const Run& first = cols[static_cast<size_t>(c0)][static_cast<size_t>(r0)];
      const Run& last = cols[static_cast<size_t>(arc.columns.back())][static_cast<size_t>(last_r)];
      arc.free_ends = !touches(first, c0 - 1) + !touches(last, arc.columns.back() + 1);
      arc.thickness = thick / static_cast<double>(arc.columns.size());
      for (size_t q = 1; q < arc.ridge.size(); ++q) arc.length_mm += (arc.ridge[q] - arc.ridge[q - 1]).norm();
      // A ring all the way round b1 is not one sheet but several pressed edge to edge (sepals
      // in a calyx, a bud's wrapped petals): with nothing to split it at, it is left out.
      const bool ring = static_cast<int>(arc.columns.size()) >= columns;
      if (ring) ++rings;
      if (arc.length_mm >= min_arc_mm && !ring) {
        arcs.push_back(std::move(arc));
      } else {
        // Too short to be a sheet: its runs go back to no arc.
        int cc = c0, rr = r0;
        for (size_t q = 0; q < arc.columns.size(); ++q) {
          cols[static_cast<size_t>(cc)][static_cast<size_t>(rr)].arc = -2;
          rr = next[static_cast<size_t>(cc)][static_cast<size_t>(rr)];
          cc = (cc + 1) % columns;
          if (rr < 0) break;
        }
      }
    };
    for (int c = 0; c < columns; ++c)
      for (size_t r = 0; r < cols[static_cast<size_t>(c)].size(); ++r)
        if (!cols[static_cast<size_t>(c)][r].bulk && prev[static_cast<size_t>(c)][r] < 0 && cols[static_cast<size_t>(c)][r].arc == -1)
          walk(c, static_cast<int>(r));
    for (int c = 0; c < columns; ++c)  // rings: every run has a predecessor
      for (size_t r = 0; r < cols[static_cast<size_t>(c)].size(); ++r)
        if (!cols[static_cast<size_t>(c)][r].bulk && cols[static_cast<size_t>(c)][r].arc == -1) walk(c, static_cast<int>(r));
  }
  return arcs;
}

/// Step 4: tracks, an arc continuing on the next section (or a later one, across a gap) in the
/// arc that shares most columns with it within the tolerance, when that is mutual.
void link_tracks(std::vector<Arc>& arcs, size_t section_count, int columns, double voxel, const TraceOptions& opt) {
  std::vector<std::vector<int>> by_section(section_count);
  for (size_t a = 0; a < arcs.size(); ++a) by_section[static_cast<size_t>(arcs[a].section)].push_back(static_cast<int>(a));
  const auto shared = [&](const Arc& a, const Arc& b, int gap) {
    const double tol = opt.track_tolerance * opt.section_step * gap * voxel;
    std::vector<int> at(static_cast<size_t>(columns), -1);
    for (size_t q = 0; q < b.columns.size(); ++q) at[static_cast<size_t>(b.columns[q])] = static_cast<int>(q);
    int count = 0;
    for (size_t q = 0; q < a.columns.size(); ++q) {
      const int p = at[static_cast<size_t>(a.columns[q])];
      if (p >= 0 && (a.ridge[q] - b.ridge[static_cast<size_t>(p)]).norm() <= tol) ++count;
    }
    return count;
  };
  for (int gap = 1; gap <= opt.max_gap; ++gap) {
    for (size_t k = 0; k + static_cast<size_t>(gap) < section_count; ++k) {
      const auto& A = by_section[k];
      const auto& B = by_section[k + static_cast<size_t>(gap)];
      const auto best = [&](int a, const std::vector<int>& other, bool forward) {
        int b = -1, score = 0;
        for (const int o : other) {
          if (forward ? arcs[static_cast<size_t>(o)].prev >= 0 : arcs[static_cast<size_t>(o)].next >= 0) continue;
          const int s = shared(arcs[static_cast<size_t>(a)], arcs[static_cast<size_t>(o)], gap);
          const int need = std::max<int>(3, static_cast<int>(0.25 * static_cast<double>(std::min(arcs[static_cast<size_t>(a)].columns.size(),
                                                                                         arcs[static_cast<size_t>(o)].columns.size()))));
          if (s >= need && s > score) score = s, b = o;
        }
        return b;
      };
      for (const int a : A) {
        if (arcs[static_cast<size_t>(a)].next >= 0) continue;
        const int b = best(a, B, true);
        if (b >= 0 && best(b, A, false) == a) arcs[static_cast<size_t>(a)].next = b, arcs[static_cast<size_t>(b)].prev = a;
      }
    }
  }
}

/// Step 5: the tracks, as lists of arcs, with those split in two for a few sections joined, and
/// the longest one's span.
std::vector<std::vector<int>> tracks_of(const std::vector<Arc>& arcs, double voxel, const TraceOptions& opt, int& longest) {
  std::vector<std::vector<int>> tracks;
  longest = 0;
  for (size_t a0 = 0; a0 < arcs.size(); ++a0) {
    if (arcs[a0].prev >= 0) continue;
    std::vector<int> track;
    for (int a = static_cast<int>(a0); a >= 0; a = arcs[static_cast<size_t>(a)].next) track.push_back(a);
    longest = std::max(longest, arcs[static_cast<size_t>(track.back())].section - arcs[static_cast<size_t>(track.front())].section + 1);
    tracks.push_back(std::move(track));
  }
  // A track that ends where another begins, their arcs touching on the sections they share
  // (a sheet whose arc split in two for a few sections), is one sheet: below the other's start
  // it keeps its own arcs.
  const auto first_of = [&](const std::vector<int>& t) { return arcs[static_cast<size_t>(t.front())].section; };
  const auto last_of = [&](const std::vector<int>& t) { return arcs[static_cast<size_t>(t.back())].section; };
  // Arcs touch when their ridges come within 2 voxels, plus the tracking tolerance for each
  // section between them.
  const auto touching = [&](const Arc& a, const Arc& b) {
    const double tol = (2.0 + opt.track_tolerance * opt.section_step * std::abs(a.section - b.section)) * voxel;
    for (const Vec3& p : a.ridge)
      for (const Vec3& q : b.ridge)
        if ((p - q).norm() <= tol) return true;
    return false;
  };
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < tracks.size() && !merged; ++i)
      for (size_t j = 0; j < tracks.size() && !merged; ++j) {
        auto& A = tracks[i];
        auto& B = tracks[j];
        if (i == j || A.empty() || B.empty() || first_of(A) >= first_of(B) || last_of(A) >= last_of(B) ||
            last_of(A) < first_of(B) - opt.max_gap)
          continue;
        const int common = last_of(A) - first_of(B) + 1;
        if (common > 0.2 * std::min(last_of(A) - first_of(A) + 1, last_of(B) - first_of(B) + 1)) continue;
        // A's last arc below B's start against B's first.
        int below = -1;
        for (const int a : A)
          if (arcs[static_cast<size_t>(a)].section < first_of(B)) below = a;
        if (below < 0 || !touching(arcs[static_cast<size_t>(below)], arcs[static_cast<size_t>(B.front())])) continue;
        std::vector<int> joined;
        for (const int a : A)
          if (arcs[static_cast<size_t>(a)].section < first_of(B)) joined.push_back(a);
        joined.insert(joined.end(), B.begin(), B.end());
        A = std::move(joined);
        B.clear();
        merged = true;
      }
  }
  std::erase_if(tracks, [](const std::vector<int>& t) { return t.empty(); });
  return tracks;
}

/// Step 6: a track as what the careful user clicks: beams from near its base to near its tip,
/// and its last section's ridge as the sheet-top point.
TracedSheet sheet_of(const std::vector<int>& track, const std::vector<Arc>& arcs, const std::vector<SectionRuns>& sections, const Geometry& geo,
                     const TraceOptions& opt) {
  TracedSheet sh;
  sh.first_section = arcs[static_cast<size_t>(track.front())].section;
  sh.last_section = arcs[static_cast<size_t>(track.back())].section;
  sh.sections_found = static_cast<int>(track.size());
  int free = 0;
  double thick = 0;
  for (const int a : track) free += arcs[static_cast<size_t>(a)].free_ends, thick += arcs[static_cast<size_t>(a)].thickness;
  sh.free_ends = free / (2.0 * static_cast<double>(track.size()));
  sh.mean_thickness_voxels = thick / static_cast<double>(track.size()) * opt.sample_step;
  const double found = sh.sections_found / static_cast<double>(sh.last_section - sh.first_section + 1);
  sh.confidence = found * (0.5 + 0.5 * sh.free_ends);
  // Beams from near the base to near the tip (as the synthetic careful user clicks them).
  const int nb = std::clamp(static_cast<int>(track.size()) / 3, opt.beams_min, opt.beams_max);
  std::vector<int> chosen;
  for (int b = 0; b < nb; ++b) {
    const double u = 0.15 + 0.7 * b / std::max(1, nb - 1);
    const double want = sh.first_section + u * (sh.last_section - sh.first_section);
    int pick = -1;
    for (const int a : track) {
      if (std::find(chosen.begin(), chosen.end(), a) != chosen.end()) continue;
      if (pick < 0 || std::abs(arcs[static_cast<size_t>(a)].section - want) < std::abs(arcs[static_cast<size_t>(pick)].section - want)) pick = a;
    }
    if (pick >= 0) chosen.push_back(pick);
  }
  std::sort(chosen.begin(), chosen.end(), [&](int x, int y) { return arcs[static_cast<size_t>(x)].section < arcs[static_cast<size_t>(y)].section; });
  for (const int a : chosen) {
    const Arc& arc = arcs[static_cast<size_t>(a)];
    flower::CtBeamCurve beam;
    const double s = sections[static_cast<size_t>(arc.section)].size;
    if (geo.upright) {
      beam.section.type = flower::CtSection::Type::Plane;
      beam.section.point = geo.top + s * geo.b1;
      beam.section.normal = geo.b1;
    } else {
      beam.section.type = flower::CtSection::Type::Ellipsoid;
      beam.section.point = geo.top;
      beam.section.radii = Vec3(s, s, s);
    }
    // Points along the arc at fractions of its length, a little inside its ends.
    std::vector<double> along(arc.ridge.size(), 0.0);
    for (size_t q = 1; q < arc.ridge.size(); ++q) along[q] = along[q - 1] + (arc.ridge[q] - arc.ridge[q - 1]).norm();
    for (int p = 0; p < opt.beam_points; ++p) {
      const double want = (0.05 + 0.9 * p / std::max(1, opt.beam_points - 1)) * along.back();
      const size_t q = static_cast<size_t>(std::lower_bound(along.begin(), along.end(), want) - along.begin());
      beam.points.push_back(arc.ridge[std::min(q, arc.ridge.size() - 1)]);
    }
    sh.beams.push_back(std::move(beam));
  }
  const Arc& last = arcs[static_cast<size_t>(track.back())];
  if (!chosen.empty() && last.section > arcs[static_cast<size_t>(chosen.back())].section) sh.top_points.push_back(last.ridge[last.ridge.size() / 2]);
  return sh;
}

}  // namespace

ForegroundExtent foreground_extent(const Preprocessed& pre, const flower::CtFrame& frame) {
  ForegroundExtent e;
  std::vector<double> heights, radial;
  const double voxel = pre.grid.spacing.mean();
  const Vec3 b1 = frame.b1.normalized();
  const int64_t n = pre.grid.voxel_count();
  const int64_t stride = std::max<int64_t>(1, pre.foreground_voxels / 200000);  // the percentiles' sample
  int64_t seen = 0;
  for (int64_t v = 0; v < n; ++v) {
    if (!pre.in_foreground(v)) continue;
    const Vec3 q = pre.grid.point_of(pre.centre(v)) - frame.receptacle_top;
    const double h = q.dot(b1), r = (q - h * b1).norm();
    e.rise = std::max(e.rise, h);
    e.radial = std::max(e.radial, r);
    e.reach = std::max(e.reach, q.norm());
    if (seen++ % stride != 0 || h < -2 * voxel) continue;
    heights.push_back(h);
    radial.push_back(r);
  }
  if (heights.size() < 10) return e;
  const auto pct = [](std::vector<double> x, double p) {
    const size_t k = static_cast<size_t>(p * static_cast<double>(x.size() - 1));
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
    return x[k];
  };
  e.upright = pct(heights, 0.95) - pct(heights, 0.05) > pct(radial, 0.95);
  return e;
}

TraceResult trace_sheets(const Preprocessed& pre, const flower::CtFrame& frame, const ForegroundExtent& extent, const TraceOptions& opt) {
  const bool upright = extent.upright;
  if (!(opt.section_step > 0) || !(opt.sample_step > 0) || opt.azimuth_samples < 8 || !(opt.max_polar_degrees > 0 && opt.max_polar_degrees <= 180))
    throw InputError("sheet tracing: the section step and sample step must be positive, the azimuth samples at least 8 and the polar range in (0, 180]");
  TraceResult result;
  result.upright = upright;
  const double voxel = pre.grid.spacing.mean();
  Geometry geo{frame.receptacle_top, frame.b1.normalized(), frame.b2.normalized(), frame.b3.normalized(), upright,
               opt.sample_step * voxel, opt.max_polar_degrees * std::numbers::pi / 180.0, 0};
  // How far the sections reach: planes up to the top of the foreground, each as wide as it
  // spreads from b1; spheres out to its farthest voxel.
  const double rise = extent.rise, reach = upright ? extent.radial : extent.reach;
  const double step_mm = opt.section_step * voxel;
  std::vector<double> sizes;
  for (double s = upright ? 0.5 * step_mm : 2 * step_mm; s < (upright ? rise : reach); s += step_mm) sizes.push_back(s);
  result.sections = static_cast<int>(sizes.size());
  const int columns = std::max(8, opt.azimuth_samples);
  std::vector<SectionRuns> sections = section_runs(pre, geo, sizes, columns, reach, opt);
  const double median = mark_bulk(sections, opt);
  if (median <= 0) return result;
  result.median_thickness_voxels = median * opt.sample_step;
  const double min_arc_mm = std::max(opt.min_arc_voxels, opt.min_arc_thickness * median * opt.sample_step) * voxel;
  std::vector<Arc> arcs = section_arcs(sections, geo, columns, min_arc_mm, result.rings);
  link_tracks(arcs, sections.size(), columns, voxel, opt);
  // Sheets from tracks long enough: over min_sections, and over min_span of the longest (a
  // flower's petals and sepals are of a size; shorter tracks are pieces of their bases and edges
  // where they press together).
  int longest = 0;
  for (const std::vector<int>& track : tracks_of(arcs, voxel, opt, longest)) {
    const int span = arcs[static_cast<size_t>(track.back())].section - arcs[static_cast<size_t>(track.front())].section + 1;
    if (static_cast<int>(track.size()) >= opt.min_sections && span >= opt.min_span * longest) result.sheets.push_back(sheet_of(track, arcs, sections, geo, opt));
  }
  return result;
}

}  // namespace anthesis::ct
