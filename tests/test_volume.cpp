// Volumes: grid geometry, sampling, filters against brute force and analytic answers, sections,
// and every file format round trip, checked again by independent readers (nibabel, tifffile, a
// hand-written NRRD parser in Python) and on the real CT samples.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/random.h"
#include "test_util.h"
#include "volume/filters.h"
#include "volume/slice.h"
#include "volume/volume_io.h"

namespace anthesis::volume {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

Grid small_grid(int64_t nx, int64_t ny, int64_t nz, const Vec3& spacing = Vec3(0.5, 0.75, 1.25)) {
  Grid g;
  g.dims = {nx, ny, nz};
  g.spacing = spacing;
  g.origin = Vec3(-3.0, 2.5, 10.0);
  return g;
}

Mat3 rotation() { return Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()).toRotationMatrix(); }

template <typename T>
Volume<T> random_volume(const Grid& g, uint32_t seed, double hi) {
  Volume<T> v(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, hi);
  for (T& x : v.data) x = static_cast<T>(std::is_floating_point_v<T> ? u(rng) - hi / 3 : std::floor(u(rng)));
  return v;
}

// A linear field in physical coordinates: f(p) = a . p + b.
Volume<float> linear_field(const Grid& g, const Vec3& a, double b) {
  Volume<float> v(g);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i)
        v.at(i, j, k) = static_cast<float>(a.dot(g.point_of(Vec3(double(i), double(j), double(k)))) + b);
  return v;
}

TEST(Grid, PointAndIndexAreInverse) {
  Grid g = small_grid(10, 12, 14);
  g.direction = rotation();
  for (const Vec3& idx : {Vec3(0, 0, 0), Vec3(3.5, 7.25, 1), Vec3(9, 11, 13)}) {
    EXPECT_LT((g.index_of(g.point_of(idx)) - idx).norm(), 1e-12);
  }
  // Voxel (1, 0, 0) lies one i-pitch from the origin along the first direction column.
  EXPECT_LT((g.point_of(Vec3(1, 0, 0)) - (g.origin + 0.5 * g.direction.col(0))).norm(), 1e-12);
}

TEST(Grid, RefusesBadGeometryByName) {
  Grid g = small_grid(4, 4, 4);
  g.dims[1] = 0;
  EXPECT_THROW(g.check("v"), InputError);
  g = small_grid(4, 4, 4);
  g.spacing[2] = -1;
  try {
    g.check("scan.nrrd");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan.nrrd: spacing 2"), std::string::npos) << e.what();
  }
  g = small_grid(4, 4, 4);
  g.spacing[0] = std::nan("");
  EXPECT_THROW(g.check("v"), InputError);
  g = small_grid(4, 4, 4);
  g.direction(0, 1) = 0.5;
  EXPECT_THROW(g.check("v"), InputError);
  g = small_grid(100000, 100000, 100000);
  EXPECT_THROW(g.check("v"), InputError);
  EXPECT_THROW(Volume<float>{g}, InputError);
}

TEST(Volume, TrilinearSamplingIsExactOnLinearFields) {
  Grid g = small_grid(6, 7, 8);
  g.direction = rotation();
  const Vec3 a(0.3, -1.2, 2.0);
  const Volume<float> v = linear_field(g, a, 4.0);
  for (const Vec3& idx : {Vec3(0.5, 0.5, 0.5), Vec3(2.25, 5.75, 6.1), Vec3(5, 6, 7)}) {
    EXPECT_NEAR(v.sample(idx), a.dot(g.point_of(idx)) + 4.0, 1e-4);
    EXPECT_NEAR(v.sample_at(g.point_of(idx)), a.dot(g.point_of(idx)) + 4.0, 1e-4);
  }
  // Outside, the border value is repeated.
  EXPECT_NEAR(v.sample(Vec3(-5, 0, 0)), v.at(0, 0, 0), 1e-6);
}

