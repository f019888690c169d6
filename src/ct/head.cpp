#include "ct/head.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <string>

#include "core/error.h"
#include "volume/filters.h"
#include "volume/level_set.h"

namespace anthesis::ct {

namespace {

/// The brightest open voxel within `reach` voxels of a click (a click inside a head a few voxels
/// across lands on its rim, or on the filament's tip beside it, as easily as on its centre); of
/// equally bright ones the nearest; -1 for none.
int64_t seed_voxel(const Preprocessed& pre, const Vec3& s, int reach, const std::function<bool(int64_t)>& open) {
  if (!s.allFinite() || !pre.inside(s)) return -1;
  const auto& d = pre.grid.dims;
  int64_t best = -1;
  double best_d = 1e30;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        const int64_t i = std::lround(s.x()) + dx, j = std::lround(s.y()) + dy, k = std::lround(s.z()) + dz;
        if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]) continue;
        const int64_t v = i + d[0] * (j + d[1] * k);
        const double key = (Vec3(double(i), double(j), double(k)) - s).squaredNorm() - 1e3 * pre.intensity.data[static_cast<size_t>(v)];
        if (open(v) && key < best_d) best_d = key, best = v;
      }
  return best;
}

}  // namespace

std::vector<Head> grow_heads(const Preprocessed& pre, const std::vector<std::vector<Vec3>>& seeds, const OrganMask* mask,
                             const std::vector<HeadOptions>& opt) {
  if (opt.size() != seeds.size()) throw InputError("grow_heads: " + std::to_string(opt.size()) + " options for " + std::to_string(seeds.size()) + " heads");
  for (const HeadOptions& o : opt) {
    if (!(o.threshold >= 0.0) || !std::isfinite(o.threshold)) throw InputError("a head's threshold must be a non-negative number");
    if (o.max_voxels < 1) throw InputError("a head's voxel limit must be positive");
    if (o.seed_reach < 0 || o.seed_reach > 10) throw InputError("a head's seed reach must be 0-10 voxels");
  }
  const auto& d = pre.grid.dims;
  const int64_t n = pre.grid.voxel_count();
  const auto open = [&](int64_t v) { return pre.in_foreground(v) && !(mask && mask->taken(v)); };
  std::vector<int32_t> owner(static_cast<size_t>(n), -1);  // the region a voxel joined
  std::vector<Head> heads(seeds.size());
  std::vector<double> sum(seeds.size(), 0.0);
  const auto mean = [&](size_t r) { return sum[r] / static_cast<double>(heads[r].voxels.size()); };
  const auto join = [&](int64_t v, size_t r) {
    owner[static_cast<size_t>(v)] = static_cast<int32_t>(r);
    heads[r].voxels.push_back(v);
    sum[r] += pre.intensity.data[static_cast<size_t>(v)];
  };
  for (size_t r = 0; r < seeds.size(); ++r) {
    for (const Vec3& s : seeds[r]) {
      const int64_t v = seed_voxel(pre, s, opt[r].seed_reach, open);
      if (v >= 0 && owner[static_cast<size_t>(v)] < 0) join(v, r);
    }
    if (heads[r].voxels.empty())
      throw InputError("head " + std::to_string(r) + ": no seed lies within " + std::to_string(opt[r].seed_reach) +
                       " voxels of a foreground voxel that no other organ holds");
  }
  // One queue for every region (Adams and Bischof's sequentially sorted list): a voxel waits with
  // its distance from the mean of the region that queued it, and when it leaves the queue joins
  // the neighbouring region whose mean it is nearest, if within that region's threshold. Equal
  // distances leave in the order they came (the list's insertion order), so regions of one
  // intensity grow breadth-first from their seeds instead of in the volume's raster order.
  struct Item {
    double delta;
    int64_t order;
    int64_t voxel;
    bool operator>(const Item& o) const { return delta > o.delta || (delta == o.delta && order > o.order); }
  };
  int64_t pushed = 0;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  std::vector<uint8_t> queued(static_cast<size_t>(n), 0);
  static constexpr int kSix[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const auto neighbour = [&](int64_t u, int o) -> int64_t {
    const int64_t a = u % d[0] + kSix[o][0], b = (u / d[0]) % d[1] + kSix[o][1], c = u / (d[0] * d[1]) + kSix[o][2];
    if (a < 0 || b < 0 || c < 0 || a >= d[0] || b >= d[1] || c >= d[2]) return -1;
    return a + d[0] * (b + d[1] * c);
  };
  const auto push_neighbours = [&](int64_t u, size_t r) {
    for (int o = 0; o < 6; ++o) {
      const int64_t v = neighbour(u, o);
      if (v < 0 || queued[static_cast<size_t>(v)] || owner[static_cast<size_t>(v)] >= 0 || !open(v)) continue;
      queued[static_cast<size_t>(v)] = 1;
      queue.push({std::abs(pre.intensity.data[static_cast<size_t>(v)] - mean(r)), pushed++, v});
    }
  };
  for (size_t r = 0; r < heads.size(); ++r)
    for (size_t k = 0; k < heads[r].voxels.size(); ++k) push_neighbours(heads[r].voxels[k], r);
  while (!queue.empty()) {
    const int64_t v = queue.top().voxel;
    queue.pop();
    const double value = pre.intensity.data[static_cast<size_t>(v)];
    int best = -1;
    double best_delta = 1e30;
    for (int o = 0; o < 6; ++o) {
      const int64_t u = neighbour(v, o);
      if (u < 0 || owner[static_cast<size_t>(u)] < 0) continue;
      const size_t r = static_cast<size_t>(owner[static_cast<size_t>(u)]);
      const double delta = std::abs(value - mean(r));
      if (delta <= opt[r].threshold && delta < best_delta && !heads[r].capped) best_delta = delta, best = static_cast<int>(r);
    }
    if (best < 0) continue;
    Head& h = heads[static_cast<size_t>(best)];
    if (static_cast<int64_t>(h.voxels.size()) >= opt[static_cast<size_t>(best)].max_voxels) {
      h.capped = true;
      continue;
    }
    join(v, static_cast<size_t>(best));
    push_neighbours(v, static_cast<size_t>(best));
  }
  for (size_t r = 0; r < heads.size(); ++r) {
    std::sort(heads[r].voxels.begin(), heads[r].voxels.end());
    heads[r].mean_intensity = mean(r);
    heads[r].mesh = region_surface(d, heads[r].voxels, opt[r].smoothing);
  }
  return heads;
}

Head grow_head(const Preprocessed& pre, const std::vector<Vec3>& seeds, const OrganMask* mask, const HeadOptions& opt) {
  return std::move(grow_heads(pre, {seeds}, mask, {opt}).front());
}

core::TriangleMesh region_surface(const std::array<int64_t, 3>& dims, const std::vector<int64_t>& voxels, double smoothing) {
  if (voxels.empty()) return {};
  std::array<int64_t, 3> lo{dims[0], dims[1], dims[2]}, hi{0, 0, 0};
  for (const int64_t v : voxels) {
    const int64_t c[3] = {v % dims[0], (v / dims[0]) % dims[1], v / (dims[0] * dims[1])};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  // The indicator in a box with 3 voxels of air about the region, so the surface closes.
  const int pad = 3;
  volume::Volume<float> box;
  for (int a = 0; a < 3; ++a) box.grid.dims[static_cast<size_t>(a)] = hi[a] - lo[a] + 1 + 2 * pad;
  box.data.assign(static_cast<size_t>(box.grid.voxel_count()), 0.0f);
  const auto& bd = box.grid.dims;
  for (const int64_t v : voxels) {
    const int64_t i = v % dims[0] - lo[0] + pad, j = (v / dims[0]) % dims[1] - lo[1] + pad, k = v / (dims[0] * dims[1]) - lo[2] + pad;
    box.data[static_cast<size_t>(i + bd[0] * (j + bd[1] * k))] = 1.0f;
  }
  if (smoothing > 0.0) box = volume::gaussian_smooth(box, {.sigma = smoothing});
  core::TriangleMesh m = volume::iso_surface(box.data.data(), bd, 0.5);
  const Vec3 shift(static_cast<double>(lo[0] - pad), static_cast<double>(lo[1] - pad), static_cast<double>(lo[2] - pad));
  for (Vec3& p : m.positions) p += shift;
  if (m.volume() < 0.0)
    for (core::Triangle& t : m.triangles) std::swap(t[1], t[2]);
  m.compute_normals();
  return m;
}

}  // namespace anthesis::ct
