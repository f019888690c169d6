// The CT pipeline's groundwork (paper 000): preprocessing, the tensor field and metrics, and
// active curves, each on volumes the test makes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "core/error.h"
#include "ct/active_curve.h"
#include "ct/metric.h"
#include "ct/preprocess.h"
#include "volume/filters.h"

using namespace anthesis;
using namespace anthesis::ct;
using volume::Grid;
using volume::Volume;

namespace {

Grid grid(int64_t nx, int64_t ny, int64_t nz) {
  Grid g;
  g.dims = {nx, ny, nz};
  g.spacing = Vec3::Constant(0.2);
  return g;
}

/// A volume drawn by `inside(i, j, k)` at 200 on a background of 20, blurred by a Gaussian of
/// `blur` voxels (a CT's point spread), with noise of `noise` grey levels.
Volume<uint8_t> draw(const Grid& g, const std::function<bool(double, double, double)>& inside, double blur = 1.0, double noise = 0.0) {
  Volume<float> f(g);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) f.at(i, j, k) = inside(i, j, k) ? 200.0f : 20.0f;
  volume::GaussianOptions go;
  go.sigma = blur * 0.2;
  if (blur > 0) f = volume::gaussian_smooth(f, go);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, noise);
  Volume<uint8_t> out(g);
  for (size_t x = 0; x < f.data.size(); ++x) out.data[x] = static_cast<uint8_t>(std::clamp(f.data[x] + (noise > 0 ? n(rng) : 0.0), 0.0, 255.0));
  return out;
}

int64_t voxel(const Preprocessed& p, int64_t i, int64_t j, int64_t k) { return i + p.grid.dims[0] * (j + p.grid.dims[1] * k); }

}  // namespace

TEST(CtPreprocess, TheForegroundIsTheThresholdAndSauvolaTogether) {
  const Grid g = grid(40, 40, 40);
  const Volume<uint8_t> v = draw(g, [](double i, double j, double k) { return std::hypot(i - 20, j - 20, k - 20) < 10; }, 1.0, 4.0);
  const Preprocessed p = preprocess(volume::AnyVolume(v));
  EXPECT_GT(p.threshold, 40);
  EXPECT_LT(p.threshold, 180);
  // The foreground is the ball: few voxels wrong either way.
  int64_t wrong = 0, ball = 0;
  for (int64_t k = 0; k < 40; ++k)
    for (int64_t j = 0; j < 40; ++j)
      for (int64_t i = 0; i < 40; ++i) {
        const bool in = std::hypot(i - 20.0, j - 20.0, k - 20.0) < 10;
        ball += in;
        wrong += in != static_cast<bool>(p.foreground.at(i, j, k));
      }
  EXPECT_LT(static_cast<double>(wrong) / ball, 0.08) << wrong << " of " << ball;
  // d^b: 0 on the boundary, about the radius at the centre; D small at the bright centre.
  EXPECT_NEAR(p.boundary.at(20, 20, 20), 9.0, 1.5);
  for (const float d : p.centeredness.data) ASSERT_TRUE(d >= 0.01f && d <= 1.0f);
  EXPECT_EQ(p.foreground_voxels, std::count(p.foreground.data.begin(), p.foreground.data.end(), 1));
  EXPECT_GT(p.tensors.size(), static_cast<size_t>(p.foreground_voxels));  // the margin around V_f too
}

TEST(CtPreprocess, BoxExtremaEqualBruteForce) {
  Volume<uint8_t> v(grid(9, 7, 8));
  std::mt19937 rng(5);
  for (auto& x : v.data) x = static_cast<uint8_t>(rng() % 256);
  const Volume<uint8_t> hi = box_max(v, 2), lo = box_min(v, 2);
  for (int64_t k = 0; k < 8; ++k)
    for (int64_t j = 0; j < 7; ++j)
      for (int64_t i = 0; i < 9; ++i) {
        int mx = 0, mn = 255;
        for (int64_t c = std::max<int64_t>(0, k - 2); c <= std::min<int64_t>(7, k + 2); ++c)
          for (int64_t b = std::max<int64_t>(0, j - 2); b <= std::min<int64_t>(6, j + 2); ++b)
            for (int64_t a = std::max<int64_t>(0, i - 2); a <= std::min<int64_t>(8, i + 2); ++a) {
              mx = std::max<int>(mx, v.at(a, b, c));
              mn = std::min<int>(mn, v.at(a, b, c));
            }
        ASSERT_EQ(hi.at(i, j, k), mx);
        ASSERT_EQ(lo.at(i, j, k), mn);
      }
}

