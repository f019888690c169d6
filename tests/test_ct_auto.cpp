// The CT auto mode (paper 000's future work): the geodesic level sets it reads the shafts from,
// the sheets traced across sections, and the whole session found on simulated CTs of flowers
// with their petals pressed together, scored against the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "core/polyline.h"
#include "ct/auto_session.h"
#include "ct/level_sets.h"
#include "ct/reconstruct.h"
#include "ct/sheet_tracing.h"
#include "eval/segmentation.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/ct.h"

using namespace anthesis;
using namespace anthesis::ct;
using volume::Volume;

namespace {

/// A volume of nx x ny x nz voxels at 0.2 mm, `value(p)` at each voxel centre (index space).
Volume<uint8_t> draw(int64_t nx, int64_t ny, int64_t nz, const std::function<double(const Vec3&)>& value) {
  Volume<uint8_t> v;
  v.grid.dims = {nx, ny, nz};
  v.grid.spacing = Vec3::Constant(0.2);
  v.data.resize(static_cast<size_t>(nx * ny * nz));
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i) v.at(i, j, k) = static_cast<uint8_t>(std::clamp(value(Vec3(double(i), double(j), double(k))), 0.0, 255.0));
  return v;
}

PreprocessOptions fixed_threshold() {
  PreprocessOptions o;
  o.threshold = 100;
  return o;
}

}  // namespace

// A tube that forks: one component a band along the trunk, on its axis, then one a branch; the
// geodesic distance along the straight trunk is its length.
TEST(CtLevelSets, ATubeIsOneSectionABandUntilItForks) {
  const Vec3 fork(20, 20, 30);
  const auto near_segment = [](const Vec3& p, const Vec3& a, const Vec3& b) { return core::distance_to_polyline(p, {a, b}); };
  const Volume<uint8_t> v = draw(40, 40, 60, [&](const Vec3& p) {
    const double d = std::min({near_segment(p, Vec3(20, 20, 0), fork), near_segment(p, fork, Vec3(8, 20, 58)), near_segment(p, fork, Vec3(32, 20, 58))});
    return d < 3.0 ? 200.0 : 20.0;
  });
  const Preprocessed pre = preprocess(v, fixed_threshold());
  std::vector<int64_t> seeds;
  for (int64_t j = 0; j < 40; ++j)
    for (int64_t i = 0; i < 40; ++i)
      if (pre.in_foreground(i + 40 * j)) seeds.push_back(i + 40 * j);
  ASSERT_FALSE(seeds.empty());
  const LevelGraph g = level_graph(pre, seeds);
  EXPECT_EQ(g.reached, pre.foreground_voxels);
  // Along the trunk: one component a band, its centroid on the axis, at the band's height.
  for (int level = 2; level < 26; ++level) {
    ASSERT_EQ(g.by_level[static_cast<size_t>(level)].size(), 1u) << level;
    const LevelComponent& c = g.components[static_cast<size_t>(g.by_level[static_cast<size_t>(level)].front())];
    EXPECT_NEAR(c.centroid.x(), 20, 0.3);
    EXPECT_NEAR(c.centroid.y(), 20, 0.3);
    EXPECT_NEAR(c.centroid.z(), level + 0.5, 0.8);
    EXPECT_LT(c.spread[0], 2.0) << "a disc of radius 3";
  }
  // Past the fork: two, one a branch, side by side.
  const auto& far = g.by_level[50];
  ASSERT_EQ(far.size(), 2u);
  const Vec3 a = g.components[static_cast<size_t>(far[0])].centroid, b = g.components[static_cast<size_t>(far[1])].centroid;
  EXPECT_GT((a - b).norm(), 15.0);
  // Every component but the first touches one below.
  for (size_t c = 0; c < g.components.size(); ++c)
    if (g.components[c].level > 0) {
      EXPECT_FALSE(g.components[c].below.empty()) << c;
    }
  EXPECT_THROW(level_graph(pre, {}), InputError);
  EXPECT_THROW(level_graph(pre, seeds, 0.0), InputError);
}

