// Template contour and surface of revolution in alternation (paper 001, Sec. 4.2).
#include "photo/surface_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/check.h"
#include "core/error.h"

namespace anthesis::photo {

namespace {

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

// Where the ray from `a` in unit direction `d` crosses the closed polyline: the distance along
// it, and the polyline's weight there (interpolated along the segment; 1 without weights).
struct Hit {
  double t = 0;
  double weight = 1;
};

std::vector<Hit> ray_crossings(const Vec2& a, const Vec2& d, const std::vector<Vec2>& loop, const std::vector<double>* weights) {
  std::vector<Hit> out;
  for (size_t i = 0; i < loop.size(); ++i) {
    const size_t j = (i + 1) % loop.size();
    const Vec2 p = loop[i], q = loop[j], e = q - p;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Vec2 w = p - a;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 0 && u >= 0 && u <= 1) out.push_back({t, weights ? (1 - u) * (*weights)[i] + u * (*weights)[j] : 1.0});
  }
  return out;
}

// A petal on the surface: its contour's chart points (arc length, angle relative to its tip).
struct OnSurface {
  std::vector<Vec2> chart;  // (s, angle - tip angle)
  std::vector<double> weight;  // each chart point's occlusion weight
  double tip_angle = 0;
  double axis = 0;          // main axis, relative to the tip
  bool ok = false;
};

// The integral of r(s) ds dphi over the polygon's part with phi <= cut (Green: the sum over its
// edges of R(s) dphi with R the integral of r, at each edge's midpoint), by Sutherland-Hodgman.
double area_left(const Revolution& surf, const std::vector<Vec2>& poly, double cut) {
  std::vector<Vec2> clipped;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const bool ina = a.y() <= cut, inb = b.y() <= cut;
    if (ina) clipped.push_back(a);
    if (ina != inb) clipped.push_back(a + (b - a) * ((cut - a.y()) / (b.y() - a.y())));
  }
  double area = 0;
  for (size_t i = 0; i < clipped.size(); ++i) {
    const Vec2 a = clipped[i], b = clipped[(i + 1) % clipped.size()];
    const double s = 0.5 * (a.x() + b.x());
    // R(s) = the integral of r from 0 to s, by the trapezoid rule on 8 steps.
    double integral = 0;
    for (int k = 0; k < 8; ++k) integral += 0.5 * (surf.profile_at(s * k / 8).y() + surf.profile_at(s * (k + 1) / 8).y()) * s / 8;
    area += integral * (b.y() - a.y());
  }
  return std::abs(area);
}

OnSurface back_project(const Revolution& surf, const Vec2& tip_pixel, const std::vector<Vec2>& contour, const std::vector<double>& weights,
                       const Vec2& o, int samples) {
  OnSurface out;
  const std::optional<Vec3> tip = surf.lift(Vec2(tip_pixel.x() - o.x(), o.y() - tip_pixel.y()));
  if (!tip) return out;
  out.tip_angle = surf.chart(*tip).y();
  for (size_t i = 0; i < contour.size(); ++i) {
    const Vec2& p = contour[i];
    const std::optional<Vec3> q = surf.lift(Vec2(p.x() - o.x(), o.y() - p.y()));
    if (!q) continue;
    const Vec2 c = surf.chart(*q);
    out.chart.emplace_back(c.x(), wrap(c.y() - out.tip_angle));
    out.weight.push_back(weights[i]);
  }
  if (out.chart.size() < static_cast<size_t>(samples) / 2) return out;
  // The main axis: the meridian halving the petal's area, by bisection.
  double lo = 1e300, hi = -1e300;
  for (const Vec2& c : out.chart) lo = std::min(lo, c.y()), hi = std::max(hi, c.y());
  const double total = area_left(surf, out.chart, hi + 1.0);
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (area_left(surf, out.chart, mid) < 0.5 * total ? lo : hi) = mid;
  }
  out.axis = 0.5 * (lo + hi);
  out.ok = total > 0;
  return out;
}

// The petal's contour in its own chart: (s, arc along the parallel from its main axis).
std::vector<Vec2> petal_chart(const Revolution& surf, const OnSurface& p) {
  std::vector<Vec2> out;
  for (const Vec2& c : p.chart) out.emplace_back(c.x(), surf.profile_at(c.x()).y() * (c.y() - p.axis));
  return out;
}

