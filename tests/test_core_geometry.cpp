// Curve fitting, NURBS, point clouds, sampling and closest points of core, each against an
// independent computation: the analytic curve, a brute-force search, a known distribution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/bspline.h"
#include "core/closest_point.h"
#include "core/curve_fit.h"
#include "core/error.h"
#include "core/nurbs.h"
#include "core/point_cloud.h"
#include "core/random.h"
#include "core/sampling.h"
#include "core/shapes.h"
#include "test_util.h"

using namespace anthesis;
using namespace anthesis::core;

namespace {

/// Largest distance between corresponding points of two equally long lists.
double max_gap(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

/// A wavy clamped cubic in 3D with 8 control points.
BSplineCurve wavy_curve() {
  return BSplineCurve({Vec3(0, 0, 0), Vec3(1, 2, 0), Vec3(2, -1, 0.5), Vec3(3, 1.5, 1), Vec3(4, -0.5, 0.2), Vec3(5, 2, -0.4),
                       Vec3(6, 0, 0.3), Vec3(7, 1, 0)});
}

/// Points on the unit circle in the xy plane, counter-clockwise from +x, end not repeated.
std::vector<Vec3> circle_points(int count, double radius = 1.0) {
  std::vector<Vec3> pts;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * kPi * i / count;
    pts.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return pts;
}

double brute_distance(const TriangleMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Triangle& t : m.triangles)
    best = std::min(best, (p - closest_point_on_triangle(p, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]).point).norm());
  return best;
}

/// A soup of random triangles in [-1, 1]^3, sizes from a hundredth to a half, with two
/// degenerate ones (a needle and a point).
TriangleMesh random_soup(Random& rng, int count) {
  TriangleMesh m;
  for (int i = 0; i < count; ++i) {
    const Vec3 c(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double s = std::pow(10.0, rng.uniform(-2, std::log10(0.5)));
    const int a = m.add_vertex(c + s * rng.unit_vector());
    const int b = m.add_vertex(c + s * rng.unit_vector());
    const int d = m.add_vertex(c + s * rng.unit_vector());
    m.add_triangle(a, b, d);
  }
  const int a = m.add_vertex(Vec3(0.3, 0.3, 0.3)), b = m.add_vertex(Vec3(0.6, 0.6, 0.6)), c = m.add_vertex(Vec3(0.45, 0.45, 0.45));
  m.add_triangle(a, b, c);  // collinear corners
  const int p = m.add_vertex(Vec3(-0.5, 0.2, 0.1));
  m.add_triangle(p, p, p);
  return m;
}

}  // namespace

// --- B-spline fitting ---------------------------------------------------------------------