// Two curved sheets pressed together along part of their width, the darker rim between them
// (as a real petal's faces are fainter than its middle): traced on planar sections as two
// sheets, each one's beams on its own mid-surface.
TEST(CtTracing, TwoPressedSheetsAreTracedApart) {
  // Around the z axis through (40, 40): sheet A on radius 20 for azimuths 0-150 degrees,
  // sheet B on radius 22.5 for 120-270 degrees: they overlap, pressed, over 120-150.
  const Vec3 c(40, 40, 0);
  const auto sheet = [&](const Vec3& p, double radius, double from, double to) {
    const Vec3 q = p - c;
    double az = std::atan2(q.y(), q.x()) * 180.0 / std::numbers::pi;
    if (az < 0) az += 360;
    if (az < from || az > to) return 0.0;
    const double d = std::abs(std::hypot(q.x(), q.y()) - radius);
    return d < 1.25 ? 1.0 - 0.5 * d / 1.25 : 0.0;  // bright middle, fainter faces
  };
  const Volume<uint8_t> v = draw(80, 80, 50, [&](const Vec3& p) {
    return 20 + 200 * std::max(sheet(p, 20, 0, 150), sheet(p, 22.5, 120, 270));
  });
  const Preprocessed pre = preprocess(v, fixed_threshold());
  flower::CtFrame frame;
  frame.receptacle_top = pre.grid.point_of(Vec3(40, 40, 2));
  frame.b1 = Vec3::UnitZ();
  frame.b2 = Vec3::UnitX();
  frame.b3 = Vec3::UnitY();
  const ForegroundExtent extent = foreground_extent(pre, frame);
  EXPECT_TRUE(extent.upright);
  const TraceResult r = trace_sheets(pre, frame, extent);
  ASSERT_EQ(r.sheets.size(), 2u);
  EXPECT_NEAR(r.median_thickness_voxels, 2.0, 1.0);
  for (const TracedSheet& s : r.sheets) {
    EXPECT_GE(s.beams.size(), 3u);
    EXPECT_LE(s.beams.size(), 5u);
    EXPECT_GT(s.confidence, 0.5);
    // Which sheet: its beams' mean radius.
    double radius = 0;
    int n = 0;
    for (const flower::CtBeamCurve& b : s.beams) {
      EXPECT_EQ(b.section.type, flower::CtSection::Type::Plane);
      for (const Vec3& p : b.points) {
        const Vec3 q = pre.grid.index_of(p) - c;
        radius += std::hypot(q.x(), q.y()), ++n;
      }
    }
    radius /= n;
    const double own = radius < 21.25 ? 20.0 : 22.5;
    for (const flower::CtBeamCurve& b : s.beams)
      for (const Vec3& p : b.points) {
        const Vec3 q = pre.grid.index_of(p) - c;
        EXPECT_NEAR(std::hypot(q.x(), q.y()), own, 0.75) << "a beam point off its own sheet's mid-surface";
      }
  }
  EXPECT_NE(r.sheets[0].beams.front().points.front(), r.sheets[1].beams.front().points.front());
}

namespace {

struct AutoScore {
  eval::SegmentationScore sheets;
  int shafts = 0, shafts_found = 0;
};

/// The auto mode on a preset's simulated CT, its petals pressed: the session found, fitted,
/// its sheets scored by the harness and each true shaft matched to a fitted one whose axis
/// lies within 2 voxels of it on average.
AutoScore run_auto(const std::string& preset, double voxel) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params(preset));
  synth::CtOptions o;
  o.voxel = voxel;
  o.contact = true;
  const synth::CtScan scan = synth::simulate_ct(plant, o);
  PreprocessOptions po;
  po.background_sigmas = AutoOptions{}.background_sigmas;
  const Preprocessed pre = preprocess(scan.ct, po);
  const AutoSession found = auto_session(pre);
  for (const AutoOrgan& a : found.organs) std::printf("  %s: confidence %.2f (%s)\n", a.name.c_str(), a.confidence, a.basis.c_str());
  const Reconstruction r = reconstruct(pre, found.session);
  AutoScore score;
  std::vector<eval::ScoredOrgan> sheets;
  for (const synth::OrganTruth& t : scan.organs)
    if (flower::is_sheet(t.kind)) sheets.push_back({t.label, t.name});
  score.sheets = eval::score_segmentation(scan.labels, r.labels, sheets);
  std::printf("%s at %.2f mm: %zu sheets, %d found, %d merged, %d topology wrong, mean Dice %.3f\n", preset.c_str(), voxel,
              score.sheets.organs.size(), score.sheets.found, score.sheets.merged, score.sheets.topology_wrong, score.sheets.mean_dice);
  const volume::Grid& g = scan.ct.grid;
  for (int k = 0; k < static_cast<int>(scan.truth.organs.size()); ++k) {
    const flower::Organ& organ = scan.truth.organs[static_cast<size_t>(k)];
    if ((organ.kind != flower::OrganKind::Pistil && organ.kind != flower::OrganKind::Stamen) || !organ.skeleton) continue;
    const core::Mat4 w = scan.truth.world_matrix(k);
    std::vector<Vec3> axis;
    for (const Vec3& p : organ.skeleton->points) axis.push_back(g.index_of(synth::ct_point((w * p.homogeneous()).head<3>())));
    ++score.shafts;
    double best = 1e30;
    for (const OrganFit& f : r.organs) {
      if ((f.kind != flower::OrganKind::Pistil && f.kind != flower::OrganKind::Stamen) || f.axis.empty()) continue;
      double mean = 0;
      for (const Vec3& p : f.axis) mean += core::distance_to_polyline(p, axis);
      best = std::min(best, mean / static_cast<double>(f.axis.size()));
    }
    std::printf("  %s: nearest fitted shaft %.2f voxels from its axis on average\n", scan.truth.organ_name(k).c_str(), best);
    score.shafts_found += best < 2.0;
  }
  return score;
}

}  // namespace

