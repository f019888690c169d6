#include "ct/shaft.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/polyline.h"
#include "core/shapes.h"

namespace anthesis::ct {

double Shaft::length() const {
  double l = 0.0;
  for (size_t i = 1; i < axis.size(); ++i) l += (axis[i] - axis[i - 1]).norm();
  return l;
}

double Shaft::mean_radius() const {
  if (radii.empty()) return 0.0;
  double s = 0.0;
  for (const double r : radii) s += r;
  return s / static_cast<double>(radii.size());
}

namespace {

/// The tangent at axis point i by central differences (one-sided at the ends).
Vec3 tangent_at(const std::vector<Vec3>& a, size_t i) {
  const size_t lo = i > 0 ? i - 1 : 0, hi = std::min(i + 1, a.size() - 1);
  const Vec3 t = a[hi] - a[lo];
  return t.norm() > 1e-12 ? Vec3(t.normalized()) : Vec3::UnitZ();
}

}  // namespace

double ray_radius(const Preprocessed& pre, const Vec3& p, const Vec3& tangent, const ShaftOptions& opt, const OrganMask* mask) {
  if (!open_voxel(pre, p, nullptr)) return 0.0;
  const Vec3 t = tangent.normalized();
  const Vec3 u = core::any_perpendicular(t), w = t.cross(u).normalized();
  double sum = 0.0;
  for (int r = 0; r < opt.rays; ++r) {
    const double a = 2.0 * core::kPi * r / opt.rays;
    const Vec3 dir = std::cos(a) * u + std::sin(a) * w;
    double len = opt.max_ray;
    for (double s = opt.ray_step; s <= opt.max_ray; s += opt.ray_step)
      if (!open_voxel(pre, p + s * dir, mask)) {
        len = s - 0.5 * opt.ray_step;  // the boundary lies between the last sample inside and this one
        break;
      }
    sum += len;
  }
  return sum / opt.rays;
}

Shaft fit_shaft(const Metric& m, const std::vector<Vec3>& control, const ShaftOptions& opt, const OrganMask* mask) {
  if (control.size() < 2) throw InputError("a shaft needs at least 2 control points, got " + std::to_string(control.size()));
  if (opt.rays < 3) throw InputError("a shaft's radius needs at least 3 rays, got " + std::to_string(opt.rays));
  if (!(opt.max_ray > 0) || !(opt.ray_step > 0) || !(opt.axis_step > 0) || !std::isfinite(opt.max_ray))
    throw InputError("a shaft's ray length, ray step and axis step must be positive");
  Shaft s;
  s.fit = fit_curve(m, control, opt.curve);
  s.axis = resample(s.fit.points, opt.axis_step);
  s.radii.reserve(s.axis.size());
  for (size_t i = 0; i < s.axis.size(); ++i) s.radii.push_back(ray_radius(m.pre(), s.axis[i], tangent_at(s.axis, i), opt, mask));
  // Where the axis runs inside an organ already fitted (a pistil's base in the receptacle) the
  // rays stop at once: those points take the radius of the nearest point outside it.
  if (mask) {
    std::vector<int> inside(s.axis.size(), 0);
    for (size_t i = 0; i < s.axis.size(); ++i) inside[i] = !open_voxel(m.pre(), s.axis[i], mask) && open_voxel(m.pre(), s.axis[i], nullptr);
    for (size_t i = 0; i < s.axis.size(); ++i) {
      if (!inside[i]) continue;
      for (size_t off = 1; off < s.axis.size(); ++off) {
        if (i >= off && !inside[i - off]) { s.radii[i] = s.radii[i - off]; break; }
        if (i + off < s.axis.size() && !inside[i + off]) { s.radii[i] = s.radii[i + off]; break; }
      }
    }
  }
  if (opt.radius_smoothing > 0) {
    const std::vector<double> raw = s.radii;
    const ptrdiff_t w = opt.radius_smoothing, n = static_cast<ptrdiff_t>(raw.size());
    for (ptrdiff_t i = 0; i < n; ++i) {
      double sum = 0;
      int count = 0;
      for (ptrdiff_t j = std::max<ptrdiff_t>(0, i - w); j <= std::min(n - 1, i + w); ++j) sum += raw[static_cast<size_t>(j)], ++count;
      s.radii[static_cast<size_t>(i)] = sum / count;
    }
  }
  // The ends sit on the organ's tips, where half the rays leave at once: each end takes its
  // neighbour's radius so the caps close the tube at the organ's width.
  if (s.radii.size() >= 3) {
    s.radii.front() = std::max(s.radii.front(), s.radii[1]);
    s.radii.back() = std::max(s.radii.back(), s.radii[s.radii.size() - 2]);
  }
  return s;
}

core::TriangleMesh shaft_mesh(const Shaft& s, int segments) {
  core::Polyline line{s.axis, false};
  std::vector<double> radii = s.radii;
  for (double& r : radii) r = std::max(r, 0.25);  // a ray radius of 0 (a point off V_f) would pinch the tube
  return core::sweep_tube(line, radii, {.segments = segments, .first_normal = core::any_perpendicular(tangent_at(s.axis, 0))});
}

StemModel fit_stem(const Metric& m, std::vector<Vec3> control, const Vec3& up, const StemOptions& stem, const ShaftOptions& opt) {
  if (control.size() < 2) throw InputError("the stem needs at least 2 control points, got " + std::to_string(control.size()));
  if (!(stem.split >= 0.0 && stem.split < 1.0)) throw InputError("the stem's split must be in [0, 1), got " + std::to_string(stem.split));
  if (!std::isfinite(stem.top_radius)) throw InputError("the receptacle's top radius must be finite");
  std::stable_sort(control.begin(), control.end(), [&](const Vec3& a, const Vec3& b) { return a.dot(up) < b.dot(up); });
  StemModel out;
  out.shaft = fit_shaft(m, control, opt);
  const Shaft& s = out.shaft;
  const double length = s.length();
  double along = 0.0;
  out.split_index = 0;
  for (size_t i = 1; i < s.axis.size() && along + (s.axis[i] - s.axis[i - 1]).norm() <= stem.split * length; ++i) {
    along += (s.axis[i] - s.axis[i - 1]).norm();
    out.split_index = i;
  }
  out.top = s.axis.back();
  if (out.split_index >= 1) {
    Shaft lower;
    lower.axis.assign(s.axis.begin(), s.axis.begin() + static_cast<std::ptrdiff_t>(out.split_index) + 1);
    lower.radii.assign(s.radii.begin(), s.radii.begin() + static_cast<std::ptrdiff_t>(out.split_index) + 1);
    out.stem = shaft_mesh(lower, opt.segments);
  }
  // The receptacle: the rest of the axis, its top H replaced by the hemi-ellipsoid along the
  // top tangent, rings at radius R sqrt(1 - (z / H)^2) up to a pole at the axis' end.
  std::vector<double> from_top(s.axis.size(), 0.0);  // arc length to the top
  for (size_t i = s.axis.size() - 1; i-- > 0;) from_top[i] = from_top[i + 1] + (s.axis[i + 1] - s.axis[i]).norm();
  auto cut_for = [&](double h) {
    size_t c = out.split_index;
    while (c + 2 < s.axis.size() && from_top[c + 1] >= h) ++c;
    return c;
  };
  size_t cut = cut_for(stem.top_radius >= 0.0 ? stem.top_radius : s.radii[s.radii.size() >= 2 ? s.radii.size() - 2 : 0]);
  const double R = std::max(s.radii[cut], 0.25);
  if (stem.top_radius < 0.0) cut = cut_for(R);
  const double H = std::max(from_top[cut], 0.25);
  Shaft upper;
  upper.axis.assign(s.axis.begin() + static_cast<std::ptrdiff_t>(out.split_index), s.axis.begin() + static_cast<std::ptrdiff_t>(cut) + 1);
  upper.radii.assign(s.radii.begin() + static_cast<std::ptrdiff_t>(out.split_index), s.radii.begin() + static_cast<std::ptrdiff_t>(cut) + 1);
  const Vec3 base = s.axis[cut];
  out.axis_direction = (out.top - base).norm() > 1e-9 ? Vec3((out.top - base).normalized()) : tangent_at(s.axis, s.axis.size() - 1);
  const int rings = 8;
  for (int r = 1; r <= rings; ++r) {
    const double z = H * r / rings;
    upper.axis.push_back(base + z * out.axis_direction);
    upper.radii.push_back(r == rings ? 0.0 : R * std::sqrt(std::max(0.0, 1.0 - (z / H) * (z / H))));
  }
  out.top = upper.axis.back();
  core::Polyline line{upper.axis, false};
  std::vector<double> radii = upper.radii;
  for (size_t i = 0; i + 1 < radii.size(); ++i) radii[i] = std::max(radii[i], 0.25);
  out.receptacle = core::sweep_tube(line, radii, {.segments = opt.segments, .first_normal = core::any_perpendicular(out.axis_direction)});
  return out;
}

}  // namespace anthesis::ct