TEST(Volume, StatsAndConversion) {
  Volume<float> v(small_grid(4, 4, 4), 0.0f);
  v.at(1, 1, 1) = 300.4f;
  v.at(2, 2, 2) = -7.0f;
  v.at(3, 3, 3) = 12.6f;
  const Stats s = stats(v);
  EXPECT_FLOAT_EQ(s.min, -7.0);
  EXPECT_FLOAT_EQ(s.max, 300.4);
  EXPECT_EQ(s.nonzero, 3);
  EXPECT_NEAR(s.mean, (300.4 - 7 + 12.6) / 64, 1e-5);
  const auto u8 = std::get<Volume<uint8_t>>(convert(AnyVolume(v), VoxelType::u8));
  EXPECT_EQ(u8.at(1, 1, 1), 255);  // clamped
  EXPECT_EQ(u8.at(2, 2, 2), 0);
  EXPECT_EQ(u8.at(3, 3, 3), 13);  // rounded
  EXPECT_TRUE(u8.grid.same_as(v.grid, 0));
  EXPECT_THROW(voxel_type_from_string("int7"), InputError);
}

TEST(Filters, GaussianKeepsMassAndHasTheAskedVariance) {
  const Grid g = small_grid(41, 61, 41, Vec3(0.5, 0.25, 1.0));
  Volume<float> delta(g, 0.0f);
  delta.at(20, 30, 20) = 1.0f;
  const double sigma = 1.5;
  const Volume<float> s = gaussian_smooth(delta, {sigma, 4.0});
  double mass = 0;
  Vec3 var = Vec3::Zero();
  for (int64_t k = 0; k < 41; ++k)
    for (int64_t j = 0; j < 61; ++j)
      for (int64_t i = 0; i < 41; ++i) {
        const double w = s.at(i, j, k);
        mass += w;
        var += w * Vec3((i - 20) * 0.5, (j - 30) * 0.25, (k - 20) * 1.0).cwiseAbs2();
      }
  EXPECT_NEAR(mass, 1.0, 1e-5);
  // The sampled kernel's variance is sigma^2 up to the discretisation (within 2% at these pitches).
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(var[a], sigma * sigma, 0.02 * sigma * sigma) << "axis " << a;
  // A constant stays constant, borders included.
  const Volume<float> c = gaussian_smooth(Volume<float>(g, 5.0f), {2.0, 3.0});
  EXPECT_NEAR(stats(c).min, 5.0, 1e-4);
  EXPECT_NEAR(stats(c).max, 5.0, 1e-4);
  EXPECT_THROW(gaussian_smooth(delta, {-1.0, 3.0}), InputError);
  EXPECT_THROW(gaussian_smooth(delta, {std::nan(""), 3.0}), InputError);
}

TEST(Filters, GaussianEqualsTheDirectSumWithRepeatedBorders) {
  // Noise on grids whose rows are not a multiple of the 16 lanes summed at a time (and one
  // shorter than 16), with every combination of axes left alone (a kernel under a voxel wide)
  // and axes one voxel long.
  core::Random rng(7);
  struct Case {
    int64_t nx, ny, nz;
    Vec3 spacing;
  };
  for (const Case& cs : {Case{37, 23, 19, Vec3(0.5, 0.4, 0.7)}, Case{37, 23, 19, Vec3(0.3, 0.3, 0.3)},
                         Case{37, 23, 19, Vec3(0.5, 20.0, 0.6)}, Case{37, 23, 19, Vec3(20.0, 20.0, 0.5)},
                         Case{37, 23, 19, Vec3(20.0, 0.4, 0.7)}, Case{37, 23, 19, Vec3(0.5, 0.4, 50.0)},
                         Case{7, 1, 5, Vec3(0.4, 0.4, 0.4)}, Case{5, 9, 1, Vec3(0.4, 0.4, 0.4)}}) {
    const int64_t nx = cs.nx, ny = cs.ny, nz = cs.nz;
    const Vec3 spacing = cs.spacing;
    const Grid g = small_grid(nx, ny, nz, spacing);
    Volume<float> v(g, 0.0f);
    for (float& x : v.data) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    const double sigma = 0.9;
    const Volume<float> s = gaussian_smooth(v, {sigma, 3.0});
    // The sampled kernel of each axis, normalised, or none where it is under a voxel wide.
    std::array<std::vector<double>, 3> w;
    for (int a = 0; a < 3; ++a) {
      double sv = sigma / spacing[a];
      if (g.dims[a] < 2 || 3.0 * sv < 0.5) continue;
      sv = std::min(sv, static_cast<double>(g.dims[a]) / 3.0);  // cut to the axis, as documented
      const int r = static_cast<int>(std::ceil(3.0 * sv));
      double sum = 0;
      for (int t = -r; t <= r; ++t) sum += std::exp(-0.5 * t * t / (sv * sv));
      for (int t = -r; t <= r; ++t) w[a].push_back(std::exp(-0.5 * t * t / (sv * sv)) / sum);
    }
    auto tap = [&](int a, int64_t c, int64_t n, auto&& f) {
      if (w[a].empty()) return f(c);
      const int r = static_cast<int>(w[a].size() / 2);
      double acc = 0;
      for (int t = -r; t <= r; ++t) acc += w[a][static_cast<size_t>(t + r)] * f(std::clamp<int64_t>(c + t, 0, n - 1));
      return acc;
    };
    double worst = 0;
    for (int64_t k = 0; k < nz; k += 3)
      for (int64_t j = 0; j < ny; j += 2)
        for (int64_t i = 0; i < nx; ++i) {
          const double want = tap(2, k, nz, [&](int64_t kk) {
            return tap(1, j, ny, [&](int64_t jj) { return tap(0, i, nx, [&](int64_t ii) { return static_cast<double>(v.at(ii, jj, kk)); }); });
          });
          worst = std::max(worst, std::abs(want - s.at(i, j, k)));
        }
    EXPECT_LT(worst, 1e-5) << nx << "x" << ny << "x" << nz << " spacing " << spacing.transpose();
  }
}

