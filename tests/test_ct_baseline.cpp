// Paper 000's baselines (Sec. 6, Fig. 15) on two sheets pressed together with no boundary
// between them: the session's strokes as seeds and constraints, the iso-surface merging the
// pair, region growing and graph cut each giving an organ its segment, all scored by the eval
// harness.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "ct/baseline.h"
#include "eval/segmentation.h"

using namespace anthesis;
using namespace anthesis::ct;
using volume::Volume;

namespace {

// Two concentric cylindrical shells, mid-radii 14 and 17 voxels, each 3 voxels thick, so they
// touch along r = 15.5 with one intensity throughout; axis along y at (28, *, 28), 0.2 mm voxels.
constexpr double kPitch = 0.2;
const Vec3 kAxis(28, 0, 28);
int shell_of(const Vec3& p) {
  const double r = std::hypot(p.x() - kAxis.x(), p.z() - kAxis.z());
  const double a = std::atan2(p.z() - kAxis.z(), p.x() - kAxis.x());
  if (p.y() < 6 || p.y() > 40 || std::abs(a) > 1.0) return 0;
  if (std::abs(r - 14) <= 1.5) return 1;
  if (std::abs(r - 17) <= 1.5) return 2;
  return 0;
}

struct Scene {
  Volume<uint8_t> ct;
  Volume<uint16_t> truth;
  flower::CtSession session;
};

Scene make_scene() {
  Scene s;
  const int64_t n = 56;
  s.ct.grid.dims = {n, 48, n};
  s.ct.grid.spacing = Vec3::Constant(kPitch);
  s.ct.data.assign(static_cast<size_t>(s.ct.grid.voxel_count()), 20);
  s.truth.grid = s.ct.grid;
  s.truth.data.assign(s.ct.data.size(), 0);
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < 48; ++j)
      for (int64_t i = 0; i < n; ++i)
        if (const int w = shell_of(Vec3(double(i), double(j), double(k)))) s.ct.at(i, j, k) = 200, s.truth.at(i, j, k) = static_cast<uint16_t>(w);
  s.session.voxel_mm = kPitch;
  s.session.threshold = 100;
  for (const double radius : {14.0, 17.0}) {
    flower::CtSheet sheet;
    sheet.organ = radius < 15 ? "inner" : "outer";
    for (const double y : {12.0, 22.0, 32.0}) {
      flower::CtBeamCurve b;
      b.section.point = s.ct.grid.point_of(Vec3(0, y, 0));
      for (int k = 0; k < 6; ++k) {
        const double a = -0.8 + 1.6 * k / 5.0;
        b.points.push_back(s.ct.grid.point_of(Vec3(kAxis.x() + radius * std::cos(a), y, kAxis.z() + radius * std::sin(a))));
      }
      sheet.beam_curves.push_back(b);
    }
    s.session.petals.push_back(sheet);
  }
  return s;
}

const std::vector<eval::ScoredOrgan> kSheets{{1, "inner"}, {2, "outer"}};

}  // namespace

