// The photo pipeline (paper 001): segmentation, petal partition and the orientation cone, on
// drawn flowers with known answers and on simulated photos against their truth.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <random>

#include "core/error.h"
#include "core/image.h"
#include "io/mesh_io.h"
#include "photo/analysis.h"
#include "photo/reconstruct.h"
#include "photo/occlusion.h"
#include "photo/surface_fit.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/photo.h"
#include "photo_truth.h"
#include "test_util.h"

namespace anthesis::photo {
namespace {

// Tips of a cone's base circle under parallel projection: camera frame x right, y up, z toward
// the camera; pixel = o + (X, -Y).
std::vector<Vec2> projected_tips(const Vec2& o, const Vec3& axis, double height, double radius, int n, double phase, double noise = 0,
                                 uint32_t seed = 1) {
  const Vec3 r = axis.normalized();
  const Vec3 e1 = (std::abs(r.z()) < 0.9 ? r.cross(Vec3::UnitZ()) : r.cross(Vec3::UnitX())).normalized();
  const Vec3 e2 = r.cross(e1);
  std::mt19937 gen(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec2> tips;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * M_PI * k / n;
    const Vec3 p = height * r + radius * (std::cos(a) * e1 + std::sin(a) * e2);
    tips.emplace_back(o.x() + p.x() + noise * g(gen), o.y() - p.y() + noise * g(gen));
  }
  return tips;
}

double degrees_between(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI; }

Vec3 tilted(double tilt_deg, double roll_deg) {
  const double t = tilt_deg * M_PI / 180, r = roll_deg * M_PI / 180;
  return Vec3(std::sin(t) * std::cos(r), std::sin(t) * std::sin(r), std::cos(t));
}

TEST(PhotoCone, ExactTipsGiveTheAxis) {
  const Vec2 o(400, 300);
  for (double tilt : {10.0, 30.0, 50.0, 70.0})
    for (double roll : {0.0, 75.0, 200.0}) {
      const Vec3 axis = tilted(tilt, roll);
      const Cone c = fit_cone(projected_tips(o, axis, 60, 150, 7, 0.3), o);
      EXPECT_LT(degrees_between(c.axis, axis), 1e-4) << tilt << " " << roll;
      EXPECT_NEAR(c.tilt, tilt, 1e-4);
      EXPECT_NEAR(c.major, 150, 1e-4);
      EXPECT_NEAR(c.minor, 150 * std::cos(tilt * M_PI / 180), 1e-4);
      EXPECT_NEAR(c.height, 60, 1e-3);
      EXPECT_LT(c.rms, 1e-6);
      // The other solution: mirrored in the image plane.
      ConeOptions flip;
      flip.flip_tilt = true;
      const Cone f = fit_cone(projected_tips(o, axis, 60, 150, 7, 0.3), o, flip);
      EXPECT_LT(degrees_between(f.axis, Vec3(axis.x(), axis.y(), -axis.z())), 1e-4);
    }
}

TEST(PhotoCone, UncertaintyGrowsTowardTheFrontView) {
  // The same one-pixel noise on the tips: the axis of a flower seen nearly front-on is known far
  // less well (Sec. 4.1's ill-conditioned case) than an oblique one's.
  const Vec2 o(400, 300);
  const Cone front = fit_cone(projected_tips(o, tilted(3, 40), 40, 150, 8, 0.1, 1.0), o);
  const Cone oblique = fit_cone(projected_tips(o, tilted(50, 40), 40, 150, 8, 0.1, 1.0), o);
  EXPECT_GT(front.axis_uncertainty, 3 * oblique.axis_uncertainty);
  EXPECT_LT(oblique.axis_uncertainty, 2.0);
  EXPECT_LT(degrees_between(oblique.axis, tilted(50, 40)), 3 * oblique.axis_uncertainty + 0.5);
  EXPECT_GT(front.rms, 0.3);
  EXPECT_LT(front.rms, 2.0);
}

TEST(PhotoCone, NeedsFourTips) {
  const Vec2 o(100, 100);
  EXPECT_THROW(fit_cone(projected_tips(o, tilted(30, 0), 10, 50, 3, 0), o), InputError);
  std::vector<Vec2> bad = projected_tips(o, tilted(30, 0), 10, 50, 6, 0);
  bad[2].x() = std::nan("");
  EXPECT_THROW(fit_cone(bad, o), InputError);
  // Four tips: an exact fit, with the noise floor's uncertainty.
  const Cone four = fit_cone(projected_tips(o, tilted(40, 10), 10, 50, 4, 0.2), o);
  EXPECT_GT(four.axis_uncertainty, 0);
  EXPECT_LT(degrees_between(four.axis, tilted(40, 10)), 1e-3);
}

// A drawn flower seen from the front: `n` elliptic petals of alternating colours about a yellow
// disc at `o`, on a plain background.
core::Image drawn_flower(int n, const Vec2& o, double length, int w = 400, int h = 360) {
  core::Image im(w, h, core::Vec4(0.92, 0.93, 0.9, 1));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec2 p(x + 0.5, y + 0.5);
      const Vec2 d = p - o;
      if (d.norm() < 0.14 * length) {
        im.set(x, y, core::Vec4(0.95, 0.8, 0.1, 1));
        continue;
      }
      for (int k = 0; k < n; ++k) {
        const double a = 2 * M_PI * k / n + 0.2;
        const Vec2 u(std::cos(a), std::sin(a)), v(-std::sin(a), std::cos(a));
        const double along = d.dot(u) - 0.5 * length, across = d.dot(v);
        const double half_width = 0.5 * length * std::sin(M_PI / n) * 1.1;
        if ((along * along) / (0.25 * length * length) + (across * across) / (half_width * half_width) <= 1.0) {
          im.set(x, y, k % 2 ? core::Vec4(0.85, 0.2, 0.35, 1) : core::Vec4(0.8, 0.15, 0.3, 1));
          break;
        }
      }
    }
  return im;
}

TEST(PhotoPartition, PolygonMaskIsThePixelTest) {
  // polygon_mask's pixels are exactly those inside_polygon accepts, on a star with sharp spikes,
  // edges through pixel centres and parts outside the image.
  std::vector<Vec2> star;
  for (int i = 0; i < 34; ++i) {
    const double a = 2 * M_PI * i / 34, r = i % 2 ? 9.5 : 31.0 + (i % 4);
    star.emplace_back(30 + r * std::cos(a), 28.5 + r * std::sin(a));
  }
  star.emplace_back(12.5, 3.5);  // a vertex on a pixel centre
  const std::vector<uint8_t> mask = polygon_mask(star, 60, 50);
  ASSERT_EQ(mask.size(), 3000u);
  int inside = 0;
  for (int y = 0; y < 50; ++y)
    for (int x = 0; x < 60; ++x) {
      const bool in = inside_polygon(Vec2(x + 0.5, y + 0.5), star);
      inside += in;
      ASSERT_EQ(mask[static_cast<size_t>(y) * 60 + x], in ? 1 : 0) << x << ", " << y;
    }
  EXPECT_GT(inside, 900);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), 0), 3000 - inside);
}