TEST(Filters, GradientOfALinearFieldIsItsSlopeEverywhere) {
  for (bool rotated : {false, true}) {
    Grid g = small_grid(9, 10, 11);
    if (rotated) g.direction = rotation();
    const Vec3 a(2.0, 3.0, -1.0);
    const Gradient d = gradient(linear_field(g, a, 1.0));
    double worst = 0;
    for (int64_t k = 0; k < 11; ++k)
      for (int64_t j = 0; j < 10; ++j)
        for (int64_t i = 0; i < 9; ++i) worst = std::max(worst, (d.at(i, j, k) - a).norm());
    EXPECT_LT(worst, 1e-3) << (rotated ? "rotated grid" : "axis-aligned grid");
    EXPECT_NEAR(gradient_magnitude(d).at(4, 5, 6), a.norm(), 1e-3);
  }
}

namespace {
/// The distance transform of a mask of the given features against the brute-force nearest
/// feature: the largest error, relative beyond 1 mm.
double distance_error_against_brute_force(const Grid& g, const std::vector<std::array<int64_t, 3>>& features) {
  Volume<uint8_t> mask(g, 0);
  for (const auto& f : features) mask.at(f[0], f[1], f[2]) = 1;
  const Volume<float> d = distance_transform(mask);
  const Vec3 h = g.spacing;
  double worst = 0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        double best = 1e30;
        for (const auto& f : features) best = std::min(best, Vec3((i - f[0]) * h[0], (j - f[1]) * h[1], (k - f[2]) * h[2]).norm());
        worst = std::max(worst, std::abs(best - d.at(i, j, k)) / std::max(1.0, best));
      }
  return worst;
}
}  // namespace

