#include "ct/level_sets.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "ct/organ_mask.h"

namespace anthesis::ct {
namespace {

struct UnionFind {
  std::vector<int32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t a) {
    while (parent[static_cast<size_t>(a)] != a) {
      parent[static_cast<size_t>(a)] = parent[static_cast<size_t>(parent[static_cast<size_t>(a)])];
      a = parent[static_cast<size_t>(a)];
    }
    return a;
  }
  void unite(int32_t a, int32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

/// The index offset of each of the 26 neighbours.
std::array<int64_t, 26> index_deltas(const std::array<int64_t, 3>& d) {
  std::array<int64_t, 26> delta{};
  const auto& offsets = neighbour_offsets();
  for (size_t o = 0; o < 26; ++o) delta[o] = offsets[o][0] + d[0] * (offsets[o][1] + d[1] * offsets[o][2]);
  return delta;
}

}  // namespace

LevelGraph level_graph(const Preprocessed& pre, const std::vector<int64_t>& seeds, double step, int64_t min_voxels) {
  if (!(step > 0) || !std::isfinite(step)) throw InputError("level sets: the band width must be a positive number of voxels");
  const auto& d = pre.grid.dims;
  const int64_t n = pre.grid.voxel_count();
  LevelGraph g;
  g.step = step;
  // The distance within V_f (the receptacle distance d^r's Dijkstra), and the reached voxels in
  // increasing distance.
  g.distance = distance_within_foreground(pre, seeds);
  std::vector<int64_t> order;
  for (int64_t v = 0; v < n; ++v)
    if (std::isfinite(g.distance[static_cast<size_t>(v)])) order.push_back(v);
  if (order.empty()) throw InputError("level sets: no seed lies on the foreground");
  std::stable_sort(order.begin(), order.end(), [&](int64_t x, int64_t y) { return g.distance[static_cast<size_t>(x)] < g.distance[static_cast<size_t>(y)]; });
  const auto& offsets = neighbour_offsets();
  const std::array<int64_t, 26> delta = index_deltas(d);
  g.reached = static_cast<int64_t>(order.size());
  if (order.size() >= static_cast<size_t>(std::numeric_limits<int32_t>::max()))
    throw InputError("level sets: more than 2^31 foreground voxels reached; crop or downsample the volume");
  // Compact ids for the reached voxels, and their bands.
  std::vector<int32_t> id(static_cast<size_t>(n), -1);
  std::vector<int> band(order.size());
  for (size_t a = 0; a < order.size(); ++a) {
    id[static_cast<size_t>(order[a])] = static_cast<int32_t>(a);
    band[a] = static_cast<int>(std::floor(g.distance[static_cast<size_t>(order[a])] / step));
  }
  UnionFind uf(order.size());
  const auto for_neighbours = [&](int64_t v, auto&& fn) {
    const int64_t i = v % d[0], j = (v / d[0]) % d[1], k = v / (d[0] * d[1]);
    for (size_t o = 0; o < 26; ++o) {
      const int64_t ni = i + offsets[o][0], nj = j + offsets[o][1], nk = k + offsets[o][2];
      if (ni < 0 || nj < 0 || nk < 0 || ni >= d[0] || nj >= d[1] || nk >= d[2]) continue;
      const int32_t b = id[static_cast<size_t>(v + delta[o])];
      if (b >= 0) fn(b);
    }
  };
  for (size_t a = 0; a < order.size(); ++a)
    for_neighbours(order[a], [&](int32_t b) {
      if (band[static_cast<size_t>(b)] == band[a]) uf.unite(static_cast<int32_t>(a), b);
    });
  // Components: ids in order of their first voxel, which is in increasing distance, so the
  // components come in increasing level.
  std::vector<int32_t> component(order.size(), -1);
  std::vector<int32_t> root_component(order.size(), -1);
  std::vector<Vec3> sum;
  std::vector<Mat3> second;
  std::vector<int64_t> count;
  for (size_t a = 0; a < order.size(); ++a) {
    const int32_t r = uf.find(static_cast<int32_t>(a));
    int32_t& c = root_component[static_cast<size_t>(r)];
    if (c < 0) {
      c = static_cast<int32_t>(count.size());
      count.push_back(0), sum.push_back(Vec3::Zero()), second.push_back(Mat3::Zero());
    }
    component[a] = c;
    const Vec3 p = pre.centre(order[a]);
    ++count[static_cast<size_t>(c)];
    sum[static_cast<size_t>(c)] += p;
    second[static_cast<size_t>(c)] += p * p.transpose();
  }
  // Keep components of min_voxels or more, renumbered by level.
  std::vector<int32_t> keep(count.size(), -1);
  std::vector<int32_t> kept;
  for (size_t c = 0; c < count.size(); ++c)
    if (count[c] >= min_voxels) kept.push_back(static_cast<int32_t>(c));
  std::vector<int> level_of(count.size(), 0);
  for (size_t a = 0; a < order.size(); ++a) level_of[static_cast<size_t>(component[a])] = band[a];
  std::stable_sort(kept.begin(), kept.end(), [&](int32_t a, int32_t b) { return level_of[static_cast<size_t>(a)] < level_of[static_cast<size_t>(b)]; });
  g.components.resize(kept.size());
  for (size_t k = 0; k < kept.size(); ++k) {
    const size_t c = static_cast<size_t>(kept[k]);
    keep[c] = static_cast<int32_t>(k);
    LevelComponent& lc = g.components[k];
    lc.level = level_of[c];
    lc.voxels = count[c];
    lc.centroid = sum[c] / static_cast<double>(count[c]);
    const Mat3 cov = second[c] / static_cast<double>(count[c]) - lc.centroid * lc.centroid.transpose();
    const Eigen::SelfAdjointEigenSolver<Mat3> es(cov, Eigen::EigenvaluesOnly);
    const Vec3 ev = es.eigenvalues().cwiseMax(0.0);
    lc.spread = Vec3(std::sqrt(ev[2]), std::sqrt(ev[1]), std::sqrt(ev[0]));
  }
  const int levels = g.components.empty() ? 0 : g.components.back().level + 1;
  g.by_level.assign(static_cast<size_t>(levels), {});
  for (size_t k = 0; k < g.components.size(); ++k) g.by_level[static_cast<size_t>(g.components[k].level)].push_back(static_cast<int>(k));
  // Links to the band below, and each component's voxel nearest its centroid.
  std::vector<double> nearest(g.components.size(), std::numeric_limits<double>::infinity());
  g.component.assign(static_cast<size_t>(n), -1);
  for (size_t a = 0; a < order.size(); ++a) {
    const int32_t c = keep[static_cast<size_t>(component[a])];
    if (c < 0) continue;
    g.component[static_cast<size_t>(order[a])] = c;
    LevelComponent& lc = g.components[static_cast<size_t>(c)];
    const double dist = (pre.centre(order[a]) - lc.centroid).squaredNorm();
    if (dist < nearest[static_cast<size_t>(c)]) nearest[static_cast<size_t>(c)] = dist, lc.nearest_voxel = order[a];
    for_neighbours(order[a], [&](int32_t b) {
      if (band[static_cast<size_t>(b)] != band[a] - 1) return;
      const int32_t cb = keep[static_cast<size_t>(component[static_cast<size_t>(b)])];
      if (cb < 0) return;
      if (std::find(lc.below.begin(), lc.below.end(), cb) == lc.below.end()) {
        lc.below.push_back(cb);
        g.components[static_cast<size_t>(cb)].above.push_back(c);
      }
    });
  }
  return g;
}

}  // namespace anthesis::ct