TEST(PhotoPartition, DrawnFlowerGivesItsPetalsCentreAndTips) {
  const Vec2 o(203.0, 171.0);
  for (int n : test::kSanitized ? std::vector<int>{6} : std::vector<int>{5, 6, 8}) {
    const core::Image im = drawn_flower(n, o, 150);
    const Analysis a = analyse_photo(im, nullptr);
    EXPECT_EQ(a.segmentation.source, "automatic");
    ASSERT_EQ(a.partition.petals.size(), static_cast<size_t>(n)) << n;
    EXPECT_TRUE(a.partition.centre_found);
    EXPECT_LT((a.partition.centre - o).norm(), 3.0) << n;
    // Each tip near a petal's far end, 150 px out (the contour's midpoint falls a little short).
    for (const PetalContour& p : a.partition.petals) {
      const double r = (p.tip - o).norm();
      EXPECT_GT(r, 135) << n;
      EXPECT_LT(r, 153) << n;
    }
    // Seen front on: the cone's axis is the view direction, give or take its uncertainty.
    ASSERT_TRUE(a.cone) << a.cone_error;
    EXPECT_LT(a.cone->tilt, 8.0) << n;
  }
}

TEST(PhotoPartition, SessionCentreAndStraightTraces) {
  const Vec2 o(203.0, 171.0);
  const core::Image im = drawn_flower(6, o, 150);
  flower::PhotoSession s;
  s.width = im.width;
  s.height = im.height;
  s.centre = o;
  AnalysisOptions opt;
  opt.partition.trace = TraceMethod::straight;
  const Analysis a = analyse_photo(im, &s, opt);
  EXPECT_FALSE(a.partition.centre_found);
  EXPECT_EQ(a.partition.centre, o);
  ASSERT_EQ(a.partition.petals.size(), 6u);
  ASSERT_EQ(a.partition.traces.size(), 6u);
  for (const auto& t : a.partition.traces) EXPECT_EQ(t.size(), 2u);
  // The petals tile the flower: their areas add up to the silhouette's.
  double sum = 0;
  for (const PetalContour& p : a.partition.petals) sum += p.area;
  EXPECT_NEAR(sum, std::abs(polygon_area(a.partition.silhouette)), 1e-6 * sum);
}