TEST(Filters, DistanceTransformEqualsBruteForce) {
  const Grid g = small_grid(23, 17, 13, Vec3(0.3, 0.5, 0.9));
  for (uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    std::vector<std::array<int64_t, 3>> features;
    for (int n = 0; n < 6 + 10 * static_cast<int>(seed); ++n)
      features.push_back({static_cast<int64_t>(rng() % 23), static_cast<int64_t>(rng() % 17), static_cast<int64_t>(rng() % 13)});
    EXPECT_LT(distance_error_against_brute_force(g, features), 1e-4) << "seed " << seed;
  }
  // Long lines and features far apart: some blocks of lines take more steps than the windowed
  // solver allows and go to the lower envelope, others not, and both agree with brute force.
  {
    std::vector<std::array<int64_t, 3>> features = {{{3, 2, 4}}, {{18, 70, 60}}, {{10, 40, 5}}, {{0, 74, 0}}};
    for (int64_t j = 0; j < 75; j += 2) features.push_back({20, j, 33});  // a dense row: short distances near it
    EXPECT_LT(distance_error_against_brute_force(small_grid(21, 75, 66, Vec3(0.2, 0.3, 0.25)), features), 1e-5);
  }
  // Rows of at least 32 samples, not a multiple of 32, solved 32 samples at a time along i
  // (the last block overlapping the one before), and planes of constant i without a feature
  // (their columns are set aside in the j pass).
  {
    std::mt19937 rng(7);
    std::vector<std::array<int64_t, 3>> features;
    for (int n = 0; n < 12; ++n)
      features.push_back({static_cast<int64_t>(rng() % 77), static_cast<int64_t>(rng() % 45), static_cast<int64_t>(rng() % 30)});
    EXPECT_LT(distance_error_against_brute_force(small_grid(77, 45, 30, Vec3(0.21, 0.34, 0.4)), features), 1e-5);
  }
  // Features hundreds of samples apart along i, then along j: the windows run out of steps and
  // the lines go to the lower envelope.
  EXPECT_LT(distance_error_against_brute_force(small_grid(1000, 2, 3, Vec3(0.1, 0.2, 0.3)), {{{0, 0, 0}}, {{999, 1, 2}}}), 1e-5);
  EXPECT_LT(distance_error_against_brute_force(small_grid(33, 400, 2, Vec3(0.1, 0.1, 0.1)), {{{5, 0, 1}}, {{32, 3, 0}}}), 1e-5);
  // Volumes one voxel thick along two axes.
  EXPECT_LT(distance_error_against_brute_force(small_grid(1, 1, 9, Vec3(0.1, 0.2, 0.3)), {{{0, 0, 6}}}), 1e-6);
  EXPECT_LT(distance_error_against_brute_force(small_grid(40, 1, 1, Vec3(0.1, 0.2, 0.3)), {{{3, 0, 0}}, {{37, 0, 0}}}), 1e-6);
  EXPECT_LT(distance_error_against_brute_force(small_grid(1, 50, 1, Vec3(0.1, 0.2, 0.3)), {{{0, 49, 0}}}), 1e-6);
  // An empty mask is infinitely far; a full one is zero.
  EXPECT_TRUE(std::isinf(distance_transform(Volume<uint8_t>(g, 0)).at(3, 3, 3)));
  EXPECT_EQ(stats(distance_transform(Volume<uint8_t>(g, 1))).max, 0.0);
}

TEST(Filters, SignedDistanceOfABall) {
  const Grid g = small_grid(40, 40, 40, Vec3(0.5, 0.5, 0.5));
  Volume<float> r(g);
  const Vec3 c = g.point_of(Vec3(19.5, 19.5, 19.5));
  for (int64_t k = 0; k < 40; ++k)
    for (int64_t j = 0; j < 40; ++j)
      for (int64_t i = 0; i < 40; ++i) r.at(i, j, k) = static_cast<float>((g.point_of(Vec3(double(i), double(j), double(k))) - c).norm());
  const Volume<uint8_t> ball = threshold(r, 0.0, 6.0);
  EXPECT_NEAR(static_cast<double>(stats(ball).nonzero) * 0.125, 4.0 / 3.0 * core::kPi * 216, 0.03 * 4.0 / 3.0 * core::kPi * 216);
  const Volume<float> sd = signed_distance(ball);
  // The voxel at the centre is about one radius inside; a corner about |corner| - 6 outside.
  EXPECT_NEAR(sd.at(19, 19, 19), -6.0, 0.75);
  EXPECT_NEAR(sd.at(0, 0, 0), (g.point_of(Vec3(0, 0, 0)) - c).norm() - 6.0, 0.75);
  EXPECT_LT(sd.at(19, 19, 19), 0);
  EXPECT_GT(sd.at(0, 19, 19), 0);
}