TEST(CurveFit, RecoversACubicWithTheSameKnots) {
  const BSplineCurve truth = wavy_curve();
  std::vector<Vec3> pts;
  std::vector<double> t;
  for (int k = 0; k < 200; ++k) {
    t.push_back(k / 199.0);
    pts.push_back(truth.evaluate(t.back()));
  }
  CurveFitOptions o;
  o.control_points = 8;
  // At the sampling parameters the fit is a linear solve of an exact system.
  o.parameters = t;
  const CurveFit exact = fit_bspline_curve(pts, o);
  EXPECT_LT(exact.max_error, 1e-12);
  EXPECT_LT(max_gap(exact.curve.control_points(), truth.control_points()), 1e-10);
  EXPECT_FALSE(exact.regularized);
  // From chord-length parameters, the corrections find the curve.
  o.parameters.clear();
  const CurveFit first = fit_bspline_curve(pts, o);
  EXPECT_GT(first.max_error, 1e-4);  // chord length is not this curve's parameter
  o.correction_iterations = 30;
  const CurveFit corrected = fit_bspline_curve(pts, o);
  EXPECT_LT(corrected.max_error, 1e-9) << corrected.iterations << " iterations";
  EXPECT_LE(corrected.iterations, 15);  // Gauss-Newton: the error falls quadratically
  EXPECT_LT(corrected.rms_error, corrected.max_error + 1e-300);
  EXPECT_LT(max_gap(corrected.curve.control_points(), truth.control_points()), 1e-7);
  for (size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(corrected.parameters[k], t[k], 1e-7) << k;
}

TEST(CurveFit, CircleWithTwelveControlPoints) {
  // A closed cubic of 12 control points is within 1.12e-4 of the unit circle (measured
  // 1.1137e-4 at the points' nearest points, RMS 7.3e-5 after the corrections, 7.7e-5 before).
  const std::vector<Vec3> pts = circle_points(360);
  CurveFitOptions o;
  o.control_points = 12;
  o.type = KnotType::Closed;
  const CurveFit plain = fit_bspline_curve(pts, o);
  EXPECT_LT(plain.max_error, 1.12e-4);
  o.correction_iterations = 20;
  const CurveFit fit = fit_bspline_curve(pts, o);
  EXPECT_LT(fit.max_error, 1.12e-4);
  EXPECT_GT(fit.max_error, 1.0e-4);  // the figure itself, not just a bound
  EXPECT_LT(fit.rms_error, 7.4e-5);
  EXPECT_LT(fit.rms_error, plain.rms_error);
  EXPECT_GT(fit.iterations, 0);
  // Radially, between the samples too: the curve hugs the circle everywhere.
  double worst = 0.0;
  for (const Vec3& p : fit.curve.sample(2000)) worst = std::max(worst, std::abs(p.norm() - 1.0));
  EXPECT_LT(worst, 1.12e-4);
  EXPECT_EQ(static_cast<int>(fit.curve.control_points().size()), 12 + 3);  // with the wrapped repeats
}

TEST(CurveFit, ClosedFitsArePeriodic) {
  // An irregular loop (a wobbly ellipse, unevenly sampled): the fit is C2 across its seam.
  std::vector<Vec3> pts;
  Random rng(4);
  for (int i = 0; i < 150; ++i) {
    const double a = 2 * kPi * (i + 0.4 * rng.uniform()) / 150;
    pts.emplace_back(2 * std::cos(a) + 0.1 * std::cos(5 * a), std::sin(a), 0.3 * std::sin(3 * a));
  }
  for (const Parameterization par : {Parameterization::ChordLength, Parameterization::Centripetal, Parameterization::Uniform}) {
    CurveFitOptions o;
    o.control_points = 16;
    o.type = KnotType::Closed;
    o.parameterization = par;
    o.correction_iterations = 5;
    const CurveFit fit = fit_bspline_curve(pts, o);
    EXPECT_LT(fit.max_error, 0.02);
    const BSplineCurve& c = fit.curve;
    EXPECT_LT((c.evaluate(0.0) - c.evaluate(1.0)).norm(), 1e-12);
    EXPECT_LT((c.derivative(0.0, 1) - c.derivative(1.0, 1)).norm(), 1e-9 * c.derivative(0.0, 1).norm());
    EXPECT_LT((c.derivative(0.0, 2) - c.derivative(1.0, 2)).norm(), 1e-9 * c.derivative(0.0, 2).norm());
    // And continuous at the seam from inside: one-sided limits agree.
    EXPECT_LT((c.derivative(1e-9, 2) - c.derivative(1.0 - 1e-9, 2)).norm(), 1e-4 * c.derivative(0.0, 2).norm());
    for (double t : fit.parameters) {
      EXPECT_GE(t, 0.0);
      EXPECT_LT(t, 1.0);
    }
  }
}

TEST(CurveFit, SmoothingWeightsAndFixedEnds) {
  // A noisy arc: smoothing trades fit for less bending; fixed ends are met exactly; a heavily
  // weighted point is followed more closely.
  Random rng(7);
  std::vector<Vec3> pts;
  for (int k = 0; k < 120; ++k) {
    const double a = kPi * k / 119;
    pts.emplace_back(std::cos(a) + 0.01 * rng.normal(), std::sin(a) + 0.01 * rng.normal(), 0.01 * rng.normal());
  }
  auto bending = [](const BSplineCurve& c) {
    double e = 0.0;
    for (int i = 0; i < 1000; ++i) e += c.derivative((i + 0.5) / 1000, 2).squaredNorm() / 1000;
    return e;
  };
  CurveFitOptions o;
  o.control_points = 30;
  const CurveFit rough = fit_bspline_curve(pts, o);
  o.smoothing = 1e-5;
  const CurveFit smooth = fit_bspline_curve(pts, o);
  EXPECT_LT(bending(smooth.curve), 0.2 * bending(rough.curve));
  EXPECT_GT(smooth.rms_error, rough.rms_error);
  EXPECT_LT(smooth.rms_error, 0.02);  // still near the arc, whose noise is 0.01 a coordinate
  o.fix_ends = true;
  const CurveFit ends = fit_bspline_curve(pts, o);
  EXPECT_LT((ends.curve.evaluate(0.0) - pts.front()).norm(), 1e-14);
  EXPECT_LT((ends.curve.evaluate(1.0) - pts.back()).norm(), 1e-14);
  o.fix_ends = false;
  o.weights.assign(pts.size(), 1.0);
  o.weights[60] = 1000.0;
  const CurveFit weighted = fit_bspline_curve(pts, o);
  EXPECT_LT((weighted.curve.evaluate(weighted.parameters[60]) - pts[60]).norm(),
            0.5 * (smooth.curve.evaluate(smooth.parameters[60]) - pts[60]).norm());
}

TEST(CurveFit, ALeafSliceAsAClampedNurbsOfTwentyControlPoints) {
  // Paper 003 Sec. 4.2: a leaf's cross-section (a flat, slightly cupped arc) fitted by a clamped
  // curve of 20 control points, held as a NURBS.
  std::vector<Vec3> pts;
  for (int k = 0; k < 80; ++k) {
    const double x = -1.0 + 2.0 * k / 79;
    pts.emplace_back(x, 0.15 * x * x + 0.02 * std::sin(6 * x), 0.0);
  }
  CurveFitOptions o;
  o.correction_iterations = 10;
  const CurveFit fit = fit_bspline_curve(pts, o);
  EXPECT_LT(fit.max_error, 1e-5);
  const NurbsCurve profile(fit.curve);
  EXPECT_EQ(profile.control_points().size(), 20u);
  EXPECT_FALSE(profile.closed());
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 100.0;
    EXPECT_LT((profile.evaluate(t) - fit.curve.evaluate(t)).norm(), 1e-14);
    EXPECT_LT((profile.derivative(t, 1) - fit.curve.derivative(t, 1)).norm(), 1e-12);
    EXPECT_LT((profile.derivative(t, 2) - fit.curve.derivative(t, 2)).norm(), 1e-10);
  }
}