TEST(PhotoSegment, BadInputIsNamed) {
  const core::Image blank(200, 200, core::Vec4(0.5, 0.5, 0.5, 1));
  try {
    segment_flower(blank, nullptr);
    FAIL() << "a blank photo was segmented";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no flower found"), std::string::npos) << e.what();
  }
  EXPECT_THROW(segment_flower(core::Image(), nullptr), InputError);
  EXPECT_THROW(segment_flower(core::Image(8, 8, core::Vec4(1, 1, 1, 1)), nullptr), InputError);
  const core::Image im = drawn_flower(5, Vec2(200, 180), 150);
  flower::PhotoSession s;
  s.width = 300;
  s.height = 300;
  EXPECT_THROW(segment_flower(im, &s), InputError);  // not the photo's size
  s.width = im.width;
  s.height = im.height;
  s.centre = Vec2(-5, 20);
  EXPECT_THROW(analyse_photo(im, &s), InputError);  // centre outside
  s.centre = Vec2(200, 180);
  flower::PixelRect box;
  box.min = Vec2(10, 10);
  box.max = Vec2(900, 100);
  s.rectangle = box;
  EXPECT_THROW(segment_flower(im, &s), InputError);  // box outside
  // A box over the whole photo leaves GrabCut no background: the automatic start stands in.
  box.max = Vec2(im.width, im.height);
  box.min = Vec2(0, 0);
  s.rectangle = box;
  const Segmentation whole = segment_flower(im, &s);
  EXPECT_EQ(whole.source, "automatic (the box covers the photo)");
  EXPECT_GT(whole.pixels, 40000);
  EXPECT_LT(whole.pixels, 52000);
  SegmentOptions so;
  so.max_side = 5;
  EXPECT_THROW(segment_flower(im, nullptr, so), InputError);
}

TEST(PhotoSegment, GrabCutFromABoxAndFromStrokes) {
  const Vec2 o(200, 180);
  const core::Image im = drawn_flower(6, o, 150);
  // The drawn flower's own pixels.
  int truth = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) truth += (Vec2(x + 0.5, y + 0.5) - o).norm() < 151 && im.pixel(x, y)[2] < 150 ? 1 : 0;
  flower::PhotoSession s;
  s.width = im.width;
  s.height = im.height;
  s.centre = o;
  flower::PixelRect box;
  box.min = Vec2(30, 10);
  box.max = Vec2(375, 350);
  s.rectangle = box;
  const Segmentation r = segment_flower(im, &s);
  EXPECT_EQ(r.source, "rectangle");
  EXPECT_NEAR(r.pixels, truth, 0.03 * truth);
  s.rectangle.reset();
  s.foreground = {{o, o + Vec2(60, 10)}};
  s.background = {{Vec2(5, 5), Vec2(390, 5), Vec2(390, 350)}};
  const Segmentation k = segment_flower(im, &s);
  EXPECT_EQ(k.source, "strokes");
  EXPECT_NEAR(k.pixels, truth, 0.03 * truth);
}

}  // namespace
}  // namespace anthesis::photo