TEST(Sections, AxisPlaneAndEllipsoid) {
  Grid g = small_grid(20, 24, 28, Vec3(0.5, 0.5, 0.5));
  const Vec3 a(1.0, -2.0, 0.5);
  const AnyVolume v = linear_field(g, a, 100.0);
  const Section z = axis_slice(v, 2, 5);
  EXPECT_EQ(z.width, 20);
  EXPECT_EQ(z.height, 24);
  EXPECT_FLOAT_EQ(z.value(3, 4), std::get<Volume<float>>(v).at(3, 4, 5));
  const Section x = axis_slice(v, 0, 7);
  EXPECT_EQ(x.width, 24);
  EXPECT_EQ(x.height, 28);
  // k runs superior (+z of LPS): the rows run from the top slice down, so the volume stands upright.
  EXPECT_FLOAT_EQ(x.value(3, 4), std::get<Volume<float>>(v).at(7, 3, 28 - 1 - 4));
  EXPECT_GT((x.point(3, 0) - x.point(3, 1)).dot(Vec3::UnitZ()), 0.0) << "row 0 is the most superior";
  EXPECT_THROW(axis_slice(v, 2, 28), InputError);
  EXPECT_THROW(axis_slice(v, 3, 0), InputError);

  const Vec3 centre = g.point_of(Vec3(10, 12, 14));
  PlaneSection p{centre, Vec3(1, 1, 0), Vec3(0, 0.2, 1), 15, 11, 0.3};
  const Section ps = plane_section(v, p);
  double worst = 0;
  for (int y = 0; y < ps.height; ++y)
    for (int xx = 0; xx < ps.width; ++xx) worst = std::max(worst, std::abs(ps.value(xx, y) - (a.dot(ps.point(xx, y)) + 100)));
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT((ps.point(7, 5) - centre).norm(), 1e-9);  // the centre pixel
  p.right = Vec3::Zero();
  EXPECT_THROW(plane_section(v, p), InputError);

  EllipsoidSection e;
  e.center = centre;
  e.b1 = Vec3(0, 0, 1);
  e.b2 = Vec3(1, 0, 0);
  e.radii = Vec3(4, 3, 2);
  e.width = 64;
  e.height = 20;
  e.max_polar = 90;
  const Section es = ellipsoid_section(v, e);
  double off = 0;
  worst = 0;
  for (int y = 0; y < es.height; ++y)
    for (int xx = 0; xx < es.width; ++xx) {
      const Vec3 q = es.point(xx, y) - centre;  // b1 = z, b2 = x, b3 = y
      off = std::max(off, std::abs(std::pow(q.z() / 4, 2) + std::pow(q.x() / 3, 2) + std::pow(q.y() / 2, 2) - 1));
      worst = std::max(worst, std::abs(es.value(xx, y) - (a.dot(es.point(xx, y)) + 100)));
    }
  EXPECT_LT(off, 1e-9);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT((es.point(0, 0) - (centre + Vec3(0, 0, 4))).norm(), 1e-9);   // the top row is the pole
  EXPECT_NEAR((es.point(0, 19) - centre).z(), 0.0, 1e-9);                // the last row the equator
  const core::Image img = to_image(es, 90, 110);
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(img.height, 20);
}

// --- files -----------------------------------------------------------------------------------

template <typename T>
void expect_same(const Volume<T>& a, const AnyVolume& b_any, double spacing_tol, const std::string& what) {
  ASSERT_TRUE(std::holds_alternative<Volume<T>>(b_any)) << what << ": read back as " << to_string(type_of(b_any));
  const auto& b = std::get<Volume<T>>(b_any);
  ASSERT_EQ(a.grid.dims, b.grid.dims) << what;
  EXPECT_LT((a.grid.spacing - b.grid.spacing).cwiseAbs().maxCoeff(), spacing_tol) << what;
  EXPECT_LT((a.grid.origin - b.grid.origin).cwiseAbs().maxCoeff(), 1e-6) << what;
  EXPECT_LT((a.grid.direction - b.grid.direction).cwiseAbs().maxCoeff(), 1e-6) << what;
  EXPECT_TRUE(a.data == b.data) << what << ": values differ";
}

struct FormatCase {
  std::string name;
  bool direction;  // the format holds a direction
  bool floats;     // the format holds float voxels
};

const std::vector<FormatCase> kFiles = {
    {"v.nrrd", true, true},  {"v.nhdr", true, true}, {"v.nii", true, true},  {"v.nii.gz", true, true},
    {"v.mha", true, true},   {"v.mhd", true, true},  {"v.tif", false, true}, {"v.raw", true, true},
    {"v.vtk", false, true},  {"slices/", false, true}, {"dicom/", true, false},
};