TEST(CurveFit, BadInputIsNamed) {
  const std::vector<Vec3> pts = circle_points(10);
  auto message = [&](CurveFitOptions o, const std::vector<Vec3>& p) {
    try {
      fit_bspline_curve(p, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({.control_points = 12}, pts).find("fewer than control_points = 12"), std::string::npos);
  EXPECT_NE(message({.control_points = 5, .degree = 8}, pts).find("degree"), std::string::npos);
  EXPECT_NE(message({.control_points = 5, .degree = 1, .smoothing = 1.0}, pts).find("degree >= 2"), std::string::npos);
  EXPECT_NE(message({.control_points = 5, .smoothing = -1.0}, pts).find("smoothing"), std::string::npos);
  EXPECT_NE(message({.control_points = 5, .type = KnotType::Closed, .fix_ends = true}, pts).find("fix_ends"), std::string::npos);
  EXPECT_NE(message({.control_points = 5, .weights = {1, 2}}, pts).find("2 weights for 10 points"), std::string::npos);
  EXPECT_NE(message({.control_points = 4}, std::vector<Vec3>(6, Vec3(1, 1, 1))).find("coincide"), std::string::npos);
  std::vector<double> back(10, 0.5);
  back[3] = 0.2;
  EXPECT_NE(message({.control_points = 5, .parameters = back}, pts).find("parameters[3]"), std::string::npos);
}

TEST(CurveFit, CircleFitInATiltedPlane) {
  const Vec3 center(0.3, -0.2, 1.0), normal = Vec3(1, 2, 2).normalized();
  const Vec3 x = any_perpendicular(normal), y = normal.cross(x);
  std::vector<Vec3> exact, noisy;
  Random rng(3);
  for (int k = 0; k < 60; ++k) {
    const double a = 0.5 + 4.0 * k / 59;  // an arc of 230 degrees
    exact.push_back(center + 0.04 * (std::cos(a) * x + std::sin(a) * y));
    noisy.push_back(exact.back() + 0.0005 * Vec3(rng.normal(), rng.normal(), rng.normal()));
  }
  const CircleFit e = fit_circle(exact);
  EXPECT_TRUE(e.converged);
  EXPECT_LT((e.center - center).norm(), 1e-12);
  EXPECT_NEAR(e.radius, 0.04, 1e-12);
  EXPECT_NEAR(std::abs(e.normal.dot(normal)), 1.0, 1e-12);
  EXPECT_LT(e.max_error, 1e-12);
  EXPECT_LT((e.curve().evaluate(0.0) - exact.front()).norm(), 1e-12);  // starts at the first point
  const CircleFit n = fit_circle(noisy);
  EXPECT_LT((n.center - center).norm(), 0.0005);
  EXPECT_NEAR(n.radius, 0.04, 0.0005);
  EXPECT_NEAR(n.rms_error, 0.0005 * std::sqrt(2.0), 0.0003);  // two of three noise directions leave the circle
  EXPECT_THROW(fit_circle({Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2)}), InputError);
}

// --- NURBS --------------------------------------------------------------------------------

TEST(Nurbs, CircleIsExactlyACircle) {
  const Vec3 center(1, 2, 3), normal = Vec3(0.2, -1, 0.5).normalized();
  const NurbsCurve c = nurbs_circle(center, 0.7, normal, Vec3(1, 0, 0));
  EXPECT_TRUE(c.closed());
  EXPECT_EQ(c.degree(), 2);
  EXPECT_EQ(c.control_points().size(), 9u);
  double worst = 0.0, off_plane = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double t = i / 1000.0;
    const Vec3 p = c.evaluate(t);
    worst = std::max(worst, std::abs((p - center).norm() - 0.7));
    off_plane = std::max(off_plane, std::abs((p - center).dot(normal)));
    // Tangent perpendicular to the radius, turning counter-clockwise about the normal.
    const Vec3 d = c.derivative(t, 1);
    EXPECT_LT(std::abs(d.normalized().dot((p - center).normalized())), 1e-12) << t;
    EXPECT_GT((p - center).cross(d).dot(normal), 0.0) << t;
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(off_plane, 1e-12);
  // Starts on the side of `start`, made perpendicular to the normal.
  const Vec3 x = (Vec3(1, 0, 0) - Vec3(1, 0, 0).dot(normal) * normal).normalized();
  EXPECT_LT((c.evaluate(0.0) - (center + 0.7 * x)).norm(), 1e-12);
  // Closed and C1 across the seam; t wraps around.
  EXPECT_LT((c.evaluate(1.0) - c.evaluate(0.0)).norm(), 1e-15);
  EXPECT_LT((c.evaluate(1.25) - c.evaluate(0.25)).norm(), 1e-12);
  EXPECT_LT((c.derivative(1.0 - 1e-12, 1) - c.derivative(0.0, 1)).norm(), 1e-9);
  const Polyline loop = c.polyline(64);
  EXPECT_TRUE(loop.closed);
  EXPECT_NEAR(loop.length(), 2 * kPi * 0.7, 2 * kPi * 0.7 * 2e-3);
  EXPECT_THROW(nurbs_circle(center, 0.0), InputError);
  EXPECT_THROW(nurbs_circle(center, 1.0, Vec3::Zero()), InputError);
}

TEST(Nurbs, RationalDerivativesMatchFiniteDifferences) {
  const NurbsCurve c = NurbsCurve::clamped({Vec3(0, 0, 0), Vec3(1, 2, 0), Vec3(2, -1, 1), Vec3(3, 1, 0), Vec3(4, 0, 2), Vec3(5, 1, 1)},
                                           {1.0, 0.5, 2.0, 1.0, 3.0, 1.0});
  EXPECT_LT((c.evaluate(0.0) - Vec3(0, 0, 0)).norm(), 1e-15);  // clamped: through the end points
  EXPECT_LT((c.evaluate(1.0) - Vec3(5, 1, 1)).norm(), 1e-15);
  const double h = 1e-5;
  for (double t : {0.05, 0.2, 0.37, 0.5, 0.81, 0.95}) {
    const Vec3 fd1 = (c.evaluate(t + h) - c.evaluate(t - h)) / (2 * h);
    const Vec3 fd2 = (c.evaluate(t + h) - 2 * c.evaluate(t) + c.evaluate(t - h)) / (h * h);
    EXPECT_LT((c.derivative(t, 1) - fd1).norm(), 1e-6 * (1 + fd1.norm())) << t;
    EXPECT_LT((c.derivative(t, 2) - fd2).norm(), 1e-3 * (1 + fd2.norm())) << t;
  }
  // Equal weights make it the B-spline on the same points.
  const BSplineCurve b({Vec3(0, 0, 0), Vec3(1, 2, 0), Vec3(2, -1, 1), Vec3(3, 1, 0), Vec3(4, 0, 2)});
  const NurbsCurve same = NurbsCurve::clamped(b.control_points(), std::vector<double>(5, 2.5));
  for (int i = 0; i <= 50; ++i) EXPECT_LT((same.evaluate(i / 50.0) - b.evaluate(i / 50.0)).norm(), 1e-14);
  // A closed B-spline stays closed and C2 as a NURBS.
  const BSplineCurve loop(circle_points(7), KnotType::Closed);
  const NurbsCurve nloop(loop);
  EXPECT_TRUE(nloop.closed());
  for (int i = 0; i <= 50; ++i) EXPECT_LT((nloop.evaluate(i / 50.0) - loop.evaluate(i / 50.0)).norm(), 1e-14);
  EXPECT_LT((nloop.derivative(0.0, 2) - nloop.derivative(1.0 - 1e-12, 2)).norm(), 1e-6);
}

TEST(Nurbs, BadInputIsNamed) {
  const std::vector<Vec3> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 0, 0)};
  const std::vector<double> k = {0, 0, 0, 0, 1, 1, 1, 1};
  EXPECT_NO_THROW(NurbsCurve(p, {1, 1, 1, 1}, k, 3));
  EXPECT_THROW(NurbsCurve(p, {1, 0, 1, 1}, k, 3), InputError);      // weight 0
  EXPECT_THROW(NurbsCurve(p, {1, 1, 1}, k, 3), InputError);         // too few weights
  EXPECT_THROW(NurbsCurve(p, {1, 1, 1, 1}, {0, 0, 0, 1, 1, 1, 1}, 3), InputError);  // too few knots
  EXPECT_THROW(NurbsCurve(p, {1, 1, 1, 1}, {0, 0, 0, 0, 1, 0.5, 1, 1}, 3), InputError);  // decreasing
  EXPECT_THROW(NurbsCurve(p, {1, 1, 1, 1}, k, 3, true), InputError);  // "closed" but open
}

