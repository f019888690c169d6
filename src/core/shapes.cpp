#include "core/shapes.h"

#include <cmath>
#include <map>
#include <string>

#include "core/error.h"

namespace anthesis::core {

namespace {

/// Connects consecutive rings of `n` vertices (ring r starts at starts[r]); faces point outward
/// when each ring runs counter-clockwise about the direction in which the rings advance.
void stitch_rings(TriangleMesh& m, const std::vector<int>& starts, int n) {
  for (size_t r = 0; r + 1 < starts.size(); ++r) {
    const int a0 = starts[r], b0 = starts[r + 1];
    for (int k = 0; k < n; ++k) {
      const int k1 = (k + 1) % n;
      m.add_triangle(a0 + k, a0 + k1, b0 + k1);
      m.add_triangle(a0 + k, b0 + k1, b0 + k);
    }
  }
}

void pole_fan(TriangleMesh& m, int pole, int ring, int n, bool at_start) {
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    if (at_start)
      m.add_triangle(pole, ring + k1, ring + k);
    else
      m.add_triangle(pole, ring + k, ring + k1);
  }
}

}  // namespace

TriangleMesh surface_of_revolution(const std::vector<Vec2>& profile, const RevolutionOptions& opt) {
  if (opt.segments < 3) throw InputError("revolution: segments = " + std::to_string(opt.segments) + " is below 3");
  if (profile.size() < 2) throw InputError("revolution: profile needs at least 2 points");
  for (size_t i = 0; i < profile.size(); ++i)
    if (!profile[i].allFinite() || profile[i].x() < 0.0)
      throw InputError("revolution: profile point " + std::to_string(i) + " has a negative or non-finite radius");
  const int n = opt.segments;
  const double eps = 1e-12;
  TriangleMesh m;
  const bool pole0 = profile.front().x() <= eps, pole1 = profile.back().x() <= eps;
  const size_t first = pole0 ? 1 : 0, last = pole1 ? profile.size() - 1 : profile.size();
  if (first >= last) throw InputError("revolution: profile lies on the axis");
  Polyline pl;
  for (const Vec2& p : profile) pl.points.emplace_back(p.x(), p.y(), 0.0);
  const std::vector<double> s = pl.arc_lengths();
  const double total = s.back() > 0.0 ? s.back() : 1.0;
  std::vector<int> starts;
  for (size_t i = first; i < last; ++i) {
    starts.push_back(m.vertex_count());
    for (int k = 0; k < n; ++k) {
      // Angle decreasing with k: counter-clockwise about +Y, the direction the rings advance.
      const double a = -2.0 * kPi * k / n;
      m.positions.emplace_back(profile[i].x() * std::cos(a), profile[i].y(), profile[i].x() * std::sin(a));
      m.uvs.emplace_back(static_cast<double>(k) / n, s[i] / total);
    }
  }
  stitch_rings(m, starts, n);
  if (pole0) {
    const int p = m.add_vertex(Vec3(0.0, profile.front().y(), 0.0));
    m.uvs.emplace_back(0.5, 0.0);
    pole_fan(m, p, starts.front(), n, true);
  }
  if (pole1) {
    const int p = m.add_vertex(Vec3(0.0, profile.back().y(), 0.0));
    m.uvs.emplace_back(0.5, 1.0);
    pole_fan(m, p, starts.back(), n, false);
  }
  m.compute_normals();
  return m;
}

