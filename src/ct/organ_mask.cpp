#include "ct/organ_mask.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "volume/level_set.h"

namespace anthesis::ct {

std::vector<int64_t> voxels_of(const core::TriangleMesh& closed, const std::array<int64_t, 3>& dims, double grow) {
  std::vector<int64_t> out;
  if (closed.triangles.empty()) return out;
  const core::Bounds b = closed.bounds();
  const double reach = std::max(grow, 0.0) + 1.0;
  std::array<int64_t, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(b.min[a] - reach)));
    hi[a] = std::min<int64_t>(dims[a] - 1, static_cast<int64_t>(std::ceil(b.max[a] + reach)));
    if (lo[a] > hi[a]) return out;
  }
  // A signed distance at the voxel pitch, voxel centres at integers: inside is negative.
  const volume::LevelSet ls =
      volume::LevelSet::signed_distance(closed, {.voxel = 1.0, .half_band = std::max(1.5, grow + 1.5)}, "organ mask");
  std::vector<std::vector<int64_t>> per_slice(static_cast<size_t>(hi[2] - lo[2] + 1));
  ls.for_each_in_box(lo, hi, [&](int64_t i, int64_t j, int64_t k, float d) {
    if (d <= grow) per_slice[static_cast<size_t>(k - lo[2])].push_back(i + dims[0] * (j + dims[1] * k));
  });
  for (auto& s : per_slice) {
    std::sort(s.begin(), s.end());
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

int64_t OrganMask::add(const std::vector<int64_t>& voxels, uint16_t organ) {
  int64_t n = 0;
  for (const int64_t v : voxels) {
    uint16_t& l = label[static_cast<size_t>(v)];
    if (l == 0) l = organ, ++n;
  }
  return n;
}

bool open_voxel(const Preprocessed& pre, const Vec3& p, const OrganMask* mask) {
  const auto& d = pre.grid.dims;
  const double i = std::round(p.x()), j = std::round(p.y()), k = std::round(p.z());
  if (!(i >= 0 && j >= 0 && k >= 0 && i < d[0] && j < d[1] && k < d[2])) return false;
  const int64_t v = static_cast<int64_t>(i) + d[0] * (static_cast<int64_t>(j) + d[1] * static_cast<int64_t>(k));
  return pre.in_foreground(v) && !(mask && mask->taken(v));
}

std::vector<float> distance_within_foreground(const Preprocessed& pre, const std::vector<int64_t>& seeds) {
  const auto& d = pre.grid.dims;
  const int64_t n = pre.grid.voxel_count();
  std::vector<float> dist(static_cast<size_t>(n), std::numeric_limits<float>::infinity());
  using Item = std::pair<float, int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (const int64_t s : seeds)
    if (s >= 0 && s < n && pre.in_foreground(s) && dist[static_cast<size_t>(s)] > 0.0f) {
      dist[static_cast<size_t>(s)] = 0.0f;
      queue.push({0.0f, s});
    }
  std::array<float, 26> step{};
  const auto& off = neighbour_offsets();
  const Vec3 pitch = pre.grid.spacing / pre.grid.spacing.mean();
  for (size_t o = 0; o < off.size(); ++o)
    // In mean voxel pitches, so an anisotropic grid measures true lengths.
    step[o] = static_cast<float>(Vec3(off[o][0] * pitch.x(), off[o][1] * pitch.y(), off[o][2] * pitch.z()).norm());
  while (!queue.empty()) {
    const auto [du, u] = queue.top();
    queue.pop();
    if (du > dist[static_cast<size_t>(u)]) continue;
    const int64_t i = u % d[0], j = (u / d[0]) % d[1], k = u / (d[0] * d[1]);
    for (size_t o = 0; o < off.size(); ++o) {
      const int64_t a = i + off[o][0], b = j + off[o][1], c = k + off[o][2];
      if (a < 0 || b < 0 || c < 0 || a >= d[0] || b >= d[1] || c >= d[2]) continue;
      const int64_t v = a + d[0] * (b + d[1] * c);
      if (!pre.in_foreground(v)) continue;
      const float dv = du + step[o];
      if (dv < dist[static_cast<size_t>(v)]) {
        dist[static_cast<size_t>(v)] = dv;
        queue.push({dv, v});
      }
    }
  }
  return dist;
}

}  // namespace anthesis::ct
