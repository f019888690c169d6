// Voxel segmentations against a truth label volume: best segment a truth organ, Dice, merges and
// the segment's topology from its cubical complex.
#include "eval/segmentation.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/error.h"

namespace anthesis::eval {

namespace {

using Box = std::array<int64_t, 3>;

/// A padded local copy of one value's voxels: 1 inside, a one-voxel empty border all round.
struct LocalMask {
  Box n{0, 0, 0};  // padded dims
  std::vector<uint8_t> v;
  int64_t index(int64_t i, int64_t j, int64_t k) const { return i + n[0] * (j + n[1] * k); }
  uint8_t at(int64_t i, int64_t j, int64_t k) const {
    if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return 0;
    return v[static_cast<size_t>(index(i, j, k))];
  }
};

/// Flood-fill component count over the padded mask: foreground 26-connected (value 1) or
/// background 6-connected (value 0).
int count_components(const LocalMask& m, uint8_t value) {
  std::vector<uint8_t> seen(m.v.size(), 0);
  std::vector<int64_t> stack;
  int count = 0;
  const int reach = value ? 1 : 0;
  for (int64_t start = 0; start < static_cast<int64_t>(m.v.size()); ++start) {
    if (m.v[static_cast<size_t>(start)] != value || seen[static_cast<size_t>(start)]) continue;
    ++count;
    seen[static_cast<size_t>(start)] = 1;
    stack.assign(1, start);
    while (!stack.empty()) {
      const int64_t p = stack.back();
      stack.pop_back();
      const int64_t i = p % m.n[0], j = (p / m.n[0]) % m.n[1], k = p / (m.n[0] * m.n[1]);
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int manhattan = std::abs(di) + std::abs(dj) + std::abs(dk);
            if (manhattan == 0 || (reach == 0 && manhattan != 1)) continue;
            const int64_t a = i + di, b = j + dj, c = k + dk;
            if (a < 0 || b < 0 || c < 0 || a >= m.n[0] || b >= m.n[1] || c >= m.n[2]) continue;
            const int64_t q = m.index(a, b, c);
            if (m.v[static_cast<size_t>(q)] != value || seen[static_cast<size_t>(q)]) continue;
            seen[static_cast<size_t>(q)] = 1;
            stack.push_back(q);
          }
    }
  }
  return count;
}

/// Euler characteristic of the union of closed unit cubes: V - E + F - C, each cell counted
/// once when any cube touching it is present. Cells of the padded mask's lattice: a vertex at
/// (i, j, k) is shared by the cubes (i-1..i, j-1..j, k-1..k), an edge along x at (i, j, k) by
/// (i, j-1..j, k-1..k), a face normal to x at (i, j, k) by (i-1..i, j, k).
int64_t euler_characteristic(const LocalMask& m) {
  int64_t vertices = 0, edges = 0, faces = 0, cubes = 0;
  for (int64_t k = 0; k <= m.n[2]; ++k)
    for (int64_t j = 0; j <= m.n[1]; ++j)
      for (int64_t i = 0; i <= m.n[0]; ++i) {
        const auto in = [&](int64_t a, int64_t b, int64_t c) { return m.at(a, b, c) != 0; };
        if (in(i, j, k)) ++cubes;
        // faces normal to x, y, z through the lattice point (i, j, k)
        if (in(i - 1, j, k) || in(i, j, k)) ++faces;
        if (in(i, j - 1, k) || in(i, j, k)) ++faces;
        if (in(i, j, k - 1) || in(i, j, k)) ++faces;
        // edges along x, y, z
        if (in(i, j - 1, k - 1) || in(i, j, k - 1) || in(i, j - 1, k) || in(i, j, k)) ++edges;
        if (in(i - 1, j, k - 1) || in(i, j, k - 1) || in(i - 1, j, k) || in(i, j, k)) ++edges;
        if (in(i - 1, j - 1, k) || in(i, j - 1, k) || in(i - 1, j, k) || in(i, j, k)) ++edges;
        bool vertex = false;
        for (int c = 0; c < 8 && !vertex; ++c) vertex = in(i - (c & 1), j - ((c >> 1) & 1), k - ((c >> 2) & 1));
        if (vertex) ++vertices;
      }
  return vertices - edges + faces - cubes;
}

}  // namespace

VoxelTopology voxel_topology(const volume::Volume<uint16_t>& mask, uint16_t value, Box lo, Box hi) {
  const auto& d = mask.grid.dims;
  if (hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]) {
    lo = {0, 0, 0};
    hi = {d[0] - 1, d[1] - 1, d[2] - 1};
  }
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max<int64_t>(lo[a], 0);
    hi[a] = std::min<int64_t>(hi[a], d[a] - 1);
  }
  VoxelTopology t;
  if (hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]) return t;
  LocalMask m;
  for (int a = 0; a < 3; ++a) m.n[a] = hi[a] - lo[a] + 3;
  m.v.assign(static_cast<size_t>(m.n[0] * m.n[1] * m.n[2]), 0);
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i)
        if (mask.at(i, j, k) == value) {
          m.v[static_cast<size_t>(m.index(i - lo[0] + 1, j - lo[1] + 1, k - lo[2] + 1))] = 1;
          ++t.voxels;
        }
  if (t.voxels == 0) return t;
  t.components = count_components(m, 1);
  t.cavities = count_components(m, 0) - 1;  // the padding joins all outside background into one
  t.euler = euler_characteristic(m);
  t.tunnels = static_cast<int>(t.components + t.cavities - t.euler);
  return t;
}