TEST(VolumeIo, EveryFormatRoundTripsValuesSpacingOriginAndDirection) {
  ScratchDir dir;
  Grid g = small_grid(13, 11, 7, Vec3(0.17, 0.21, 0.33));
  for (const FormatCase& f : kFiles) {
    for (VoxelType t : {VoxelType::u8, VoxelType::u16, VoxelType::f32}) {
      if (t == VoxelType::f32 && !f.floats) continue;
      Grid gg = g;
      if (f.direction) gg.direction = rotation();
      fs::create_directories(dir.path() / to_string(t));
      const std::string path = (dir.path() / to_string(t) / f.name).string();
      const VolumeFormat fmt = f.name == "dicom/" ? VolumeFormat::dicom_series : format_of_path(path, false);
      const std::string what = f.name + " " + to_string(t);
      VolumeFileInfo info;
      switch (t) {
        case VoxelType::u8: {
          const auto v = random_volume<uint8_t>(gg, 7, 256);
          write_volume(v, path, fmt);
          expect_same(v, read_volume(path, &info), 1e-6, what);
          break;
        }
        case VoxelType::u16: {
          const auto v = random_volume<uint16_t>(gg, 8, 65536);
          write_volume(v, path, fmt);
          expect_same(v, read_volume(path, &info), 1e-6, what);
          break;
        }
        case VoxelType::f32: {
          const auto v = random_volume<float>(gg, 9, 3000);
          write_volume(v, path, fmt);
          expect_same(v, read_volume(path, &info), 1e-6, what);
          break;
        }
      }
      EXPECT_EQ(info.format, fmt) << what;
      if (fmt == VolumeFormat::tiff_slices || fmt == VolumeFormat::dicom_series) {
        EXPECT_EQ(info.files, 7) << what;
      }
      // Nothing is left behind but the files of the volume.
      for (const auto& e : fs::directory_iterator(dir.path() / to_string(t))) {
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
      }
    }
  }
}

TEST(VolumeIo, RefusesWhatAFormatCannotHold) {
  ScratchDir dir;
  Grid g = small_grid(4, 4, 4);
  g.direction = rotation();
  EXPECT_THROW(write_volume(Volume<uint8_t>(g), dir.file("r.tif")), InputError);
  EXPECT_THROW(write_volume(Volume<uint8_t>(g), dir.file("r.vtk")), InputError);
  EXPECT_FALSE(fs::exists(dir.file("r.vtk")));
  EXPECT_THROW(write_volume(Volume<float>(small_grid(4, 4, 4)), dir.file("d"), VolumeFormat::dicom_series), InputError);
  EXPECT_THROW(write_volume(Volume<float>(small_grid(4, 4, 4)), dir.file("v.xyz")), InputError);
  // A folder output that already holds files is refused, and its files are kept.
  fs::create_directories(dir.path() / "full");
  core::write_file_atomic(dir.file("full/keep.txt"), std::string("x"));
  EXPECT_THROW(write_volume(Volume<uint8_t>(small_grid(4, 4, 4)), dir.file("full"), VolumeFormat::tiff_slices), IoError);
  EXPECT_TRUE(fs::exists(dir.file("full/keep.txt")));
  EXPECT_THROW(write_volume(Volume<uint8_t>(small_grid(4, 4, 4)), dir.file("no/such/folder/v.nrrd")), IoError);
  // A write that fails at the last step (the target is a folder with files in it) leaves
  // nothing of its own behind.
  fs::create_directories(dir.path() / "busy.nrrd" / "inside");
  EXPECT_THROW(write_volume(Volume<uint8_t>(small_grid(4, 4, 4)), dir.file("busy.nrrd")), IoError);
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_TRUE(fs::exists(dir.path() / "busy.nrrd" / "inside"));
  // A JSON file that is not a raw sidecar is not overwritten by a raw write.
  core::write_file_atomic(dir.file("plant.json"), std::string(R"({"format":"anthesis.plant"})"));
  EXPECT_THROW(write_volume(Volume<uint8_t>(small_grid(4, 4, 4)), dir.file("plant.json")), IoError);
  EXPECT_EQ(core::read_text_file(dir.file("plant.json")), R"({"format":"anthesis.plant"})");
  EXPECT_FALSE(fs::exists(dir.file("plant.raw")));
}