// --- point clouds -------------------------------------------------------------------------

TEST(KdTree, NearestKnnAndRadiusEqualBruteForce) {
  for (const int n : {1, 7, 200, 3000}) {
    Random rng(100 + n);
    std::vector<Vec3> pts;
    for (int i = 0; i < n; ++i) pts.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1) * 0.3);
    if (n > 10) pts[5] = pts[3];  // a duplicate
    const KdTree tree(pts);
    ASSERT_EQ(tree.size(), n);
    for (int q = 0; q < 100; ++q) {
      const Vec3 p(rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-0.5, 0.5));
      std::vector<std::pair<double, int>> all;
      for (int i = 0; i < n; ++i) all.emplace_back((pts[i] - p).squaredNorm(), i);
      std::sort(all.begin(), all.end());
      const Neighbor near = tree.nearest(p);
      // Indices may differ only between exactly equidistant points (the duplicate).
      EXPECT_EQ((pts[near.index] - p).squaredNorm(), all[0].first);
      EXPECT_DOUBLE_EQ(near.distance, std::sqrt(all[0].first));
      const int k = std::min(n, 1 + q % 17);
      const std::vector<Neighbor> knn = tree.knn(p, k);
      ASSERT_EQ(static_cast<int>(knn.size()), k);
      for (int j = 0; j < k; ++j) {
        EXPECT_DOUBLE_EQ(knn[j].distance, std::sqrt(all[j].first)) << n << " " << q << " " << j;
        EXPECT_EQ((pts[knn[j].index] - p).squaredNorm(), all[j].first);
      }
      const double r = 0.05 + 0.01 * (q % 20);
      const std::vector<Neighbor> ball = tree.radius(p, r);
      const auto inside = std::count_if(all.begin(), all.end(), [&](const auto& a) { return a.first < r * r; });
      ASSERT_EQ(static_cast<long>(ball.size()), static_cast<long>(inside));
      for (size_t j = 0; j < ball.size(); ++j) {
        EXPECT_DOUBLE_EQ(ball[j].distance, std::sqrt(all[j].first));
        if (j > 0) {
          EXPECT_LE(ball[j - 1].distance, ball[j].distance);
        }
      }
    }
  }
  const KdTree empty({});
  EXPECT_EQ(empty.nearest(Vec3::Zero()).index, -1);
  EXPECT_TRUE(empty.knn(Vec3::Zero(), 3).empty());
  EXPECT_TRUE(empty.radius(Vec3::Zero(), 1.0).empty());
}

