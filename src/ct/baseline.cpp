// Paper 000's baselines (Sec. 6, Fig. 15): iso-surface, competitive seeded region growing and
// Boykov-Jolly graph cut, guided by the session's strokes.
#include "ct/baseline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

#include "core/error.h"
#include "ct/head.h"
#include "ct/session_index.h"

namespace anthesis::ct {

namespace {

using flower::OrganKind;

int64_t voxel_at(const volume::Grid& g, const Vec3& q) {
  const int64_t i = std::lround(q.x()), j = std::lround(q.y()), k = std::lround(q.z());
  if (!g.contains(i, j, k)) return -1;
  return i + g.dims[0] * (j + g.dims[1] * k);
}

/// Appends the foreground voxels along a polyline (or at single points), in order, once each.
void add_polyline(const Preprocessed& pre, const std::vector<Vec3>& pts, double step, std::vector<int64_t>& out) {
  const auto push = [&](const Vec3& q) {
    const int64_t v = voxel_at(pre.grid, q);
    if (v >= 0 && pre.in_foreground(v) && (out.empty() || out.back() != v)) out.push_back(v);
  };
  if (pts.size() == 1) push(pts[0]);
  for (size_t i = 1; i < pts.size(); ++i) {
    const double len = (pts[i] - pts[i - 1]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int s = 0; s <= n; ++s) push(pts[i - 1] + (pts[i] - pts[i - 1]) * (static_cast<double>(s) / n));
  }
}

/// Connected components of the thresholded intensity (26-neighbours), largest first; those
/// under `min_size` voxels are dropped.
std::vector<std::vector<int64_t>> threshold_components(const Preprocessed& pre, int64_t min_size) {
  const int64_t n = pre.grid.voxel_count();
  std::vector<uint8_t> seen(static_cast<size_t>(n), 0);
  const auto above = [&](int64_t v) { return pre.intensity.data[static_cast<size_t>(v)] >= pre.threshold; };
  std::vector<std::vector<int64_t>> comps;
  for (int64_t start = 0; start < n; ++start) {
    if (seen[static_cast<size_t>(start)] || !above(start)) continue;
    std::vector<int64_t> comp = flood_component(pre.grid, start, seen, above);
    if (static_cast<int64_t>(comp.size()) >= min_size) {
      std::sort(comp.begin(), comp.end());
      comps.push_back(std::move(comp));
    }
  }
  std::stable_sort(comps.begin(), comps.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return comps;
}

/// The noise of the 8-bit intensity within V_f: the median absolute difference of 6-neighbours
/// (x 1.4826 / sqrt 2 for a Gaussian's sigma), at least 1.
double estimate_noise(const Preprocessed& pre) {
  const auto& d = pre.grid.dims;
  std::vector<int> diffs;
  const int64_t n = pre.grid.voxel_count();
  const int64_t stride = std::max<int64_t>(1, pre.foreground_voxels / 200000);
  int64_t seen = 0;
  for (int64_t v = 0; v + 1 < n; ++v) {
    if (!pre.in_foreground(v) || (seen++ % stride) != 0) continue;
    if (v % d[0] + 1 < d[0] && pre.in_foreground(v + 1))
      diffs.push_back(std::abs(int(pre.intensity.data[static_cast<size_t>(v)]) - int(pre.intensity.data[static_cast<size_t>(v + 1)])));
  }
  if (diffs.empty()) return 1.0;
  std::nth_element(diffs.begin(), diffs.begin() + static_cast<std::ptrdiff_t>(diffs.size() / 2), diffs.end());
  return std::max(1.0, diffs[diffs.size() / 2] * 1.4826 / std::sqrt(2.0));
}

/// A normalised, smoothed intensity histogram of some voxels: -ln Pr(I | voxels).
struct Histogram {
  std::vector<double> cost;  // a bin's -ln probability
  int bins = 32;
  Histogram(const Preprocessed& pre, const std::vector<int64_t>& voxels, int nbins) : cost(static_cast<size_t>(nbins), 0.0), bins(nbins) {
    std::vector<double> h(static_cast<size_t>(bins), 0.0);
    for (int64_t v : voxels) h[static_cast<size_t>(bin(pre.intensity.data[static_cast<size_t>(v)]))] += 1.0;
    // A [1 2 1] smoothing and a floor, so an intensity the seeds missed is unlikely, not impossible.
    std::vector<double> s(h.size(), 0.0);
    for (int b = 0; b < bins; ++b)
      s[static_cast<size_t>(b)] = 2 * h[static_cast<size_t>(b)] + (b > 0 ? h[static_cast<size_t>(b - 1)] : 0) +
                                  (b + 1 < bins ? h[static_cast<size_t>(b + 1)] : 0);
    const double total = std::accumulate(s.begin(), s.end(), 0.0);
    for (int b = 0; b < bins; ++b)
      cost[static_cast<size_t>(b)] = -std::log(std::max(s[static_cast<size_t>(b)] / std::max(total, 1.0), 1e-4));
  }
  int bin(uint8_t i) const { return std::min(bins - 1, int(i) * bins / 256); }
  double operator()(uint8_t i) const { return cost[static_cast<size_t>(bin(i))]; }
};

using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
using Graph = boost::adjacency_list<
    boost::vecS, boost::vecS, boost::directedS,
    boost::property<boost::vertex_index_t, long,
                    boost::property<boost::vertex_color_t, boost::default_color_type,
                                    boost::property<boost::vertex_distance_t, long,
                                                    boost::property<boost::vertex_predecessor_t, Traits::edge_descriptor>>>>,
    boost::property<boost::edge_capacity_t, double,
                    boost::property<boost::edge_residual_capacity_t, double, boost::property<boost::edge_reverse_t, Traits::edge_descriptor>>>>;

/// Boykov-Jolly for one organ: the foreground voxels within `margin` of its strokes, its strokes
/// hard object constraints, the other organs' strokes there hard background ones; region terms
/// from the two sets' histograms, boundary terms exp(-dI^2 / 2 sigma^2) between 6-neighbours.
/// Returns the object's voxels.
std::vector<int64_t> graph_cut_organ(const Preprocessed& pre, const std::vector<SessionStrokes>& strokes, size_t organ,
                                     double sigma, const BaselineOptions& opt) {
  const auto& d = pre.grid.dims;
  std::array<int64_t, 3> lo{d[0], d[1], d[2]}, hi{-1, -1, -1};
  for (int64_t v : strokes[organ].voxels) {
    const int64_t c[3] = {v % d[0], (v / d[0]) % d[1], v / (d[0] * d[1])};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  for (int a = 0; a < 3; ++a) lo[a] = std::max<int64_t>(0, lo[a] - opt.margin), hi[a] = std::min<int64_t>(d[a] - 1, hi[a] + opt.margin);
  const auto in_box = [&](int64_t v) {
    const int64_t c[3] = {v % d[0], (v / d[0]) % d[1], v / (d[0] * d[1])};
    for (int a = 0; a < 3; ++a)
      if (c[a] < lo[a] || c[a] > hi[a]) return false;
    return true;
  };
  // Nodes: the box's foreground voxels.
  const int64_t bx = hi[0] - lo[0] + 1, by = hi[1] - lo[1] + 1, bz = hi[2] - lo[2] + 1;
  std::vector<int32_t> node(static_cast<size_t>(bx * by * bz), -1);
  const auto node_at = [&](int64_t v) -> int32_t {
    if (!in_box(v)) return -1;
    const int64_t i = v % d[0] - lo[0], j = (v / d[0]) % d[1] - lo[1], k = v / (d[0] * d[1]) - lo[2];
    return node[static_cast<size_t>(i + bx * (j + by * k))];
  };
  std::vector<int64_t> voxel_of;
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i) {
        const int64_t v = i + d[0] * (j + d[1] * k);
        if (!pre.in_foreground(v)) continue;
        node[static_cast<size_t>((i - lo[0]) + bx * ((j - lo[1]) + by * (k - lo[2])))] = static_cast<int32_t>(voxel_of.size());
        voxel_of.push_back(v);
      }
  std::vector<int8_t> hard(voxel_of.size(), 0);  // +1 object, -1 background
  std::vector<int64_t> background;
  for (size_t o = 0; o < strokes.size(); ++o)
    for (int64_t v : strokes[o].voxels) {
      const int32_t p = node_at(v);
      if (p < 0) continue;
      hard[static_cast<size_t>(p)] = o == organ ? 1 : -1;
      if (o != organ) background.push_back(v);
    }
  const Histogram object_cost(pre, strokes[organ].voxels, opt.histogram_bins);
  // With no other organ's stroke in reach, the background is what lies about the strokes.
  if (background.empty())
    for (size_t n = 0; n < voxel_of.size(); n += 7) background.push_back(voxel_of[n]);
  const Histogram background_cost(pre, background, opt.histogram_bins);

  const long N = static_cast<long>(voxel_of.size());
  Graph g(static_cast<size_t>(N + 2));
  const long source = N, sink = N + 1;
  auto capacity = boost::get(boost::edge_capacity, g);
  auto reverse = boost::get(boost::edge_reverse, g);
  const auto link = [&](long a, long b, double cab, double cba) {
    const auto e = boost::add_edge(static_cast<size_t>(a), static_cast<size_t>(b), g).first;
    const auto r = boost::add_edge(static_cast<size_t>(b), static_cast<size_t>(a), g).first;
    capacity[e] = cab, capacity[r] = cba;
    reverse[e] = r, reverse[r] = e;
  };
  const auto intensity = [&](int64_t v) { return double(pre.intensity.data[static_cast<size_t>(v)]); };
  const double two_s2 = 2.0 * sigma * sigma;
  std::vector<double> boundary_sum(static_cast<size_t>(N), 0.0);
  for (long p = 0; p < N; ++p) {
    const int64_t v = voxel_of[static_cast<size_t>(p)];
    const int64_t c[3] = {v % d[0], (v / d[0]) % d[1], v / (d[0] * d[1])};
    const int64_t step[3] = {1, d[0], d[0] * d[1]};
    for (int a = 0; a < 3; ++a) {  // +x, +y, +z: each pair once
      if (c[a] + 1 > hi[a]) continue;
      const int32_t q = node_at(v + step[a]);
      if (q < 0) continue;
      const double di = intensity(v) - intensity(v + step[a]);
      const double w = std::exp(-di * di / two_s2);
      link(p, q, w, w);
      boundary_sum[static_cast<size_t>(p)] += w, boundary_sum[static_cast<size_t>(q)] += w;
    }
  }
  const double K = 1.0 + *std::max_element(boundary_sum.begin(), boundary_sum.end());
  for (long p = 0; p < N; ++p) {
    const int64_t v = voxel_of[static_cast<size_t>(p)];
    const auto I = pre.intensity.data[static_cast<size_t>(v)];
    double to_source = opt.lambda * background_cost(I), to_sink = opt.lambda * object_cost(I);
    if (hard[static_cast<size_t>(p)] > 0) to_source = K, to_sink = 0;
    if (hard[static_cast<size_t>(p)] < 0) to_source = 0, to_sink = K;
    if (to_source > 0) link(source, p, to_source, 0);
    if (to_sink > 0) link(p, sink, to_sink, 0);
  }
  boost::boykov_kolmogorov_max_flow(g, static_cast<size_t>(source), static_cast<size_t>(sink));
  auto color = boost::get(boost::vertex_color, g);
  std::vector<int64_t> object;
  for (long p = 0; p < N; ++p)
    if (boost::get(color, static_cast<size_t>(p)) == boost::black_color) object.push_back(voxel_of[static_cast<size_t>(p)]);
  return object;
}

}  // namespace

const char* baseline_method_name(BaselineMethod m) {
  switch (m) {
    case BaselineMethod::IsoSurface: return "iso";
    case BaselineMethod::RegionGrowing: return "region-growing";
    case BaselineMethod::GraphCut: return "graph-cut";
  }
  return "?";
}

std::optional<BaselineMethod> baseline_method_from(const std::string& name) {
  for (BaselineMethod m : {BaselineMethod::IsoSurface, BaselineMethod::RegionGrowing, BaselineMethod::GraphCut})
    if (name == baseline_method_name(m)) return m;
  return std::nullopt;
}

std::vector<SessionStrokes> session_strokes(const Preprocessed& pre, const flower::CtSession& session, double step) {
  if (!(step > 0.0) || step > 4.0) throw InputError("the stroke step must be in (0, 4] voxels");
  std::vector<SessionStrokes> out;
  if (!session.stem.control_points.empty()) {
    SessionStrokes s{"stem", OrganKind::Stem, {}};
    add_polyline(pre, session_points_to_index(pre, session.stem.control_points, "stem.control_points"), step, s.voxels);
    out.push_back(std::move(s));
  }
  for (int pistil = 1; pistil >= 0; --pistil) {
    const auto& group = pistil ? session.pistils : session.stamens;
    for (size_t i = 0; i < group.size(); ++i) {
      const std::string field = std::string(pistil ? "pistils" : "stamens") + "[" + std::to_string(i) + "]";
      SessionStrokes s{shaft_name(group[i], pistil != 0, i), pistil ? OrganKind::Pistil : OrganKind::Stamen, {}};
      add_polyline(pre, session_points_to_index(pre, group[i].control_points, field + ".control_points"), step, s.voxels);
      for (const Vec3& q : session_points_to_index(pre, group[i].head_seeds, field + ".head_seeds")) add_polyline(pre, {q}, step, s.voxels);
      out.push_back(std::move(s));
    }
  }
  for (size_t i = 0; i < session.petals.size(); ++i) {
    const flower::CtSheet& sh = session.petals[i];
    const std::string field = "petals[" + std::to_string(i) + "]";
    SessionStrokes s{sheet_name(sh, i), sh.kind, {}};
    for (size_t b = 0; b < sh.beam_curves.size(); ++b)
      add_polyline(pre, session_points_to_index(pre, sh.beam_curves[b].points, field + ".beam_curves[" + std::to_string(b) + "].points"), step,
                   s.voxels);
    for (const Vec3& q : session_points_to_index(pre, sh.sheet_top_points, field + ".sheet_top_points")) add_polyline(pre, {q}, step, s.voxels);
    out.push_back(std::move(s));
  }
  // A voxel two organs' strokes cross is no constraint for either.
  std::map<int64_t, int> owners;
  for (const SessionStrokes& s : out) {
    std::vector<int64_t> u = s.voxels;
    std::sort(u.begin(), u.end());
    u.erase(std::unique(u.begin(), u.end()), u.end());
    for (int64_t v : u) ++owners[v];
  }
  for (SessionStrokes& s : out) {
    std::vector<int64_t> kept;
    std::set<int64_t> seen;  // a stroke that crosses itself keeps the voxel once, where it first came
    for (int64_t v : s.voxels)
      if (owners[v] == 1 && seen.insert(v).second) kept.push_back(v);
    s.voxels = std::move(kept);
  }
  return out;
}

BaselineResult run_baseline(BaselineMethod method, const volume::AnyVolume& input, const flower::CtSession& session, const BaselineOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Progress progress(opt.progress);
  PreprocessOptions pre_opt = opt.preprocess;
  pre_opt.progress = progress.sub(0.0, 0.5).callback();
  if (session.threshold) pre_opt.input_threshold = session.threshold;
  const Preprocessed pre = preprocess(input, pre_opt);
  BaselineOptions rest = opt;
  rest.progress = progress.sub(0.5, 1.0).callback();
  BaselineResult r = run_baseline(method, pre, session, rest);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

BaselineResult run_baseline(BaselineMethod method, const Preprocessed& pre, const flower::CtSession& session, const BaselineOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.region_seeds < 1 || opt.region_seeds > 10000) throw InputError("baseline: region_seeds must be 1-10000");
  if (!(opt.lambda >= 0.0) || !std::isfinite(opt.lambda)) throw InputError("baseline: lambda must be a non-negative number");
  if (opt.margin < 0 || opt.margin > 200) throw InputError("baseline: margin must be 0-200 voxels");
  if (opt.histogram_bins < 2 || opt.histogram_bins > 256) throw InputError("baseline: histogram_bins must be 2-256");
  const core::Progress progress(opt.progress);
  BaselineResult r;
  r.method = method;
  r.threshold_8bit = pre.threshold;
  std::vector<std::vector<int64_t>> regions;
  if (method == BaselineMethod::IsoSurface) {
    regions = threshold_components(pre, opt.min_component);
    if (regions.size() > 65535) regions.resize(65535);  // the label volume's range; the smallest go
    for (size_t c = 0; c < regions.size(); ++c) r.segments.push_back({"component." + std::to_string(c + 1), OrganKind::Other, 0, {}});
  } else {
    std::vector<SessionStrokes> strokes = session_strokes(pre, session, opt.stroke_step);
    std::erase_if(strokes, [](const SessionStrokes& s) { return s.voxels.empty(); });
    if (strokes.empty()) throw InputError("baseline: no organ of the session has a stroke on the foreground");
    for (const SessionStrokes& s : strokes) r.segments.push_back({s.name, s.kind, 0, {}});
    if (method == BaselineMethod::RegionGrowing) {
      std::vector<std::vector<Vec3>> seeds;
      for (const SessionStrokes& s : strokes) {
        std::vector<Vec3> pts;
        const size_t n = std::min<size_t>(s.voxels.size(), static_cast<size_t>(opt.region_seeds));
        for (size_t k = 0; k < n; ++k) pts.push_back(pre.centre(s.voxels[k * s.voxels.size() / n]));
        r.constraints += static_cast<int64_t>(pts.size());
        seeds.push_back(std::move(pts));
      }
      HeadOptions ho;
      ho.threshold = 255.0;  // Adams and Bischof: every connected voxel joins some region
      ho.max_voxels = pre.grid.voxel_count();
      ho.seed_reach = 0;
      ho.smoothing = opt.smoothing;
      std::vector<Head> heads = grow_heads(pre, seeds, nullptr, std::vector<HeadOptions>(seeds.size(), ho));
      for (size_t k = 0; k < heads.size(); ++k) {
        r.segments[k].mesh = std::move(heads[k].mesh);
        regions.push_back(std::move(heads[k].voxels));
      }
    } else {
      r.sigma = opt.sigma > 0 ? opt.sigma : estimate_noise(pre);
      for (const SessionStrokes& s : strokes) r.constraints += static_cast<int64_t>(s.voxels.size());
      for (size_t k = 0; k < strokes.size(); ++k) {
        regions.push_back(graph_cut_organ(pre, strokes, k, r.sigma, opt));
        progress.report(0.9 * static_cast<double>(k + 1) / static_cast<double>(strokes.size()));
      }
    }
  }
  // Labels: a voxel two cuts claim goes to the first (the session's order).
  r.labels.grid = pre.grid;
  r.labels.data.assign(static_cast<size_t>(pre.grid.voxel_count()), 0);
  for (size_t k = 0; k < regions.size(); ++k) {
    for (int64_t v : regions[k])
      if (!r.labels.data[static_cast<size_t>(v)]) r.labels.data[static_cast<size_t>(v)] = static_cast<uint16_t>(k + 1);
    r.segments[k].voxels = static_cast<int64_t>(regions[k].size());
    if (r.segments[k].mesh.empty()) r.segments[k].mesh = region_surface(pre.grid.dims, regions[k], opt.smoothing);
    if (!r.segments[k].mesh.empty()) r.plant.add(ct_organ(pre.grid, r.segments[k].mesh, r.segments[k].kind, r.segments[k].name));
  }
  r.plant.name = std::string("ct-") + baseline_method_name(method);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.report(1.0);
  return r;
}

}  // namespace anthesis::ct