// C_t: the petals' charts averaged by polar samples about their mean centroid, each crossing
// weighted by the occlusion weight there (Sec. 4.5), plainly where every weight is 0.
std::vector<Vec2> average_template(const std::vector<std::vector<Vec2>>& charts, const std::vector<std::vector<double>>& weights, int samples) {
  double uc = 0;
  for (const auto& c : charts) {
    double u = 0;
    for (const Vec2& p : c) u += p.x();
    uc += u / static_cast<double>(c.size());
  }
  uc /= static_cast<double>(charts.size());
  const Vec2 centre(uc, 0);
  std::vector<Vec2> out;
  for (int j = 0; j < samples; ++j) {
    const double a = 2 * M_PI * j / samples;
    const Vec2 d(std::cos(a), std::sin(a));
    double sum = 0, plain = 0, wsum = 0;
    int n = 0;
    for (size_t k = 0; k < charts.size(); ++k) {
      const std::vector<Hit> hits = ray_crossings(centre, d, charts[k], &weights[k]);
      if (hits.empty()) continue;
      const Hit far = *std::max_element(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
      sum += far.weight * far.t;
      wsum += far.weight;
      plain += far.t;
      ++n;
    }
    if (n > 0) out.push_back(centre + d * (wsum > 1e-6 ? sum / wsum : plain / n));
  }
  return out;
}

double contour_error(const Revolution& surf, const std::vector<Vec2>& tmpl, const std::vector<double>& axes,
                     const std::vector<std::vector<Vec2>>& observed, const Vec2& o) {
  double total = 0;
  int n = 0;
  for (size_t p = 0; p < axes.size(); ++p) {
    if (observed[p].empty()) continue;
    const std::vector<Vec2> image = project_template(surf, tmpl, axes[p], o);
    double a = 0, b = 0;
    for (const Vec2& q : image) a += distance_to_polyline(q, observed[p], true);
    for (const Vec2& q : observed[p]) b += distance_to_polyline(q, image, true);
    total += 0.5 * (a / static_cast<double>(image.size()) + b / static_cast<double>(observed[p].size()));
    ++n;
  }
  return n ? total / n : std::numeric_limits<double>::infinity();
}

// A cubic through the apex by weighted least squares: c1 t + c2 t^2 + c3 t^3 (c0 = 0).
Eigen::Vector4d fit_cubic(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& w) {
  const int first = 1;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(t.size()), 4 - first);
  Eigen::VectorXd b(static_cast<Eigen::Index>(t.size()));
  for (size_t i = 0; i < t.size(); ++i) {
    for (int k = first; k < 4; ++k) a(static_cast<Eigen::Index>(i), k - first) = w[i] * std::pow(t[i], k);
    b[static_cast<Eigen::Index>(i)] = w[i] * y[i];
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  Eigen::Vector4d c = Eigen::Vector4d::Zero();
  for (int k = first; k < 4; ++k) c[k] = x[k - first];
  return c;
}

double cubic(const Eigen::Vector4d& c, double t) { return c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t; }

// Fig. 6(b-c): where the template's images cross each circle (the blue points), the ray from the
// circle's ellipse centre through them meets the observed contours (yellow). The paper rescales
// each circle's radius so its blue points land on the yellow ones (its height kept), then fits a
// cubic r(t). With `move_heights` (the parametric generatrix) the circle's height moves
// too: its image is the ellipse z P R + r P u(phi), so (z, r) are a linear least-squares fit of
// the yellow points at the blue points' angles (a little of the present height kept, for front
// views where P R vanishes), and cubics z(t) and r(t) through the apex follow.
Revolution update_surface(const Revolution& surf, const std::vector<Vec2>& tmpl, const std::vector<double>& axes,
                          const std::vector<std::vector<Vec2>>& observed, const std::vector<std::vector<double>>& weights, const Vec2& o,
                          const SurfaceFitOptions& opt) {
  const int circles = opt.circles;
  const double length = surf.length();
  const Vec3 r = surf.axis.normalized();
  const Vec2 pr(r.x(), -r.y());  // the image of R (pixels a unit of height)
  std::vector<double> t_k, z_k, r_k, w_k;
  for (int k = 1; k <= circles; ++k) {
    const double s = length * k / circles;
    const Vec2 zr = surf.profile_at(s);
    if (zr.y() < 1e-6) continue;
    const Vec2 centre = project_to_image(zr.x() * r, o);
    double num = 0, den = 0;
    Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
    Eigen::Vector2d atb = Eigen::Vector2d::Zero();
    int count = 0;
    for (size_t p = 0; p < axes.size(); ++p) {
      if (observed[p].empty()) continue;
      for (size_t i = 0; i < tmpl.size(); ++i) {
        const Vec2 a = tmpl[i], b = tmpl[(i + 1) % tmpl.size()];
        if ((a.x() - s) * (b.x() - s) > 0 || a.x() == b.x()) continue;
        const double v = a.y() + (b.y() - a.y()) * (s - a.x()) / (b.x() - a.x());
        const double angle = axes[p] + v / zr.y();
        const Vec2 blue = project_to_image(surf.at(s, angle), o);
        const Vec2 d = blue - centre;
        const double rho = d.norm() / zr.y();
        if (d.norm() < 1e-9) continue;
        const std::vector<Hit> hits = ray_crossings(centre, d.normalized(), observed[p], &weights[p]);
        if (hits.empty()) continue;
        const Hit hit = *std::min_element(hits.begin(), hits.end(), [&](const Hit& x, const Hit& y) { return std::abs(x.t - d.norm()) < std::abs(y.t - d.norm()); });
        const double lambda = hit.t, weight = hit.weight;  // an occluded point counts less (Sec. 4.5)
        // Near o a petal's sides run along the rays from the centre, which then meet the
        // contour only far out: such a crossing says nothing of the circle.
        if (std::abs(lambda - d.norm()) > opt.max_jump * d.norm()) continue;
        if (weight <= 0) continue;
        num += weight * rho * lambda;
        den += weight * rho * rho;
        const Vec2 yellow = centre + d.normalized() * lambda;
        const Vec3 u = std::cos(angle) * surf.e1() + std::sin(angle) * surf.e2();
        Eigen::Matrix2d m;  // columns: the image of a unit of height, of a unit of radius
        m << pr.x(), u.x(), pr.y(), -u.y();
        ata += weight * m.transpose() * m;
        atb += weight * m.transpose() * Eigen::Vector2d(yellow.x() - o.x(), yellow.y() - o.y());
        ++count;
      }
    }
    if (count < 2 || den <= 0) continue;
    double height = zr.x(), radius = num / den;
    if (opt.move_heights) {
      const double keep = opt.height_prior * count;
      ata(0, 0) += keep;
      atb[0] += keep * zr.x();
      const Eigen::Vector2d x = ata.ldlt().solve(atb);
      if (x.allFinite() && x[1] > 0) height = x[0], radius = x[1];
    }
    t_k.push_back(s / length);
    z_k.push_back(height);
    r_k.push_back(radius);
    w_k.push_back(std::sqrt(static_cast<double>(count)));
  }
  if (t_k.size() < 3) return surf;
  const Eigen::Vector4d cr = fit_cubic(t_k, r_k, w_k);
  const Eigen::Vector4d cz = opt.move_heights ? fit_cubic(t_k, z_k, w_k) : Eigen::Vector4d::Zero();
  // Beyond the last circle with crossings the cubics would be extrapolated: the generatrix goes
  // on along its tangent there.
  const double last = t_k.back();
  auto slope = [&](const Eigen::Vector4d& c) { return c[1] + 2 * c[2] * last + 3 * c[3] * last * last; };
  Revolution out = surf;
  out.profile.clear();
  for (int k = 0; k <= circles; ++k) {
    const double t = static_cast<double>(k) / circles;
    const double u = std::min(t, last), beyond = std::max(0.0, t - last);
    const double z = opt.move_heights ? cubic(cz, u) + beyond * slope(cz) : surf.profile_at(length * t).x();
    out.profile.emplace_back(z, std::max(0.0, cubic(cr, u) + beyond * slope(cr)));
  }
  return out;
}

}  // namespace