TEST(PointCloud, PrincipalAxesOfAnAnisotropicGaussian) {
  // Standard deviations 3, 1 and 0.2 along a turned frame.
  const Mat3 turn = (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(0.3, Vec3::UnitX())).toRotationMatrix();
  const Vec3 sigma(3.0, 1.0, 0.2), mean(5, -2, 1);
  Random rng(21);
  std::vector<Vec3> pts;
  for (int i = 0; i < 40000; ++i) pts.push_back(mean + turn * Vec3(rng.normal(), rng.normal(), rng.normal()).cwiseProduct(sigma));
  const PrincipalAxes a = principal_axes(pts);
  EXPECT_LT((a.centroid - mean).norm(), 0.05);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(std::abs(a.axes.col(i).dot(turn.col(i))), 0.999) << i;
    EXPECT_NEAR(a.eigenvalues[i], sigma[i] * sigma[i], 0.03 * sigma[i] * sigma[i]) << i;
  }
  EXPECT_NEAR(a.axes.determinant(), 1.0, 1e-12);  // right-handed
  EXPECT_GE(a.eigenvalues[0], a.eigenvalues[1]);
  EXPECT_GE(a.eigenvalues[1], a.eigenvalues[2]);
  EXPECT_THROW(principal_axes({}), InputError);
}