TEST(VolumeIo, MalformedFilesGetNamedErrors) {
  ScratchDir dir;
  const auto v = random_volume<uint16_t>(small_grid(16, 16, 16), 3, 60000);
  // Truncated NRRD and MetaImage data, garbage with a volume extension, a missing sidecar.
  write_volume(v, dir.file("t.nrrd"), VolumeWriteOptions{false});
  auto bytes = core::read_file(dir.file("t.nrrd"));
  bytes.resize(bytes.size() - 1000);
  core::write_file_atomic(dir.file("t.nrrd"), bytes);
  EXPECT_THROW(read_volume(dir.file("t.nrrd")), FormatError);
  core::write_file_atomic(dir.file("g.nii"), std::string(400, 'x'));
  EXPECT_THROW(read_volume(dir.file("g.nii")), FormatError);
  core::write_file_atomic(dir.file("g.tif"), std::string("II*\0garbage", 11));
  EXPECT_THROW(read_volume(dir.file("g.tif")), FormatError);
  core::write_file_atomic(dir.file("alone.raw"), std::string(64, '\0'));
  try {
    read_volume(dir.file("alone.raw"));
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("alone.json"), std::string::npos) << e.what();
  }
  // A sidecar that promises more voxels than the data file holds.
  write_volume(v, dir.file("s.raw"));
  auto raw = core::read_file(dir.file("s.raw"));
  raw.resize(raw.size() / 2);
  core::write_file_atomic(dir.file("s.raw"), raw);
  try {
    read_volume(dir.file("s.json"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("needs 8192"), std::string::npos) << e.what();
  }
  core::write_file_atomic(dir.file("b.json"), std::string(R"({"format":"anthesis-raw-volume","type":"uint16","dims":[4,0,4],"spacing_mm":[1,1,1]})"));
  EXPECT_THROW(read_volume(dir.file("b.json")), FormatError);
  core::write_file_atomic(dir.file("c.json"), std::string(R"({"format":"anthesis-raw-volume","type":"int7","dims":[4,4,4],"spacing_mm":[1,1,1]})"));
  EXPECT_THROW(read_volume(dir.file("c.json")), FormatError);
  EXPECT_THROW(read_volume(dir.file("missing.nrrd")), IoError);
}

TEST(VolumeIo, RawSidecarReadsBigEndianAndHeaders) {
  ScratchDir dir;
  // A raw file someone else wrote: 8 header bytes, big-endian uint16.
  std::string bytes(8, 'H');
  for (int n = 0; n < 2 * 3 * 4; ++n) {
    bytes.push_back(static_cast<char>(n >> 8));
    bytes.push_back(static_cast<char>(n * 7 & 0xff));
  }
  core::write_file_atomic(dir.file("scan.bin"), bytes);
  core::write_file_atomic(dir.file("scan.json"), std::string(R"({"format":"anthesis-raw-volume","data":"scan.bin","type":"uint16",
    "dims":[2,3,4],"spacing_mm":[0.1,0.2,0.3],"origin_mm":[1,2,3],"endian":"big","header_bytes":8})"));
  const auto v = std::get<Volume<uint16_t>>(read_volume(dir.file("scan.json")));
  EXPECT_EQ(v.at(1, 0, 0), 7);
  EXPECT_EQ(v.at(1, 2, 3), 23 * 7 & 0xff);
  EXPECT_NEAR(v.grid.spacing[2], 0.3, 1e-12);
  EXPECT_NEAR(v.grid.origin[1], 2.0, 1e-12);
}

// --- independent readers ------------------------------------------------------------------

// Debian's own Python, where python3-nibabel and python3-tifffile install (a python3 earlier on
// the PATH may be another installation without them).
std::string python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

std::string run_python(const std::string& script, const ScratchDir& dir) {
  const std::string py = dir.file("check.py"), out = dir.file("check.out");
  core::write_file_atomic(py, script);
  if (std::system((python() + " '" + py + "' > '" + out + "' 2>&1").c_str()) != 0) {
    return "ERROR " + core::read_text_file(out);
  }
  return core::read_text_file(out);
}

bool python_has(const std::string& module) {
  return std::system((python() + " -c 'import " + module + "' > /dev/null 2>&1").c_str()) == 0;
}

