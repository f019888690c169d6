// The CT session refitted as it is edited (ct::SessionFitter, the studio's "fit as I click"):
// only what an edit changes is fitted again, and the flower is the one a fit from scratch gives.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/error.h"
#include "ct/reconstruct.h"

using namespace anthesis;
using namespace anthesis::ct;
using volume::Volume;

namespace {

/// 64^3 voxels of 0.2 mm: a stem standing on the volume's floor (index z is superior) into a
/// receptacle, a pistil up from it, and two curved petals about it, one to +x and one to -x
/// (arcs of radius 22 voxels about the z axis through (32, 32), 3 thick), at 200 on 20.
struct RefitScene {
  Volume<uint8_t> v;
  flower::CtSession session;
};

Vec3 to_mm(const Vec3& index) { return index * 0.2; }

flower::CtSheet arc_petal(double centre) {
  flower::CtSheet s;
  s.organ = "petal";
  for (const double y : {14.0, 26.0, 38.0}) {
    flower::CtBeamCurve b;
    b.section.point = to_mm(Vec3(0, 0, y));
    b.section.normal = Vec3::UnitZ();
    for (int k = 0; k < 5; ++k) {
      const double a = centre - 0.8 + 1.6 * k / 4.0;
      b.points.push_back(to_mm(Vec3(32 + 22 * std::cos(a), 32 + 22 * std::sin(a), y)));
    }
    s.beam_curves.push_back(b);
  }
  return s;
}

RefitScene refit_scene() {
  RefitScene s;
  const int64_t n = 64;
  s.v.grid.dims = {n, n, n};
  s.v.grid.spacing = Vec3::Constant(0.2);
  s.v.data.assign(static_cast<size_t>(n * n * n), 20);
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) {
        const double r = std::hypot(i - 32.0, j - 32.0), a = std::atan2(j - 32.0, i - 32.0);
        const bool stem = k <= 8 && r <= 4.5;
        const bool pistil = k <= 56 && r <= 2.5;
        const bool sheet = k >= 10 && k <= 54 && std::abs(r - 22) <= 1.5 && (std::abs(a) <= 1.0 || std::abs(a) >= M_PI - 1.0);
        if (stem || pistil || sheet) s.v.at(i, j, k) = 200;
      }
  s.session.voxel_mm = 0.2;
  s.session.threshold = 100;
  s.session.w_dist_mm = 1.0;  // simple metrics within 5 voxels of the receptacle
  s.session.frame.receptacle_top = to_mm(Vec3(32, 32, 9));
  s.session.frame.b1 = Vec3::UnitZ(), s.session.frame.b2 = Vec3::UnitX(), s.session.frame.b3 = Vec3::UnitZ().cross(Vec3::UnitX());
  s.session.stem.control_points = {to_mm(Vec3(32, 32, 1)), to_mm(Vec3(32, 32, 8))};
  flower::CtShaft p;
  p.organ = "pistil";
  p.control_points = {to_mm(Vec3(32, 32, 12)), to_mm(Vec3(32, 32, 32)), to_mm(Vec3(32, 32, 52))};
  s.session.pistils.push_back(p);
  s.session.petals.push_back(arc_petal(0.0));
  return s;
}

void expect_same_fit(const Reconstruction& a, const Reconstruction& b) {
  ASSERT_EQ(a.organs.size(), b.organs.size());
  for (size_t i = 0; i < a.organs.size(); ++i) {
    EXPECT_EQ(a.organs[i].name, b.organs[i].name);
    EXPECT_EQ(a.organs[i].mesh.positions, b.organs[i].mesh.positions) << a.organs[i].name;
    EXPECT_EQ(a.organs[i].mesh.triangles, b.organs[i].mesh.triangles) << a.organs[i].name;
    EXPECT_EQ(a.organs[i].mid_surface.positions, b.organs[i].mid_surface.positions) << a.organs[i].name;
    EXPECT_EQ(a.organs[i].voxels, b.organs[i].voxels) << a.organs[i].name;
  }
  EXPECT_EQ(a.labels.data, b.labels.data);
  EXPECT_EQ(a.notes, b.notes);
}

}  // namespace