TEST(PointCloud, NormalsOfASpherePointOutward) {
  // Random points on two spheres apart: each is its own part of the neighbour graph, and the
  // propagated normals face outward within a few degrees.
  Random rng(8);
  std::vector<Vec3> pts;
  const Vec3 c0(0, 0, 0), c1(5, 0, 0);
  for (int i = 0; i < 3000; ++i) pts.push_back(c0 + 1.0 * rng.unit_vector());
  for (int i = 0; i < 3000; ++i) pts.push_back(c1 + 0.5 * rng.unit_vector());
  auto outward = [&](size_t i) { return (pts[i] - (i < 3000 ? c0 : c1)).normalized(); };
  // Random points cluster: with 24 neighbours the worst, lopsided neighbourhoods are 3.8
  // degrees off (5 with 16), the mean 0.9 degrees.
  const NormalEstimate est = estimate_normals(pts, {.neighbours = 24});
  EXPECT_EQ(est.components, 2);
  double worst = 0.0, mean = 0.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(est.normals[i].norm(), 1.0, 1e-12);
    const double angle = rad_to_deg(std::acos(std::clamp(est.normals[i].dot(outward(i)), -1.0, 1.0)));
    worst = std::max(worst, angle);
    mean += angle / static_cast<double>(pts.size());
    EXPECT_LT(est.variation[i], 0.05);
  }
  EXPECT_LT(worst, 5.0);
  EXPECT_LT(mean, 1.2);
  // Seen from the first centre, the first sphere's normals face inward.
  const NormalEstimate in = estimate_normals(pts, {.neighbours = 24, .orientation = NormalOrientation::TowardViewpoint, .viewpoint = c0});
  for (size_t i = 0; i < 3000; ++i) EXPECT_LT(in.normals[i].dot(outward(i)), -0.99) << i;
  // Unoriented, the normals are the same lines.
  const NormalEstimate raw = estimate_normals(pts, {.neighbours = 24, .orientation = NormalOrientation::None});
  EXPECT_EQ(raw.flipped, 0);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(std::abs(raw.normals[i].dot(est.normals[i])), 1.0, 1e-12);
  EXPECT_THROW(estimate_normals({Vec3::Zero(), Vec3::UnitX()}), InputError);
}

