// Scoring what was simulated: point clouds against surfaces, rigid alignment first, units that
// do not match refused, and the organ traits a lab tabulates.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/shapes.h"
#include "eval/distance.h"
#include "eval/traits.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "test_util.h"

using namespace anthesis;
using core::Vec3;

namespace {
/// The corners and face centres of a unit cube: points on its surface.
core::TriangleMesh points_on(const core::TriangleMesh& m, double offset) {
  core::TriangleMesh cloud;
  for (size_t i = 0; i < m.positions.size(); ++i) cloud.positions.push_back(m.positions[i] + offset * m.normals[i]);
  return cloud;
}
}  // namespace

TEST(EvalScans, APointCloudIsScoredAgainstASurface) {
  core::TriangleMesh sphere = core::icosphere(1.0, 4);
  sphere.compute_normals();
  // A scan 0.01 off the surface: accuracy 0.01 (points to surface); completeness is the
  // surface's distance to the nearest point, under the spacing of the points.
  const eval::DistanceReport r = eval::compare_geometry(sphere, points_on(sphere, 0.01), {.samples = 5000, .seed = 1});
  EXPECT_TRUE(r.other_points);
  EXPECT_FALSE(r.truth_points);
  EXPECT_NEAR(r.other_to_truth.mean, 0.01, 1e-3);
  EXPECT_NEAR(r.other_to_truth.max, 0.01, 1e-3);
  EXPECT_GT(r.truth_to_other.mean, 0.01);
  EXPECT_LT(r.truth_to_other.max, 0.1);
  // Two surfaces: exactly compare_meshes.
  const core::TriangleMesh moved = eval::transformed(sphere, core::Mat4(Eigen::Affine3d(Eigen::Translation3d(0.1, 0, 0)).matrix()));
  EXPECT_DOUBLE_EQ(eval::compare_geometry(sphere, moved, {.samples = 2000}).chamfer, eval::compare_meshes(sphere, moved, {.samples = 2000}).chamfer);
  EXPECT_THROW((void)eval::compare_geometry(sphere, core::TriangleMesh{}), InputError);
}

TEST(EvalScans, AlignmentUndoesARigidMove) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  const core::TriangleMesh truth = p.merged_mesh();
  Eigen::Affine3d t = Eigen::Translation3d(0.004, -0.003, 0.002) * Eigen::AngleAxisd(0.08, Vec3(0.3, 1, 0.2).normalized());
  const core::TriangleMesh other = eval::transformed(truth, t.matrix());
  const double before = eval::compare_geometry(truth, other, {.samples = 5000}).chamfer;
  const eval::Alignment a = eval::align_rigid(truth, other);
  const double after = eval::compare_geometry(truth, eval::transformed(other, a.transform), {.samples = 5000}).chamfer;
  EXPECT_GT(before, 2e-3);
  EXPECT_LT(after, 1e-5) << "before " << before;
  EXPECT_LT((a.transform * t.matrix() - core::Mat4::Identity()).norm(), 1e-3);
}

TEST(EvalScans, TraitsOfAFlowerAreItsOrgansMeasured) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 1);
  const std::vector<eval::OrganTraits> t = eval::organ_traits(p);
  ASSERT_EQ(t.size(), 32u);
  const auto count = [&](flower::OrganKind k) { return std::count_if(t.begin(), t.end(), [&](const auto& x) { return x.kind == k; }); };
  EXPECT_EQ(count(flower::OrganKind::Petal), 6);
  EXPECT_EQ(count(flower::OrganKind::Stamen), 16);
  for (const eval::OrganTraits& x : t) {
    EXPECT_GE(x.length_mm, x.width_mm) << x.name;
    EXPECT_GE(x.width_mm, x.depth_mm) << x.name;
    EXPECT_GT(x.area_mm2, 0.0) << x.name;
  }
  // The stem stands up; the petals of an open flower lean out from the axis; a petal's length
  // is of the order of petal.length x flower.scale (0.4 x 0.1 m).
  EXPECT_LT(t[0].inclination_deg, 15.0);
  for (const eval::OrganTraits& x : t)
    if (x.kind == flower::OrganKind::Petal) {
      EXPECT_GT(x.inclination_deg, 20.0) << x.name;
      EXPECT_NEAR(x.length_mm, 40.0, 15.0) << x.name;
    }
  const auto j = nlohmann::json::parse(eval::traits_json(t));
  EXPECT_EQ(j["counts"]["petal"], 6);
  const std::string csv = eval::traits_csv(t);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 33);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "organ,kind,length_mm,width_mm,depth_mm,area_mm2,inclination_deg,azimuth_deg");
}

TEST(EvalScans, TheCliScoresAScanAndRefusesAUnitMixUp) {
  test::ScratchDir dir;
  const std::string out = dir.file("scan");
  ASSERT_EQ(test::run_cli("synth scan --preset tulip --spacing 2 -o " + out).status, 0);
  // The scan's PLY is mm and the truth GLB metres: read as they are, refused by name.
  const test::CliRun bad = test::run_cli("eval " + out + "/truth.glb " + out + "/reference.ply");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("as between metres and millimetres"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("--other-unit"), std::string::npos) << bad.out;
  const test::CliRun ok = test::run_cli("eval " + out + "/truth.glb " + out + "/reference.ply --other-unit mm --samples 20000");
  ASSERT_EQ(ok.status, 0) << ok.out;
  const auto j = nlohmann::json::parse(ok.out.substr(ok.out.find('{')));
  EXPECT_EQ(j["other_is"], "points");
  EXPECT_LT(j["other_to_truth"]["mean"].get<double>(), 1e-3);  // the scan lies on the flower, within its noise
  const test::CliRun tr = test::run_cli("traits " + out + "/truth.glb -o " + dir.file("t.csv"));
  ASSERT_EQ(tr.status, 0) << tr.out;
  EXPECT_NE(tr.out.find("organs"), std::string::npos);
}