TEST(VolumeIo, IndependentReadersAgree) {
  if (!python_has("nibabel") || !python_has("tifffile")) GTEST_SKIP() << "python3-nibabel or python3-tifffile missing";
  ScratchDir dir;
  Grid g = small_grid(13, 11, 7, Vec3(0.17, 0.21, 0.33));
  const auto v = random_volume<uint16_t>(g, 5, 65536);
  double sum = 0;
  for (uint16_t x : v.data) sum += x;
  write_volume(v, dir.file("v.nii.gz"));
  write_volume(v, dir.file("v.tif"));
  write_volume(v, dir.file("v.nrrd"));
  std::ostringstream py;
  py << "import nibabel, tifffile, numpy as np, gzip\n"
     << "n = nibabel.load('" << dir.file("v.nii.gz") << "')\n"
     << "a = np.asarray(n.dataobj)\n"
     << "print('nii', a.shape, a.dtype, int(a.astype(np.int64).sum()), int(a[3,4,5]), ['%.4f' % z for z in n.header.get_zooms()])\n"
     << "t = tifffile.TiffFile('" << dir.file("v.tif") << "')\n"
     << "b = t.asarray()\n"
     << "print('tif', b.shape, b.dtype, int(b.astype(np.int64).sum()), int(b[5,4,3]), '%.4f' % t.imagej_metadata['spacing'])\n"
     // NRRD by hand: text header up to a blank line, then gzip data (i fastest).
     << "raw = open('" << dir.file("v.nrrd") << "', 'rb').read()\n"
     << "head, data = raw.split(b'\\n\\n', 1)\n"
     << "h = dict(l.split(': ', 1) for l in head.decode().splitlines()[1:] if ': ' in l and not l.startswith('#'))\n"
     << "c = np.frombuffer(gzip.decompress(data), dtype='<u2').reshape(7, 11, 13)\n"
     << "print('nrrd', h['sizes'], int(c.astype(np.int64).sum()), int(c[5,4,3]))\n";
  const std::string out = run_python(py.str(), dir);
  const long long s = static_cast<long long>(sum);
  const int probe = v.at(3, 4, 5);
  // NIfTI is i, j, k (x fastest as numpy's last axis is not): shape (13, 11, 7).
  EXPECT_NE(out.find("nii (13, 11, 7) uint16 " + std::to_string(s) + " " + std::to_string(probe) + " ['0.1700', '0.2100', '0.3300']"),
            std::string::npos) << out;
  EXPECT_NE(out.find("tif (7, 11, 13) uint16 " + std::to_string(s) + " " + std::to_string(probe) + " 0.3300"), std::string::npos) << out;
  EXPECT_NE(out.find("nrrd 13 11 7 " + std::to_string(s) + " " + std::to_string(probe)), std::string::npos) << out;
}

// --- the real CT samples --------------------------------------------------------------------

TEST(VolumeIo, RealCtSamplesReadWithTheirDimensions) {
  const std::string data = test::shared_data();
  if (data.empty()) GTEST_SKIP() << "the shared real data folder is absent";
  struct Case {
    std::string file;
    std::array<int64_t, 3> dims;
  };
  const std::vector<Case> cases = {{"barley_spike_S017_l1.tif", {168, 165, 641}},
                                   {"barley_spike_S017_l4.tif", {219, 54, 224}},
                                   {"barley_seed.tif", {50, 53, 80}},
                                   {"citrus_spine_labels.tif", {393, 392, 387}},
                                   {"bonsai_256.nrrd", {256, 256, 256}}};
  const bool tifffile = python_has("tifffile");
  ScratchDir dir;
  for (const Case& c : cases) {
    const std::string path = data + "/real/ct/" + c.file;
    VolumeFileInfo info;
    const AnyVolume v = read_volume(path, &info);
    EXPECT_EQ(type_of(v), VoxelType::u8) << c.file;
    EXPECT_EQ(grid_of(v).dims, c.dims) << c.file;
    EXPECT_EQ(info.stored_type, "uint8") << c.file;
    // The bonsai's header says "spacing" where NRRD says "spacings"; it reads, and says so.
    if (c.file.ends_with(".nrrd")) {
      EXPECT_NE(info.note.find("'spacing' read as 'spacings'"), std::string::npos) << info.note;
    }
    const Stats s = stats(v);
    EXPECT_LT(s.min, s.max) << c.file;
    EXPECT_GT(s.nonzero, 0) << c.file;
    if (tifffile && c.file.ends_with(".tif")) {
      // tifffile's sum and range must be ours.
      const std::string out = run_python("import tifffile, numpy as np\na = tifffile.imread('" + path +
                                             "')\nprint(a.shape, int(a.min()), int(a.max()), int(a.astype(np.int64).sum()))\n",
                                         dir);
      const auto& vol = std::get<Volume<uint8_t>>(v);
      long long sum = 0;
      for (uint8_t x : vol.data) sum += x;
      std::ostringstream want;
      want << "(" << c.dims[2] << ", " << c.dims[1] << ", " << c.dims[0] << ") " << s.min << " " << s.max << " " << sum;
      EXPECT_NE(out.find(want.str()), std::string::npos) << c.file << ": tifffile says " << out << ", we " << want.str();
    }
  }
}

}  // namespace
}  // namespace anthesis::volume