// --- sampling -----------------------------------------------------------------------------

TEST(Sampling, CountsFollowAreaAndPointsLieOnTheSurface) {
  // Triangles of areas 1 .. 40 (times a constant) in a row: the counts must follow the areas
  // (a chi-square statistic far below its 5-sigma bound) and every point lie on its triangle.
  TriangleMesh m;
  for (int i = 0; i < 40; ++i) {
    const double x = 3.0 * i;
    const int a = m.add_vertex(Vec3(x, 0, 0)), b = m.add_vertex(Vec3(x + 1, 0, 0)), c = m.add_vertex(Vec3(x, 0.1 * (i + 1), 0.05 * i));
    m.add_triangle(a, b, c);
  }
  const int count = 200000;
  Random rng(17);
  const SurfaceSamples s = sample_surface(m, count, rng);
  ASSERT_EQ(static_cast<int>(s.points.size()), count);
  ASSERT_EQ(s.triangles.size(), s.points.size());
  ASSERT_EQ(s.barycentrics.size(), s.points.size());
  std::vector<int> hits(40, 0);
  for (size_t i = 0; i < s.points.size(); ++i) {
    const int t = s.triangles[i];
    ++hits[t];
    const Triangle& f = m.triangles[t];
    const Vec3& w = s.barycentrics[i];
    EXPECT_GE(w.minCoeff(), 0.0);
    EXPECT_NEAR(w.sum(), 1.0, 1e-15);
    const Vec3 p = w[0] * m.positions[f[0]] + w[1] * m.positions[f[1]] + w[2] * m.positions[f[2]];
    EXPECT_LT((p - s.points[i]).norm(), 1e-12);
    EXPECT_LT((closest_point_on_triangle(s.points[i], m.positions[f[0]], m.positions[f[1]], m.positions[f[2]]).point - s.points[i]).norm(),
              1e-12);
  }
  double chi2 = 0.0;
  const double area = m.area();
  for (int t = 0; t < 40; ++t) {
    const double expect = count * m.triangle_area(t) / area;
    chi2 += (hits[t] - expect) * (hits[t] - expect) / expect;
  }
  EXPECT_LT(chi2, 39 + 5 * std::sqrt(2.0 * 39)) << chi2;
  // Deterministic by seed, with three draws a point: triangle, then the two barycentrics.
  Random again(17);
  const SurfaceSamples s2 = sample_surface(m, count, again);
  EXPECT_EQ(s2.points, s.points);
  Random manual(17);
  std::vector<double> cdf;
  double acc = 0.0;
  for (int t = 0; t < 40; ++t) cdf.push_back(acc += m.triangle_area(t));
  for (int i = 0; i < 100; ++i) {
    const double r = manual.uniform() * acc;
    double u = manual.uniform(), v = manual.uniform();
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
    EXPECT_EQ(s.triangles[i], static_cast<int>(std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin()));
    EXPECT_EQ(s.barycentrics[i], Vec3(1.0 - u - v, u, v));
  }
  EXPECT_THROW(sample_surface(TriangleMesh{}, 10, rng), InputError);
  EXPECT_THROW(sample_surface(m, 0, rng), InputError);
}