TEST(CtBaseline, StrokesFollowTheBeamsAndNoVoxelServesTwoOrgans) {
  const Scene s = make_scene();
  PreprocessOptions po;
  po.input_threshold = 100;
  const Preprocessed pre = preprocess(s.ct, po);
  const std::vector<SessionStrokes> strokes = session_strokes(pre, s.session);
  ASSERT_EQ(strokes.size(), 2u);
  for (size_t o = 0; o < 2; ++o) {
    EXPECT_EQ(strokes[o].name, o == 0 ? "inner" : "outer");
    // Three beams, each an arc of 1.6 rad: about 22 (inner) and 27 (outer) voxels long.
    EXPECT_GT(strokes[o].voxels.size(), 50u);
    for (int64_t v : strokes[o].voxels) EXPECT_EQ(s.truth.data[static_cast<size_t>(v)], o + 1) << "a stroke voxel on its own sheet";
  }
  flower::CtSession far = s.session;
  far.petals[0].beam_curves[0].points[2] = Vec3(100, 0, 0);
  try {
    session_strokes(pre, far);
    FAIL() << "a point outside the volume was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("petals[0].beam_curves[0].points[2]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(session_strokes(pre, s.session, 0.0), InputError);
}

TEST(CtBaseline, TheIsoSurfaceMergesTouchingSheets) {
  const Scene s = make_scene();
  const BaselineResult r = run_baseline(BaselineMethod::IsoSurface, s.ct, s.session);
  ASSERT_EQ(r.segments.size(), 1u) << "one connected component";
  EXPECT_EQ(r.segments[0].name, "component.1");
  EXPECT_FALSE(r.segments[0].mesh.empty());
  EXPECT_EQ(r.plant.organs.size(), 1u);
  const eval::SegmentationScore score = eval::score_segmentation(s.truth, r.labels, kSheets);
  EXPECT_EQ(score.found, 2);
  EXPECT_EQ(score.merged, 2);
  EXPECT_EQ(score.separated, 0);
}

// Region growing from 20 seeds a sheet, competing breadth-first on one intensity, splits the pair
// near where they touch. Graph cut keeps every constraint where it was put, but with one
// intensity on both sides its least cut hugs the first sheet's strokes (its shrinking bias), and
// the second sheet's cut takes the first whole: both merged.
TEST(CtBaseline, RegionGrowingSplitsThePairAndGraphCutHugsItsStrokes) {
  const Scene s = make_scene();
  const BaselineResult srg = run_baseline(BaselineMethod::RegionGrowing, s.ct, s.session);
  ASSERT_EQ(srg.segments.size(), 2u);
  EXPECT_EQ(srg.segments[1].name, "outer");
  EXPECT_EQ(srg.constraints, 40) << "20 seeds an organ";
  eval::SegmentationScore score = eval::score_segmentation(s.truth, srg.labels, kSheets);
  std::printf("region growing: found %d merged %d topology wrong %d, Dice %.3f %.3f\n", score.found, score.merged, score.topology_wrong,
              score.organs[0].dice, score.organs[1].dice);
  EXPECT_EQ(score.found, 2);
  EXPECT_EQ(score.merged, 0);
  EXPECT_EQ(score.organs[0].segment, 1);
  EXPECT_EQ(score.organs[1].segment, 2);
  EXPECT_GT(score.mean_dice, 0.8);
  EXPECT_EQ(srg.plant.organs.size(), 2u);

  const BaselineResult cut = run_baseline(BaselineMethod::GraphCut, s.ct, s.session);
  ASSERT_EQ(cut.segments.size(), 2u);
  EXPECT_GT(cut.constraints, 100);
  EXPECT_GT(cut.sigma, 0.0);
  PreprocessOptions po;
  po.input_threshold = 100;
  const std::vector<SessionStrokes> strokes = session_strokes(preprocess(s.ct, po), s.session);
  for (size_t o = 0; o < 2; ++o)
    for (int64_t v : strokes[o].voxels) EXPECT_EQ(cut.labels.data[static_cast<size_t>(v)], o + 1) << "a hard constraint holds";
  score = eval::score_segmentation(s.truth, cut.labels, kSheets);
  std::printf("graph cut: found %d merged %d topology wrong %d, segments of %lld and %lld voxels\n", score.found, score.merged,
              score.topology_wrong, static_cast<long long>(cut.segments[0].voxels), static_cast<long long>(cut.segments[1].voxels));
  EXPECT_LT(cut.segments[0].voxels, 2 * static_cast<int64_t>(strokes[0].voxels.size())) << "the cut hugs the strokes";
  EXPECT_EQ(score.merged, 2);
  EXPECT_EQ(baseline_method_from("graph-cut"), BaselineMethod::GraphCut);
  EXPECT_FALSE(baseline_method_from("watershed"));
  BaselineOptions bad;
  bad.lambda = -1;
  EXPECT_THROW(run_baseline(BaselineMethod::GraphCut, s.ct, s.session, bad), InputError);
  flower::CtSession none = s.session;
  none.petals.clear();
  EXPECT_THROW(run_baseline(BaselineMethod::RegionGrowing, s.ct, none), InputError);
}