// The figure: on the same pressed volumes as the careful user's fit, at least 90% of the
// petals found and every pistil and stamen shaft, with no two petals merged.
TEST(CtAuto, FindsThePressedTulipsPetalsAndShafts) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "a whole flower's CT; the auto mode's parts run sanitized in CtLevelSets, CtTracing and CtAuto.BadVolumes";
#endif
  const AutoScore s = run_auto("tulip", 0.25);
  EXPECT_GE(s.sheets.found, static_cast<int>(std::ceil(0.9 * static_cast<double>(s.sheets.organs.size()))));
  EXPECT_EQ(s.sheets.merged, 0);
  EXPECT_GT(s.sheets.mean_dice, 0.7) << "the careful user's session: 0.83 (CtReconstruct)";
  EXPECT_EQ(s.shafts, 7);
  EXPECT_EQ(s.shafts_found, s.shafts);
}

// Long (make test-long): the tulip's test above carries the figure in make test.
TEST(CtAutoLong, FindsTheDefaultFlowersSepalsPetalsAndSixteenStamens) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "a whole flower's CT; the auto mode's parts run sanitized in CtLevelSets, CtTracing and CtAuto.BadVolumes";
#endif
  const AutoScore s = run_auto("default", 0.2);
  EXPECT_GE(s.sheets.found, static_cast<int>(std::ceil(0.9 * static_cast<double>(s.sheets.organs.size()))));
  EXPECT_EQ(s.sheets.merged, 0);
  EXPECT_GT(s.sheets.mean_dice, 0.75);
  EXPECT_GE(s.shafts_found, s.shafts - 1) << "16 stamens and a pistil";
}

// A volume with nothing like a flower: a clear error, or notes saying what was not found.
TEST(CtAuto, BadVolumes) {
  // A ball floating in the middle: no stem cut at the border, no branches, no sheets.
  const Volume<uint8_t> ball = draw(30, 30, 30, [](const Vec3& p) { return (p - Vec3(15, 15, 15)).norm() < 6 ? 200.0 : 20.0; });
  const AutoSession a = auto_session(preprocess(ball, fixed_threshold()));
  EXPECT_TRUE(a.session.petals.empty());
  EXPECT_TRUE(a.session.stamens.empty());
  ASSERT_FALSE(a.notes.empty());
  EXPECT_NE(a.notes.front().find("border"), std::string::npos) << a.notes.front();
  // A stem standing on the volume's floor: its cut found, the axis up its middle.
  const Volume<uint8_t> stem = draw(30, 30, 40, [](const Vec3& p) { return std::hypot(p.x() - 12, p.y() - 17) < 4 ? 200.0 : 20.0; });
  const Preprocessed pre = preprocess(stem, fixed_threshold());
  const AutoSession b = auto_session(pre);
  ASSERT_GE(b.session.stem.control_points.size(), 2u);
  for (const Vec3& p : b.session.stem.control_points) {
    const Vec3 q = pre.grid.index_of(p);
    EXPECT_NEAR(q.x(), 12, 0.6);
    EXPECT_NEAR(q.y(), 17, 0.6);
  }
  EXPECT_NEAR(std::abs(b.session.frame.b1.z()), 1.0, 1e-3);
  // The air-noise threshold: above the air's noise (30 +- 4), well below the tissue (180).
  const Volume<uint8_t> noisy = draw(20, 20, 20, [](const Vec3& p) { return (p - Vec3(10, 10, 10)).norm() < 5 ? 180.0 : 30.0 + 4.0 * std::sin(p.x() * 7.1 + p.y() * 3.3 + p.z()); });
  const int t = background_threshold(noisy, 5.0);
  EXPECT_GT(t, 34);
  EXPECT_LT(t, 60);
}