// --- closest points -----------------------------------------------------------------------

TEST(SurfaceQuery, EqualsBruteForceOnRandomMeshesAndPoints) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    if (test::kSanitized && seed > 1) break;  // the brute force is test code, unoptimised there
    Random rng(seed);
    TriangleMesh m = random_soup(rng, 300);
    TriangleMesh sphere = icosphere(0.4, 3, Vec3(0.2, -0.1, 0.3));
    for (Vec3& p : sphere.positions) p += 0.01 * rng.unit_vector();
    m.append(sphere);
    const SurfaceQuery q(m);
    EXPECT_EQ(q.triangle_count(), m.triangle_count());
    std::vector<Vec3> pts;
    for (int i = 0; i < 600; ++i) {
      const double scale = i % 3 == 0 ? 3.0 : i % 3 == 1 ? 1.0 : 0.2;
      pts.push_back(scale * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    }
    pts.push_back(Vec3(0.5, 0.5, 0.5) + Vec3(1e-3, -1e-3, 0));  // beside the needle
    pts.push_back(Vec3(-0.5, 0.2, 0.1) + Vec3(0, 0, 1e-4));     // beside the point triangle
    const std::vector<ClosestPoint> batch = q.closest_points(pts);
    const std::vector<double> dist = q.distances(pts);
    for (size_t i = 0; i < pts.size(); ++i) {
      const Vec3& p = pts[i];
      const ClosestPoint c = q.closest(p);
      const double brute = brute_distance(m, p);
      EXPECT_NEAR(c.distance, brute, 1e-12) << seed << " " << i;
      EXPECT_NEAR(q.distance(p), brute, 1e-12);
      ASSERT_GE(c.triangle, 0);
      const Triangle& f = m.triangles[c.triangle];
      const Vec3 &a = m.positions[f[0]], &b = m.positions[f[1]], &d = m.positions[f[2]];
      EXPECT_NEAR((p - closest_point_on_triangle(p, a, b, d).point).norm(), c.distance, 1e-12);  // on its triangle
      EXPECT_LT((c.barycentric[0] * a + c.barycentric[1] * b + c.barycentric[2] * d - c.point).norm(), 1e-12);
      EXPECT_NEAR((p - c.point).norm(), c.distance, 0.0);
      // The batches give the same answers, in parallel or not.
      EXPECT_EQ(batch[i].point, c.point);
      EXPECT_EQ(batch[i].triangle, c.triangle);
      EXPECT_EQ(dist[i], c.distance);
    }
  }
}

TEST(SurfaceQuery, BoxFacesAndBadInput) {
  const TriangleMesh b = box(Vec3(0, 0, 0), Vec3(2, 2, 2));
  const SurfaceQuery q(b);
  const ClosestPoint c = q.closest(Vec3(1, 5, 1));
  EXPECT_LT((c.point - Vec3(1, 2, 1)).norm(), 1e-12);
  EXPECT_NEAR(c.distance, 3.0, 1e-12);
  EXPECT_NEAR(q.distance(Vec3(1, 1, 1)), 1.0, 1e-12);                // inside: to the nearest face
  EXPECT_NEAR(q.distance(Vec3(3, 3, 3)), std::sqrt(3.0), 1e-12);     // beyond a corner
  EXPECT_NEAR(closest_point_on_triangle(Vec3(1, 1, 1), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)).point.norm(), 0.0, 0.0);
  EXPECT_THROW(SurfaceQuery(TriangleMesh{}), InputError);
  TriangleMesh broken = b;
  broken.triangles[3][1] = 99;
  EXPECT_THROW(SurfaceQuery{broken}, InputError);
  SurfaceQuery moved = SurfaceQuery(b);
  EXPECT_NEAR(moved.distance(Vec3(1, 5, 1)), 3.0, 1e-12);
}