TEST(CtRefit, AnEditIsFittedAloneAndTheFlowerIsTheOneFromScratch) {
  RefitScene s = refit_scene();
  PreprocessOptions po;
  po.input_threshold = s.session.threshold;
  const auto pre = std::make_shared<const Preprocessed>(preprocess(s.v, po));
  SessionFitter fitter(pre);
  RefitCounts c;
  const Reconstruction first = fitter.fit(s.session, &c);
  // The stem and receptacle, the pistil, the petal.
  ASSERT_EQ(first.organs.size(), 4u);
  EXPECT_EQ(first.organs[0].kind, flower::OrganKind::Stem);
  EXPECT_EQ(first.organs[1].kind, flower::OrganKind::Receptacle);
  EXPECT_EQ(c.fitted, 4);
  EXPECT_EQ(c.kept, 0);
  // The same session again: nothing fitted.
  expect_same_fit(fitter.fit(s.session, &c), first);
  EXPECT_EQ(c.fitted, 0);
  EXPECT_EQ(c.kept, 4);
  // A second petal clicked: it alone is fitted, and the flower is the one fitted from scratch.
  s.session.petals.push_back(arc_petal(M_PI));
  const Reconstruction second = fitter.fit(s.session, &c);
  EXPECT_EQ(c.fitted, 1);
  EXPECT_EQ(c.kept, 4);
  ASSERT_EQ(second.organs.size(), 5u);
  expect_same_fit(second, reconstruct(*pre, s.session));
  EXPECT_GT(second.organs[4].voxels, 100);
#if !defined(ANTHESIS_SANITIZED)  // under the sanitizers (a fit 40 times slower), the edits above and below
  // The first petal's top beam moved a voxel: that petal and the one after it are fitted again.
  for (Vec3& p : s.session.petals[0].beam_curves[2].points) p.z() += 0.2;
  s.session.petals[0].beam_curves[2].section.point.z() += 0.2;
  expect_same_fit(fitter.fit(s.session, &c), reconstruct(*pre, s.session));
  EXPECT_EQ(c.fitted, 2);
  EXPECT_EQ(c.kept, 3);
  // The pistil edited: everything is fitted again (the shafts are one stage with the stem).
  s.session.pistils[0].control_points[1].x() += 0.2;
  expect_same_fit(fitter.fit(s.session, &c), reconstruct(*pre, s.session));
  EXPECT_EQ(c.fitted, 5);
  EXPECT_EQ(c.kept, 0);
  // The frame turned: the petals (whose sections it orders) are fitted again.
  s.session.frame.b2 = Vec3(1, 1, 0).normalized();
  s.session.frame.b3 = s.session.frame.b1.cross(s.session.frame.b2);
  expect_same_fit(fitter.fit(s.session, &c), reconstruct(*pre, s.session));
  EXPECT_EQ(c.fitted, 2);
  EXPECT_EQ(c.kept, 3);
#endif
  // The last petal taken away: nothing is fitted, and it is gone.
  s.session.petals.pop_back();
  const Reconstruction fewer = fitter.fit(s.session, &c);
  EXPECT_EQ(fewer.organs.size(), 4u);
  EXPECT_EQ(c.fitted, 0);
  expect_same_fit(fewer, reconstruct(*pre, s.session));
  // A session that cannot be fitted throws and names its field; what was kept is forgotten, so
  // the next fit starts from scratch.
  flower::CtSession bad = s.session;
  bad.petals[0].beam_curves[0].points[0] = Vec3(1e4, 0, 0);
  try {
    (void)fitter.fit(bad);
    ADD_FAILURE() << "a point outside the volume was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("petals[0].beam_curves[0].points[0]"), std::string::npos) << e.what();
  }
  (void)fitter.fit(s.session, &c);
  EXPECT_EQ(c.fitted, 4);
  EXPECT_THROW(SessionFitter(nullptr), InputError);
}