TriangleMesh sweep_tube(const Polyline& centreline, const std::vector<double>& radii, const SweepOptions& opt) {
  if (opt.segments < 3) throw InputError("sweep: segments = " + std::to_string(opt.segments) + " is below 3");
  const int np = centreline.size();
  if (np < 2) throw InputError("sweep: centreline needs at least 2 points");
  if (radii.size() != 1 && static_cast<int>(radii.size()) != np)
    throw InputError("sweep: " + std::to_string(radii.size()) + " radii for " + std::to_string(np) + " points");
  for (size_t i = 0; i < radii.size(); ++i)
    if (!std::isfinite(radii[i]) || radii[i] < 0.0)
      throw InputError("sweep: radius " + std::to_string(i) + " = " + std::to_string(radii[i]) +
                       " is negative or not finite");
  for (int i = 0; i < np; ++i)
    if (!centreline.points[i].allFinite()) throw InputError("sweep: centreline point " + std::to_string(i) + " is not finite");
  auto radius = [&](int i) { return radii.size() == 1 ? radii[0] : radii[i]; };
  const auto frames = centreline.rotation_minimizing_frames(opt.first_normal);
  const std::vector<double> s = centreline.arc_lengths();
  const double total = s.back() > 0.0 ? s.back() : 1.0;
  const int n = opt.segments;
  const double eps = 1e-12;
  const bool pole0 = opt.cap_start && radius(0) <= eps, pole1 = opt.cap_end && radius(np - 1) <= eps;
  TriangleMesh m;
  std::vector<int> starts;
  for (int i = pole0 ? 1 : 0; i < (pole1 ? np - 1 : np); ++i) {
    starts.push_back(m.vertex_count());
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * kPi * k / n;
      const Vec3 dir = std::cos(a) * frames[i].normal + std::sin(a) * frames[i].binormal;
      m.positions.push_back(centreline.points[i] + radius(i) * dir);
      m.uvs.emplace_back(static_cast<double>(k) / n, s[i] / total);
    }
  }
  if (starts.empty()) throw InputError("sweep: every radius is zero");
  // Rings go counter-clockwise about the tangent (normal -> binormal): faces point outward.
  stitch_rings(m, starts, n);
  auto cap = [&](int ring, const Vec3& centre, double v, bool at_start) {
    const int c = m.add_vertex(centre);
    m.uvs.emplace_back(0.5, v);
    pole_fan(m, c, ring, n, at_start);
  };
  if (opt.cap_start) cap(starts.front(), centreline.points.front(), 0.0, true);
  if (opt.cap_end) cap(starts.back(), centreline.points.back(), 1.0, false);
  m.compute_normals();
  return m;
}

TriangleMesh ellipsoid(const Vec3& radii, const Vec3& center, int rings, int segments) {
  if (!radii.allFinite() || radii.minCoeff() <= 0.0) throw InputError("ellipsoid: radii must be positive and finite");
  if (rings < 2 || segments < 3) throw InputError("ellipsoid: needs rings >= 2 and segments >= 3");
  std::vector<Vec2> profile;
  for (int i = 0; i <= rings; ++i) {
    const double th = kPi * i / rings;  // from the bottom pole to the top
    profile.emplace_back(std::sin(th), -std::cos(th));
  }
  profile.front().x() = 0.0;
  profile.back().x() = 0.0;
  TriangleMesh m = surface_of_revolution(profile, {segments});
  for (Vec3& p : m.positions) p = center + p.cwiseProduct(radii);
  m.compute_normals();
  return m;
}

TriangleMesh icosphere(double radius, int subdivisions, const Vec3& center) {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw InputError("icosphere: radius must be positive");
  if (subdivisions < 0 || subdivisions > 8)
    throw InputError("icosphere: subdivisions = " + std::to_string(subdivisions) + " is outside [0, 8]");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  const double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : v) m.positions.push_back(Vec3(p[0], p[1], p[2]).normalized());
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int idx = m.add_vertex((m.positions[a] + m.positions[b]).normalized());
      mid.emplace(key, idx);
      return idx;
    };
    std::vector<Triangle> next;
    next.reserve(m.triangles.size() * 4);
    for (const Triangle& f : m.triangles) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  m.normals = m.positions;
  for (Vec3& p : m.positions) p = center + radius * p;
  return m;
}

TriangleMesh box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  m.compute_normals();
  return m;
}

}  // namespace anthesis::core