std::vector<Vec2> project_template(const Revolution& surface, const std::vector<Vec2>& template_contour, double main_axis, const Vec2& o) {
  std::vector<Vec2> out;
  for (const Vec2& q : template_contour) {
    const double radius = std::max(surface.profile_at(q.x()).y(), 1e-6);
    out.push_back(project_to_image(surface.at(q.x(), main_axis + q.y() / radius), o));
  }
  return out;
}

SurfaceFit fit_surface(const Revolution& start, const std::vector<PetalContour>& petals, const Vec2& o, const SurfaceFitOptions& opt,
                       const std::vector<std::vector<double>>* weights) {
  core::require_range("surface.circles", opt.circles, 3, 200);
  core::require_range("surface.max_rounds", opt.max_rounds, 0, 100);
  core::require_range("surface.min_gain", opt.min_gain, 0.0, 1.0);
  core::require_range("surface.contour_samples", opt.contour_samples, 16, 10000);
  core::require_range("surface.template_samples", opt.template_samples, 16, 10000);
  core::require_range("surface.height_prior", opt.height_prior, 0.0, 1e6);
  core::require_range("surface.max_jump", opt.max_jump, 0.01, 10.0);
  if (petals.size() < 2) throw InputError("surface: " + std::to_string(petals.size()) + " petals; the template needs at least 2");
  if (weights && weights->size() != petals.size())
    throw InputError("surface: " + std::to_string(weights->size()) + " weight lists for " + std::to_string(petals.size()) + " petals");
  // Each contour resampled, with the weight of the nearest point of the contour as given.
  std::vector<std::vector<Vec2>> observed;
  std::vector<std::vector<double>> observed_weights;
  for (size_t p = 0; p < petals.size(); ++p) {
    observed.push_back(resample_loop(petals[p].contour, opt.contour_samples));
    std::vector<double> w(observed.back().size(), 1.0);
    const std::vector<double>* given = weights ? &(*weights)[p] : nullptr;
    if (given && given->size() == petals[p].contour.size())
      for (size_t i = 0; i < w.size(); ++i) {
        double best = 1e300;
        for (size_t j = 0; j < given->size(); ++j)
          if (const double d = (petals[p].contour[j] - observed.back()[i]).squaredNorm(); d < best) best = d, w[i] = (*given)[j];
      }
    observed_weights.push_back(std::move(w));
  }

  // One round's template and axes on a surface; the error of that template on that surface.
  struct Round {
    std::vector<Vec2> tmpl;
    std::vector<double> axes;
    std::vector<std::vector<Vec2>> used;  // observed contours of the petals that back-projected
    double error = std::numeric_limits<double>::infinity();
  };
  auto analyse = [&](const Revolution& surf) {
    Round r;
    std::vector<std::vector<Vec2>> charts;
    std::vector<std::vector<double>> chart_weights;
    for (size_t p = 0; p < petals.size(); ++p) {
      const OnSurface s = back_project(surf, petals[p].tip, observed[p], observed_weights[p], o, opt.contour_samples);
      r.axes.push_back(s.ok ? wrap(s.tip_angle + s.axis) : 0.0);
      r.used.push_back(s.ok ? observed[p] : std::vector<Vec2>{});
      if (s.ok) charts.push_back(petal_chart(surf, s)), chart_weights.push_back(s.weight);
    }
    if (charts.size() < 2) return r;
    r.tmpl = average_template(charts, chart_weights, opt.template_samples);
    if (r.tmpl.size() >= 3) r.error = contour_error(surf, r.tmpl, r.axes, r.used, o);
    return r;
  };

  SurfaceFit out;
  out.surface = start;
  Round best = analyse(start);
  out.errors.push_back(best.error);
  for (int round = 0; round < opt.max_rounds && std::isfinite(best.error); ++round) {
    const Revolution next = update_surface(out.surface, best.tmpl, best.axes, best.used, observed_weights, o, opt);
    const Round r = analyse(next);
    if (!(r.error < best.error * (1.0 - opt.min_gain))) break;
    out.surface = next;
    best = r;
    out.errors.push_back(r.error);
    ++out.rounds;
  }
  out.template_contour = best.tmpl;
  out.main_axes = best.axes;
  for (const auto& u : best.used) out.placed.push_back(u.empty() ? 0 : 1);
  return out;
}

}  // namespace anthesis::photo