SegmentationScore score_segmentation(const volume::Volume<uint16_t>& truth, const volume::Volume<uint16_t>& segments,
                                     const std::vector<ScoredOrgan>& organs, const SegmentScoreOptions& opt) {
  if (!truth.grid.same_as(segments.grid, 1e-6))
    throw InputError("segmentation: the segment volume's grid differs from the truth's");
  // Overlap counts (truth label, segment) and sizes in one pass.
  std::map<std::pair<int, int>, int64_t> overlap;
  std::map<int, int64_t> truth_size, segment_size;
  std::map<int, std::array<int64_t, 6>> segment_box;  // lo xyz, hi xyz
  const auto& d = truth.grid.dims;
  for (int64_t k = 0, p = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t i = 0; i < d[0]; ++i, ++p) {
        const int t = truth.data[static_cast<size_t>(p)], s = segments.data[static_cast<size_t>(p)];
        if (t) ++truth_size[t];
        if (s) {
          ++segment_size[s];
          auto [it, fresh] = segment_box.try_emplace(s, std::array<int64_t, 6>{i, j, k, i, j, k});
          if (!fresh) {
            auto& b = it->second;
            b[0] = std::min(b[0], i), b[1] = std::min(b[1], j), b[2] = std::min(b[2], k);
            b[3] = std::max(b[3], i), b[4] = std::max(b[4], j), b[5] = std::max(b[5], k);
          }
        }
        if (t && s) ++overlap[{t, s}];
      }
  SegmentationScore score;
  std::map<int, VoxelTopology> topology_of;  // a segment's, computed once
  for (const ScoredOrgan& o : organs) {
    if (!truth_size.count(o.label)) {
      score.absent.push_back(o.name);
      continue;
    }
    OrganSegmentScore r;
    r.truth_label = o.label;
    r.name = o.name;
    r.truth_voxels = truth_size.count(o.label) ? truth_size[o.label] : 0;
    for (const auto& [key, n] : overlap)
      if (key.first == o.label && n > r.overlap) r.segment = key.second, r.overlap = n;
    if (r.segment) {
      r.segment_voxels = segment_size[r.segment];
      r.dice = 2.0 * static_cast<double>(r.overlap) / static_cast<double>(r.truth_voxels + r.segment_voxels);
      r.found = static_cast<double>(r.overlap) >= opt.found_fraction * static_cast<double>(r.truth_voxels);
      for (const ScoredOrgan& other : organs) {
        if (other.label == o.label) continue;
        const auto it = overlap.find({other.label, r.segment});
        const int64_t size = truth_size.count(other.label) ? truth_size[other.label] : 0;
        if (it != overlap.end() && size > 0 && static_cast<double>(it->second) >= opt.hold_fraction * static_cast<double>(size))
          r.merged_with.push_back(other.name);
      }
      auto t = topology_of.find(r.segment);
      if (t == topology_of.end()) {
        const auto& b = segment_box[r.segment];
        t = topology_of.emplace(r.segment, voxel_topology(segments, static_cast<uint16_t>(r.segment), {b[0], b[1], b[2]}, {b[3], b[4], b[5]})).first;
      }
      r.topology = t->second;
    }
    score.found += r.found ? 1 : 0;
    score.merged += r.merged() ? 1 : 0;
    score.topology_wrong += r.topology_ok() ? 0 : 1;
    score.separated += (r.found && !r.merged() && r.topology_ok()) ? 1 : 0;
    score.mean_dice += r.dice;
    score.organs.push_back(std::move(r));
  }
  if (!score.organs.empty()) score.mean_dice /= static_cast<double>(score.organs.size());
  return score;
}

std::string SegmentationScore::to_markdown(const std::string& title) const {
  std::ostringstream s;
  char line[512];
  s << "## " << title << "\n\n";
  std::snprintf(line, sizeof line, "%zu organs: %d found, %d merged, %d with wrong topology, %d separated; mean Dice %.3f\n\n",
                organs.size(), found, merged, topology_wrong, separated, mean_dice);
  s << line;
  if (!absent.empty()) {
    s << "Not in the scan:";
    for (const std::string& n : absent) s << " " << n;
    s << "\n\n";
  }
  s << "| organ | segment | Dice | found | merged with | components | tunnels | cavities |\n|---|---|---|---|---|---|---|---|\n";
  for (const OrganSegmentScore& o : organs) {
    std::string with;
    for (const std::string& n : o.merged_with) with += (with.empty() ? "" : ", ") + n;
    std::snprintf(line, sizeof line, "| %s | %d | %.3f | %s | %s | %d | %d | %d |\n", o.name.c_str(), o.segment, o.dice,
                  o.found ? "yes" : "no", with.empty() ? "-" : with.c_str(), o.topology.components, o.topology.tunnels,
                  o.topology.cavities);
    s << line;
  }
  return s.str();
}

}  // namespace anthesis::eval
