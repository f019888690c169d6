// Occlusion at the valleys from tangent continuity, and contour weights (paper 001, Sec. 4.5).
#include "photo/occlusion.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace anthesis::photo {

namespace {

// The point `reach` along an open polyline from its last point backwards.
Vec2 back_along(const std::vector<Vec2>& line, double reach) {
  for (size_t i = line.size() - 1; i >= 1; --i) {
    const double l = (line[i] - line[i - 1]).norm();
    if (reach <= l) return line[i] + (line[i - 1] - line[i]) * (l > 0 ? reach / l : 0.0);
    reach -= l;
  }
  return line.front();
}

}  // namespace

Occlusion detect_occlusion(const Partition& p, const OcclusionOptions& opt) {
  core::require_range("occlusion.tangent_reach", opt.tangent_reach, 1e-3, 0.5);
  core::require_range("occlusion.falloff", opt.falloff, 1e-3, 10.0);
  Occlusion out;
  const size_t m = p.petals.size();
  out.weights.resize(m);
  out.hidden_sides.assign(m, 0);
  if (m < 2 || p.valleys.size() != m || p.traces.size() != m) {
    for (size_t k = 0; k < m; ++k) out.weights[k].assign(p.petals[k].contour.size(), 1.0);
    return out;
  }
  double radius = 0;
  for (double r : p.radius) radius = std::max(radius, r);
  const double reach = std::max(2.0, opt.tangent_reach * radius);
  const int n = static_cast<int>(p.silhouette.size());
  // Silhouette points `reach` away along the outline, either way from index i.
  auto along = [&](int i, int dir) {
    double left = reach;
    int j = i;
    for (int step = 0; step < n; ++step) {
      const int next = ((j + dir) % n + n) % n;
      const double l = (p.silhouette[static_cast<size_t>(next)] - p.silhouette[static_cast<size_t>(j)]).norm();
      if (left <= l) return Vec2(p.silhouette[static_cast<size_t>(j)] + (p.silhouette[static_cast<size_t>(next)] - p.silhouette[static_cast<size_t>(j)]) * (l > 0 ? left / l : 0.0));
      left -= l;
      j = next;
    }
    return p.silhouette[static_cast<size_t>(j)];
  };
  // owner[k]: the petal in front at valley k, so the one owning trace k.
  std::vector<int> owner(m, -1);
  for (size_t k = 0; k < m; ++k) {
    const int i = p.valleys[k];
    const Vec2 v = p.silhouette[static_cast<size_t>(i)];
    const Vec2 before = (along(i, -1) - v).normalized();  // petal k-1's side, leaving the valley
    const Vec2 after = (along(i, +1) - v).normalized();   // petal k's side
    const Vec2 trace = (back_along(p.traces[k], reach) - v).normalized();
    const double turn_prev = before.dot(trace), turn_next = after.dot(trace);
    Junction j;
    j.valley = static_cast<int>(k);
    const int prev = static_cast<int>((k + m - 1) % m), next = static_cast<int>(k);
    j.front = turn_prev < turn_next ? prev : next;
    j.back = turn_prev < turn_next ? next : prev;
    j.front_turn = std::min(turn_prev, turn_next);
    j.back_turn = std::max(turn_prev, turn_next);
    owner[k] = j.front;
    ++out.hidden_sides[static_cast<size_t>(j.back)];
    out.junctions.push_back(j);
  }
  // Weights: a point on a trace its petal does not own is occluded (it is the front petal's
  // edge); everything else is seen. Occluded points fall off with their distance, along the
  // contour, to the nearest seen point.
  const double sigma = opt.falloff * radius;
  for (size_t k = 0; k < m; ++k) {
    const std::vector<Vec2>& c = p.petals[k].contour;
    const size_t second = (k + 1) % m;
    std::vector<char> seen(c.size(), 1);
    for (size_t i = 0; i < c.size(); ++i) {
      const double d_first = distance_to_polyline(c[i], p.traces[k], false), d_second = distance_to_polyline(c[i], p.traces[second], false);
      const bool on_first = d_first < 0.75, on_second = d_second < 0.75;
      if (on_first && !on_second && owner[k] != static_cast<int>(k)) seen[i] = 0;
      if (on_second && !on_first && owner[second] != static_cast<int>(k)) seen[i] = 0;
    }
    std::vector<double> arc(c.size(), 0.0);
    for (size_t i = 1; i < c.size(); ++i) arc[i] = arc[i - 1] + (c[i] - c[i - 1]).norm();
    const double total = arc.empty() ? 0.0 : arc.back() + (c.front() - c.back()).norm();
    std::vector<double>& w = out.weights[k];
    w.assign(c.size(), 1.0);
    // The arc distance to the nearest seen point, both ways round the closed contour, in two
    // sweeps of two laps each (linear; the pairwise search took 0.1 s on a megapixel's contours).
    const size_t count = c.size();
    std::vector<double> d(count, std::numeric_limits<double>::infinity());
    double last = -std::numeric_limits<double>::infinity();  // arc of the last seen point, unrolled
    for (size_t step = 0; step < 2 * count; ++step) {
      const size_t i = step % count;
      const double a = arc[i] + (step >= count ? total : 0.0);
      if (seen[i]) last = a;
      d[i] = std::min(d[i], a - last);
    }
    last = std::numeric_limits<double>::infinity();
    for (size_t step = 2 * count; step-- > 0;) {
      const size_t i = step % count;
      const double a = arc[i] + (step >= count ? total : 0.0);
      if (seen[i]) last = a;
      d[i] = std::min(d[i], last - a);
    }
    for (size_t i = 0; i < count; ++i)
      if (!seen[i]) w[i] = std::isfinite(d[i]) ? std::exp(-(d[i] / sigma) * (d[i] / sigma)) : 0.0;
  }
  return out;
}

}  // namespace anthesis::photo
