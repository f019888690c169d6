#include "core/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace anthesis::core {

double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& points) {
  if (points.empty()) return std::numeric_limits<double>::infinity();
  double best = (points.front() - p).norm();
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec3 a = points[i], ab = points[i + 1] - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

Vec3 any_perpendicular(const Vec3& v) {
  const Vec3 a = std::abs(v.x()) < 0.9 * v.norm() ? Vec3::UnitX() : Vec3::UnitY();
  return v.cross(a).normalized();
}

double Polyline::length() const {
  const std::vector<double> s = arc_lengths();
  double len = s.empty() ? 0.0 : s.back();
  if (closed && points.size() > 1) len += (points.front() - points.back()).norm();
  return len;
}

std::vector<double> Polyline::arc_lengths() const {
  std::vector<double> s(points.size(), 0.0);
  for (size_t i = 1; i < points.size(); ++i) s[i] = s[i - 1] + (points[i] - points[i - 1]).norm();
  return s;
}

Vec3 Polyline::point_at(double s) const {
  if (points.empty()) throw InputError("polyline: point_at on an empty polyline");
  std::vector<Vec3> pts = points;
  if (closed) pts.push_back(points.front());
  double acc = 0.0;
  s = std::max(0.0, s);
  for (size_t i = 1; i < pts.size(); ++i) {
    const double seg = (pts[i] - pts[i - 1]).norm();
    if (acc + seg >= s && seg > 0.0) return pts[i - 1] + (pts[i] - pts[i - 1]) * ((s - acc) / seg);
    acc += seg;
  }
  return pts.back();
}

Polyline Polyline::resampled(int count) const {
  if (count < 2) throw InputError("polyline: resample count = " + std::to_string(count) + " is below 2");
  if (points.size() < 2) throw InputError("polyline: cannot resample fewer than 2 points");
  const double len = length();
  if (!(len > 0.0)) throw InputError("polyline: cannot resample a zero-length polyline");
  std::vector<Vec3> pts = points;
  if (closed) pts.push_back(points.front());
  Polyline out;
  out.closed = closed;
  out.points.reserve(count);
  const double step = closed ? len / count : len / (count - 1);
  size_t seg = 1;
  double seg_start = 0.0;
  for (int i = 0; i < count; ++i) {
    const double s = (i == count - 1 && !closed) ? len : i * step;
    while (seg < pts.size() - 1 && seg_start + (pts[seg] - pts[seg - 1]).norm() < s) {
      seg_start += (pts[seg] - pts[seg - 1]).norm();
      ++seg;
    }
    const double l = (pts[seg] - pts[seg - 1]).norm();
    const double f = l > 0.0 ? std::clamp((s - seg_start) / l, 0.0, 1.0) : 0.0;
    out.points.push_back(pts[seg - 1] + f * (pts[seg] - pts[seg - 1]));
  }
  return out;
}

std::vector<Vec3> Polyline::tangents() const {
  const int n = size();
  std::vector<Vec3> t(n, Vec3::UnitX());
  if (n < 2) return t;
  for (int i = 0; i < n; ++i) {
    Vec3 d;
    if (closed)
      d = points[(i + 1) % n] - points[(i + n - 1) % n];
    else if (i == 0)
      d = points[1] - points[0];
    else if (i == n - 1)
      d = points[n - 1] - points[n - 2];
    else
      d = points[i + 1] - points[i - 1];
    const double len = d.norm();
    t[i] = len > 0.0 ? Vec3(d / len) : (i > 0 ? t[i - 1] : Vec3(Vec3::UnitX()));
  }
  return t;
}

std::vector<Frame> Polyline::rotation_minimizing_frames(const Vec3& first_normal) const {
  const std::vector<Vec3> t = tangents();
  const int n = size();
  std::vector<Frame> frames(n);
  if (n == 0) return frames;
  Vec3 r = first_normal - first_normal.dot(t[0]) * t[0];
  r = r.norm() > 1e-9 ? Vec3(r.normalized()) : any_perpendicular(t[0]);
  frames[0] = {t[0], r, t[0].cross(r)};
  for (int i = 0; i + 1 < n; ++i) {
    // Double reflection: reflect by the chord's bisector plane, then by the tangent's.
    const Vec3 v1 = points[i + 1] - points[i];
    const double c1 = v1.dot(v1);
    Vec3 ri = frames[i].normal;
    if (c1 > 0.0) {
      const Vec3 rl = ri - (2.0 / c1) * v1.dot(ri) * v1;
      const Vec3 tl = t[i] - (2.0 / c1) * v1.dot(t[i]) * v1;
      const Vec3 v2 = t[i + 1] - tl;
      const double c2 = v2.dot(v2);
      ri = c2 > 0.0 ? Vec3(rl - (2.0 / c2) * v2.dot(rl) * v2) : rl;
    }
    ri = ri - ri.dot(t[i + 1]) * t[i + 1];
    ri = ri.norm() > 1e-12 ? Vec3(ri.normalized()) : any_perpendicular(t[i + 1]);
    frames[i + 1] = {t[i + 1], ri, t[i + 1].cross(ri)};
  }
  return frames;
}

}  // namespace anthesis::core