TEST(CtPreprocess, BadVolumesAreRefusedByName) {
  const Grid g = grid(10, 10, 10);
  auto refused = [](const volume::AnyVolume& v, const std::string& word, const PreprocessOptions& o = {}) {
    try {
      (void)preprocess(v, o);
      ADD_FAILURE() << "accepted; expected an error about " << word;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  refused(volume::AnyVolume(Volume<uint8_t>(g, 7)), "constant");
  Volume<float> nan(g, 1.0f);
  nan.data[5] = std::numeric_limits<float>::quiet_NaN();
  refused(volume::AnyVolume(nan), "not finite");
  refused(volume::AnyVolume(Volume<uint8_t>(grid(10, 10, 1), 9)), "thick");
  refused(volume::AnyVolume(Volume<uint8_t>(grid(2, 40, 40), 9)), "thick");
  const Volume<uint8_t> ball = draw(g, [](double i, double j, double k) { return std::hypot(i - 5, j - 5, k - 5) < 3; });
  PreprocessOptions high;
  high.threshold = 250;
  refused(volume::AnyVolume(ball), "threshold", high);
  high.threshold = 300;
  refused(volume::AnyVolume(ball), "0-255", high);
}

// Fig. 3: on a sheet, e1 is its normal; at its rim lambda_1 falls, lambda_2 rises, and e3 runs
// along the rim.
TEST(CtTensor, APlanarSlabHasItsNormalAsE1AndItsRimAsE3) {
  const Grid g = grid(48, 40, 40);
  // A slab 3 voxels thick about z = 20, ending at x = 30 (its rim runs along y).
  const Volume<uint8_t> v = draw(g, [](double i, double, double k) { return std::abs(k - 20) <= 1.5 && i <= 30; });
  const Preprocessed p = preprocess(volume::AnyVolume(v));
  const TensorFrame& mid = p.tensor_at(voxel(p, 12, 20, 20));
  EXPECT_GT(std::abs(mid.axis(0).z()), 0.97) << mid.axis(0).transpose();
  const TensorFrame& rim = p.tensor_at(voxel(p, 30, 20, 20));
  EXPECT_GT(std::abs(rim.axis(0).z()), 0.8) << rim.axis(0).transpose();
  EXPECT_GT(std::abs(rim.axis(2).y()), 0.97) << rim.axis(2).transpose();
  EXPECT_LT(rim.lambda[0], mid.lambda[0]);
  EXPECT_GT(rim.lambda[1], mid.lambda[1]);
  // D (Eq. 7): least at the sheet's bright middle, more off it.
  EXPECT_LT(p.centeredness.at(12, 20, 20), 0.05);
  EXPECT_GT(p.centeredness.at(12, 20, 22), 0.3);
  // The metrics: a beam across the sheet costs more than one within it; the bound metric is
  // cheapest along the rim.
  const Metric beam(p, MetricKind::Beam), bound(p, MetricKind::Bound);
  const int64_t c = voxel(p, 12, 20, 20), r = voxel(p, 30, 20, 20);
  EXPECT_GT(beam.quadratic(c, Vec3::UnitZ()), 5.0 * beam.quadratic(c, Vec3::UnitX()));
  EXPECT_LT(bound.quadratic(r, Vec3::UnitY()), bound.quadratic(r, Vec3::UnitX()));
  EXPECT_LT(bound.quadratic(r, Vec3::UnitY()), bound.quadratic(c, Vec3::UnitY()));  // cheaper at the rim than inside
  EXPECT_TRUE(beam.at(c).isApprox(beam.at(c).transpose()));
  EXPECT_NEAR(Vec3::UnitZ().dot(beam.at(c) * Vec3::UnitZ()), beam.quadratic(c, Vec3::UnitZ()), 1e-9);
  // Near the receptacle the metric is the identity and B is 0.
  std::vector<float> dr(p.intensity.data.size(), 5.0f);
  Metric near(p, MetricKind::Beam, {0.1, 20.0});
  near.set_receptacle_distance(&dr);
  EXPECT_TRUE(near.at(c).isApprox(Mat3::Identity()));
  EXPECT_TRUE(near.surface(c).isZero());
}

TEST(CtCurve, DijkstraEqualsBruteForceRelaxation) {
  const Grid g = grid(7, 6, 5);
  Volume<uint8_t> v(g);
  std::mt19937 rng(11);
  for (auto& x : v.data) x = static_cast<uint8_t>(60 + rng() % 190);
  PreprocessOptions o;
  o.threshold = 0;  // every voxel Sauvola keeps
  const Preprocessed p = preprocess(volume::AnyVolume(v), o);
  for (const bool root : {false, true}) {
    const Metric m(p, MetricKind::Beam);
    CurveOptions co;
    co.sqrt_cost = root;
    // Brute force: Bellman-Ford over every foreground voxel and its 26 neighbours.
    const int64_t n = g.voxel_count();
    std::vector<double> dist(static_cast<size_t>(n), 1e300);
    int64_t src = -1, dst = -1;
    for (int64_t x = 0; x < n && src < 0; ++x)
      if (p.in_foreground(x)) src = x;
    for (int64_t x = n - 1; x >= 0 && dst < 0; --x)
      if (p.in_foreground(x)) dst = x;
    dist[static_cast<size_t>(src)] = 0;
    auto pos = [&](int64_t x) { return Vec3(x % 7, (x / 7) % 6, x / 42); };
    for (bool changed = true; changed;) {
      changed = false;
      for (int64_t a = 0; a < n; ++a) {
        if (!p.in_foreground(a) || dist[static_cast<size_t>(a)] >= 1e300) continue;
        for (int64_t b = 0; b < n; ++b) {
          const Vec3 d = pos(b) - pos(a);
          if (b == a || !p.in_foreground(b) || d.cwiseAbs().maxCoeff() > 1.0) continue;
          const double c0 = 0.5 * (m.quadratic(a, d) + m.quadratic(b, d));
          const double nd = dist[static_cast<size_t>(a)] + (root ? std::sqrt(c0) : c0);
          if (nd < dist[static_cast<size_t>(b)] - 1e-12) dist[static_cast<size_t>(b)] = nd, changed = true;
        }
      }
    }
    const std::vector<Vec3> path = shortest_voxel_path(m, pos(src), pos(dst), co);
    ASSERT_GE(path.size(), 2u);
    EXPECT_NEAR(path_cost(m, path, root), dist[static_cast<size_t>(dst)], 1e-9) << (root ? "sqrt" : "quadratic");
  }
}

// Fig. 12: the shortest path along a bent tube is noisy (a voxel staircase); descent smooths it
// and keeps it on the axis.
TEST(CtCurve, DescentSmoothsTheShortestPathAndKeepsItOnTheAxis) {
  const Grid g = grid(40, 40, 90);
  auto axis = [](double k) { return Vec3(20 + 6 * std::sin(k / 25.0), 20 + 3 * std::cos(k / 30.0), k); };
  const Volume<uint8_t> v = draw(g, [&](double i, double j, double k) {
    const Vec3 c = axis(k);
    return std::hypot(i - c.x(), j - c.y()) < 4.0 && k > 2 && k < 87;
  });
  const Preprocessed p = preprocess(volume::AnyVolume(v));
  const Metric m(p, MetricKind::Shaft);
  const CurveFit fit = fit_curve(m, {axis(5), axis(45), axis(84)}, {});
  ASSERT_GE(fit.points.size(), 10u);
  EXPECT_EQ(fit.fixed.size(), 3u);
  EXPECT_LT(fit.energy, fit.initial_energy);
  EXPECT_TRUE(fit.converged);
  EXPECT_LE(fit.iterations, 300);
  auto off_axis = [&](const std::vector<Vec3>& c) {
    double worst = 0.0;
    for (const Vec3& q : c) worst = std::max(worst, (q.head<2>() - axis(q.z()).head<2>()).norm());
    return worst;
  };
  EXPECT_LT(off_axis(fit.points), 1.0);  // the figure: shaft axes within 1 voxel
  // The curve's roughness (sum of squared second differences) falls.
  auto rough = [](const std::vector<Vec3>& c) {
    double r = 0.0;
    for (size_t i = 1; i + 1 < c.size(); ++i) r += (c[i + 1] - 2 * c[i] + c[i - 1]).squaredNorm();
    return r;
  };
  EXPECT_LT(rough(fit.points), rough(fit.initial));
  // Spacing about h.
  for (size_t i = 0; i + 1 < fit.points.size(); ++i) EXPECT_NEAR((fit.points[i + 1] - fit.points[i]).norm(), 6.0, 2.5);
  // Control points outside the foreground are refused by name.
  EXPECT_THROW(fit_curve(m, {Vec3(1, 1, 1), axis(40)}), InputError);
  EXPECT_THROW(fit_curve(m, {axis(40)}), InputError);
  EXPECT_THROW(fit_curve(m, {Vec3(-50, 0, 0), axis(40)}), InputError);
}

TEST(CtCurve, ABeamStaysOnItsSection) {
  const Grid g = grid(48, 40, 40);
  // A gently curved sheet z = 20 + 3 sin(x / 8), 3 voxels thick; a beam on the plane y = 20.
  const Volume<uint8_t> v = draw(g, [](double i, double j, double k) { return std::abs(k - 20 - 3 * std::sin(i / 8.0)) <= 1.5 && j > 4 && j < 36 && i > 4 && i < 44; });
  const Preprocessed p = preprocess(volume::AnyVolume(v));
  const Metric m(p, MetricKind::Beam);
  const Section s = plane_section(Vec3(0, 20, 0), Vec3::UnitY());
  const CurveFit fit = fit_curve(m, {Vec3(8, 20, 20 + 3 * std::sin(1.0)), Vec3(40, 20, 20 + 3 * std::sin(5.0))}, {}, &s);
  for (const Vec3& q : fit.points) {
    EXPECT_NEAR(q.y(), 20.0, 1e-9);
    EXPECT_NEAR(q.z(), 20 + 3 * std::sin(q.x() / 8.0), 1.2) << q.transpose();
  }
}