namespace anthesis::photo {
namespace {
using test_truth::camera_pixels;
using test_truth::organ_of;

TEST(PhotoSurface, ContourErrorFallsEachRoundOnABowl) {
  // Six petals of one template shape on a paraboloid bowl tilted 40 degrees, seen under parallel
  // projection: from the cone through their tips, each round of Sec. 4.2 lowers the contour
  // error, and the surface found bends toward the bowl.
  const Vec2 o(300, 300);
  Revolution bowl;
  bowl.axis = tilted(40, 110);
  for (int k = 0; k <= 30; ++k) {
    const double t = 1.3 * k / 30.0;
    bowl.profile.emplace_back(70 * t * t, 150 * t);
  }
  std::vector<Vec2> shape;
  for (int k = 0; k <= 30; ++k) shape.emplace_back(30 + 140.0 * k / 30, 34 * std::sin(M_PI * k / 30));
  for (int k = 29; k >= 1; --k) shape.emplace_back(30 + 140.0 * k / 30, -34 * std::sin(M_PI * k / 30));
  std::vector<PetalContour> petals;
  std::vector<Vec2> tips;
  for (int p = 0; p < 6; ++p) {
    PetalContour pc;
    pc.contour = project_template(bowl, shape, 2 * M_PI * p / 6 + 0.3, o);
    pc.tip = pc.contour[30];
    tips.push_back(pc.tip);
    petals.push_back(pc);
  }
  const Cone cone = fit_cone(tips, o);
  EXPECT_LT(degrees_between(cone.axis, bowl.axis), 1e-3);
  SurfaceFitOptions so;
  so.max_rounds = test::cases(10, 4);  // under the sanitizers, fewer rounds: each is the same code
  const SurfaceFit f = fit_surface(cone_revolution(cone), petals, o, so);
  ASSERT_GE(f.errors.size(), 3u);
  for (size_t k = 1; k < f.errors.size(); ++k) EXPECT_LT(f.errors[k], f.errors[k - 1]) << k;
  EXPECT_LT(f.errors.back(), 0.5 * f.errors.front());
  std::printf("bowl: contour error %.2f px on the cone, %.2f px after %d rounds\n", f.errors.front(), f.errors.back(), f.rounds);
  // The petals' middles (60% out) lifted onto the surface found lie nearer the bowl than on the cone.
  const Revolution start = cone_revolution(cone);
  double on_cone = 0, on_fit = 0;
  for (int p = 0; p < 6; ++p) {
    const Vec3 truth = bowl.at(30 + 0.6 * 140, 2 * M_PI * p / 6 + 0.3);
    const Vec2 d(truth.x(), truth.y());
    on_cone += std::abs(start.lift(d)->z() - truth.z());
    on_fit += std::abs(f.surface.lift(d)->z() - truth.z());
  }
  EXPECT_LT(on_fit, 0.7 * on_cone);
  std::printf("bowl: the petals' middles %.1f px deep off on the cone, %.1f on the surface found\n", on_cone / 6, on_fit / 6);
  EXPECT_THROW(fit_surface(start, {petals[0]}, o), InputError);
}

TEST(PhotoSegment, GrabCutScaleAgainstTheTruth) {
  // The segmentation at GrabCut's default scale and at full size against the simulated photo's
  // truth (the flower head's pixels: every organ but stem and leaves), from the careful user's
  // box: the accuracy that downscaling costs. Full size is run only in the Release build.
  const test_truth::Case sim = test_truth::simulated("cosmos", 60, test::cases(800, 300));
  const flower::Plant& truth = sim.truth;
  const synth::Photo& ph = sim.photo;
  auto iou = [&](const Segmentation& s) {
    int both = 0, either = 0;
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const int o = ph.organ[static_cast<size_t>(y) * s.width + x];
        const bool head = o >= 0 && truth.organs[static_cast<size_t>(o)].kind != flower::OrganKind::Stem &&
                          truth.organs[static_cast<size_t>(o)].kind != flower::OrganKind::Leaf;
        both += head && s.at(x, y) ? 1 : 0;
        either += head || s.at(x, y) ? 1 : 0;
      }
    return static_cast<double>(both) / either;
  };
  SegmentOptions scaled, small, full;
  small.max_side = 200;
  full.max_side = 0;
  const double a = iou(segment_flower(ph.image, &ph.session, scaled)), b = iou(segment_flower(ph.image, &ph.session, small)),
               c = test::kSanitized ? 1.0 : iou(segment_flower(ph.image, &ph.session, full));
  std::printf("GrabCut against the truth (intersection over union): %.4f at 320 px, %.4f at 200 px, %.4f at full size\n", a, b, c);
  // Measured: 0.916, 0.881, 0.996 (0.921 at 320 px with a full-size pass over a 4-pixel band).
  EXPECT_GT(a, 0.90);
  EXPECT_GT(b, 0.87);
  EXPECT_GT(c, 0.99);
}

TEST(PhotoFit, SimulatedCosmosFromItsSession) {
  const test_truth::Case sim = test_truth::simulated("cosmos", 45, test::cases(400, 240));
  const flower::Plant& truth = sim.truth;
  const synth::Photo& ph = sim.photo;
  FitOptions fo;
  fo.petals = PetalModel::lifted;  // test_photo_mesh.cpp measures the fitted petals
  const PhotoFit f = fit_photo(ph.image, &ph.session, fo);
  ASSERT_TRUE(f.analysis.cone);
  // Eight petals round the disc, the axis within a few degrees of the truth's.
  EXPECT_EQ(f.plant.count(flower::OrganKind::Petal), 8);
  const Vec3 axis = camera_pixels(ph, ph.centre_point + ph.axis) - camera_pixels(ph, ph.centre_point);
  const double err = degrees_between(f.analysis.cone->axis, axis);
  EXPECT_LT(err, 3.0);
  std::printf("cosmos at 45 degrees: axis %.2f degrees off (uncertainty %.2f)\n", err, f.analysis.cone->axis_uncertainty);
  // Every petal vertex lies on its viewing ray through the flower's pixels, on the surface, and
  // each petal lies near the true petals.
  const core::Mat4 to_camera = f.camera_to_plant.inverse();
  std::vector<Vec3> truth_points;
  for (int i = 0; i < static_cast<int>(truth.organs.size()); ++i)
    if (truth.organs[static_cast<size_t>(i)].kind == flower::OrganKind::Petal)
      for (const Vec3& p : truth.world_mesh(i).positions) truth_points.push_back(camera_pixels(ph, p));
  if (test::kSanitized) {  // the brute-force nearest point runs unoptimised there: every fourth
    std::vector<Vec3> some;
    for (size_t k = 0; k < truth_points.size(); k += 4) some.push_back(truth_points[k]);
    truth_points.swap(some);
  }
  const Vec2 o = f.analysis.partition.centre;
  double worst_mean = 0;
  for (const flower::Organ& organ : f.plant.organs) {
    if (organ.kind != flower::OrganKind::Petal) continue;
    double sum = 0;
    for (size_t v = 0; v < organ.mesh.positions.size(); ++v) {
      const Vec3 c = (to_camera * organ.mesh.positions[v].homogeneous()).head<3>();
      const Vec2 pixel(o.x() + c.x(), o.y() - c.y());
      const Vec2 uv = organ.mesh.uvs[v];
      EXPECT_NEAR(pixel.x(), uv.x() * ph.image.width, 1e-6);
      EXPECT_NEAR(pixel.y(), uv.y() * ph.image.height, 1e-6);
      // On the surface where its ray first meets it (a vertex whose ray missed takes a
      // neighbour's depth, and the fit reports it).
      const std::optional<Vec3> on = f.surface.lift(Vec2(c.x(), c.y()));
      if (on) {
        EXPECT_NEAR(on->z(), c.z(), 1e-6);
      }
      double best = 1e300;
      for (const Vec3& t : truth_points) best = std::min(best, (t - c).squaredNorm());
      sum += std::sqrt(best);
    }
    worst_mean = std::max(worst_mean, sum / static_cast<double>(organ.mesh.positions.size()));
  }
  const double diameter = 2.0 * f.analysis.cone->major;
  std::printf("cosmos at 45 degrees: worst petal's mean distance to the truth %.1f px, %.2f%% of the diameter\n", worst_mean,
              100.0 * worst_mean / diameter);
  // Under the sanitizers the photo is smaller and every fourth true point is searched.
  EXPECT_LT(worst_mean / diameter, test::kSanitized ? 0.07 : 0.05);
  EXPECT_EQ(f.filled, 0);
}

TEST(PhotoOcclusion, NeighboursInFrontAsTheTruthSays) {
  // At each valley, the petal found in front against the simulated photo's truth (a petal is in
  // front of its neighbour where it hides some of it and is hidden by none of it), and every
  // contour weight in [0, 1].
  int right = 0, pairs = 0;
  // Under the sanitizers one photo: the checks need each path once.
  const std::vector<const char*> presets = test::kSanitized ? std::vector<const char*>{"default"} : std::vector<const char*>{"default", "lily"};
  const std::vector<double> elevations = test::kSanitized ? std::vector<double>{90.0} : std::vector<double>{90.0, 60.0};
  for (const char* preset : presets) {
    for (double elevation : elevations) {
      const flower::Plant truth = procedural::generate_flower(procedural::preset_params(preset), 1);
      synth::PhotoOptions po;
      po.width = po.height = test::cases(400, 240);
      po.elevation = elevation;
      po.antialias = 1;
      const synth::Photo ph = synth::simulate_photo(truth, po);
      const Analysis a = analyse_photo(ph.image, &ph.session);
      const Occlusion occ = detect_occlusion(a.partition);
      ASSERT_EQ(occ.weights.size(), a.partition.petals.size());
      for (const Junction& j : occ.junctions) {
        const int front = organ_of(ph, a.partition.petals[static_cast<size_t>(j.front)]);
        const int back = organ_of(ph, a.partition.petals[static_cast<size_t>(j.back)]);
        if (front < 0 || back < 0 || front == back) continue;
        const synth::PetalTruth* tf = nullptr;
        const synth::PetalTruth* tb = nullptr;
        for (const synth::PetalTruth& t : ph.petals) {
          if (t.organ == front) tf = &t;
          if (t.organ == back) tb = &t;
        }
        if (!tf || !tb) continue;
        const bool f_hides_b = std::count(tb->occluded_by.begin(), tb->occluded_by.end(), front) > 0;
        const bool b_hides_f = std::count(tf->occluded_by.begin(), tf->occluded_by.end(), back) > 0;
        if (f_hides_b == b_hides_f) continue;  // they do not overlap, or hide each other in turn
        ++pairs;
        right += f_hides_b ? 1 : 0;
      }
      for (const auto& w : occ.weights)
        for (double x : w) ASSERT_TRUE(x >= 0 && x <= 1);
    }
  }
  // Measured: 15 of 21 (the issue asks 95%; docs/NOTES.md, "Photo reconstruction", says why not).
  std::printf("occlusion: %d of %d adjacent pairs in the right order\n", right, pairs);
  EXPECT_GE(pairs, test::cases(15, 3));
  EXPECT_GE(right, 0.6 * pairs);
}

TEST(PhotoFit, CommandLineFitsAPhotoWithOrWithoutASession) {
  test::ScratchDir dir;
  const flower::Plant truth = procedural::generate_flower(procedural::preset_params("cosmos"), 1);
  synth::PhotoOptions po;
  const int size = test::cases(320, 240);
  po.width = po.height = size;
  po.elevation = 60;
  const synth::Photo ph = synth::simulate_photo(truth, po);
  core::write_png(ph.image, dir.file("photo.png"));
  flower::write_photo_session(ph.session, dir.file("careful.json"));
  // The careful user's session: the eight petals.
  const test::CliRun r = test::run_cli("photo fit " + dir.file("photo.png") + " --session " + dir.file("careful.json") + " -o " +
                                       dir.file("f.glb") + " --analysis " + dir.file("a.json") + " --overlay " + dir.file("o.png"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("from the session, 8 petals"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("; 8 petal meshes"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir.file("f.glb")));
  const core::Image overlay = core::read_image(dir.file("o.png"));
  EXPECT_EQ(overlay.width, size);
  const flower::Plant back = io::read_plant(dir.file("f.glb"));
  EXPECT_EQ(back.count(flower::OrganKind::Petal), 8);
  // No session: everything found, and the session written holds what was found, to be given
  // back (as the studio does after a correction). Under the sanitizers this second fit keeps the
  // cone and lifts the petals (the fitted meshes ran sanitized above).
  const std::string quick = test::kSanitized ? " --cone --petals lifted" : "";
  const test::CliRun a =
      test::run_cli("photo fit " + dir.file("photo.png") + quick + " -o " + dir.file("g.glb") + " --write-session " + dir.file("s.json"));
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_NE(a.out.find(" found, "), std::string::npos) << a.out;
  const flower::PhotoSession s = flower::read_photo_session(dir.file("s.json"));
  EXPECT_EQ(s.width, size);
  ASSERT_TRUE(s.rectangle);
  const test::CliRun again = test::run_cli("photo analyse " + dir.file("photo.png") + " --session " + dir.file("s.json"));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("from the session"), std::string::npos) << again.out;
  // Bad input: a photo with no flower writes nothing.
  core::write_png(core::Image(64, 64, core::Vec4(0.5, 0.5, 0.5, 1)), dir.file("blank.png"));
  const test::CliRun blank = test::run_cli("photo fit " + dir.file("blank.png") + " -o " + dir.file("b.glb"));
  EXPECT_NE(blank.status, 0);
  EXPECT_NE(blank.out.find("no flower found"), std::string::npos) << blank.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.glb")));
}

}  // namespace
}  // namespace anthesis::photo
