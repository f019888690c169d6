// Simulated CT against its ground truth: label volumes against organ volumes, the CT's
// iso-surface against the source surface, petals pressed into contact, the user session.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/shapes.h"
#include "eval/distance.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/ct.h"

namespace anthesis::synth {
namespace {

using core::Vec3;
using flower::OrganKind;

flower::Organ organ(OrganKind kind, core::TriangleMesh mesh) {
  flower::Organ o;
  o.kind = kind;
  o.mesh = std::move(mesh);
  return o;
}

// A flat square sheet of side `side` (m) about `centre`, normal `n`, as a grid of triangles.
core::TriangleMesh sheet(double side, const Vec3& centre, const Vec3& n, int cells = 20) {
  const Vec3 u = n.unitOrthogonal(), v = n.normalized().cross(u);
  core::TriangleMesh m;
  for (int b = 0; b <= cells; ++b)
    for (int a = 0; a <= cells; ++a) m.add_vertex(centre + side * ((a / double(cells) - 0.5) * u + (b / double(cells) - 0.5) * v));
  for (int b = 0; b < cells; ++b)
    for (int a = 0; a < cells; ++a) {
      const int i = b * (cells + 1) + a;
      m.add_triangle(i, i + 1, i + cells + 2);
      m.add_triangle(i, i + cells + 2, i + cells + 1);
    }
  return m;
}

CtOptions quiet() {
  CtOptions o;
  o.noise = 0;
  o.psf_sigma = 0;
  o.head_only = false;
  return o;
}

TEST(SynthCt, LabelVoxelsMatchOrganVolumes) {
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.005, 5, Vec3(0, 0, 0))));
  // A tilted sheet, so its slab does not fall on whole voxel layers.
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.02, Vec3(0.0, 0.012, 0.0), Vec3(0.3, 1.0, 0.2))));
  const CtScan s = simulate_ct(p, quiet());
  ASSERT_EQ(s.organs.size(), 2u);
  const double voxel3 = std::pow(0.2, 3);
  for (const OrganTruth& t : s.organs) {
    EXPECT_NEAR(static_cast<double>(t.voxels) * voxel3, t.volume_mm3, 0.03 * t.volume_mm3) << t.name;
  }
  EXPECT_NEAR(s.organs[0].volume_mm3, 4.0 / 3.0 * core::kPi * 125.0, 0.01 * 4.0 / 3.0 * core::kPi * 125.0);
  // The slab of a sheet: area x thickness plus its half-round rim (pi/8 t^2 a mm of boundary).
  EXPECT_NEAR(s.organs[1].volume_mm3, 400.0 * 0.45 + core::kPi / 8 * 80 * 0.45 * 0.45, 0.5);
  // Labels and the scan share the grid; the sphere's centre is bright, the corner air.
  EXPECT_TRUE(s.labels.grid.same_as(s.ct.grid));
  const Vec3 c = s.ct.grid.index_of(Vec3::Zero());
  const auto ic = static_cast<int64_t>(std::lround(c.x())), jc = static_cast<int64_t>(std::lround(c.y())),
             kc = static_cast<int64_t>(std::lround(c.z()));
  EXPECT_EQ(s.labels.at(ic, jc, kc), 1);
  EXPECT_NEAR(s.ct.at(ic, jc, kc), 0.80 * 4095, 2);
  EXPECT_NEAR(s.ct.at(0, 0, 0), 0.05 * 4095, 1);
}

TEST(SynthCt, EveryOrganOfAFlowerIsLabelledNearItsVolume) {
  for (const char* preset : {"tulip", "default"}) {
    const flower::Plant p = procedural::generate_flower(procedural::preset_params(preset), 1);
    CtOptions o = quiet();
    o.head_only = true;
    const CtScan s = simulate_ct(p, o);
    const double voxel3 = std::pow(o.voxel, 3);
    int64_t labelled = 0;
    for (uint16_t l : s.labels.data) labelled += l ? 1 : 0;
    int64_t sum = 0;
    int checked = 0;
    for (const OrganTruth& t : s.organs) {
      sum += t.voxels;
      EXPECT_LE(t.voxels, t.filled) << t.name;
      if (t.kind == OrganKind::Stem || t.kind == OrganKind::Leaf) continue;
      // Every organ of the head fills its own volume (the union of its parts) within 3%.
      EXPECT_NEAR(static_cast<double>(t.filled) * voxel3, t.volume_mm3, 0.03 * t.volume_mm3) << preset << " " << t.name;
      // Petals keep their label nearly everywhere; a stamen's or pistil's base sunk into the
      // receptacle is labelled receptacle, which comes first in the plant.
      if (t.kind == OrganKind::Petal) {
        EXPECT_NEAR(static_cast<double>(t.voxels) * voxel3, t.volume_mm3, 0.03 * t.volume_mm3) << preset << " " << t.name;
      }
      ++checked;
    }
    EXPECT_EQ(sum, labelled);
    EXPECT_GT(checked, p.count(OrganKind::Petal));
  }
}

TEST(SynthCt, IsoSurfaceLiesWithinAVoxelOfTheSource) {
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.004, 5, Vec3(0, 0, 0))));
  CtOptions o;  // with the default blur and noise
  o.head_only = false;
  const CtScan s = simulate_ct(p, o);
  const double iso = 0.5 * (o.air + o.receptacle) * o.full_scale;
  const auto& g = s.ct.grid;
  double worst = 0, sum = 0;
  int n = 0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i + 1 < g.dims[0]; ++i) {
        const double a = s.ct.at(i, j, k), b = s.ct.at(i + 1, j, k);
        if ((a < iso) == (b < iso)) continue;
        const Vec3 q = g.point_of(Vec3(static_cast<double>(i) + (iso - a) / (b - a), static_cast<double>(j), static_cast<double>(k)));
        const double d = std::abs(q.norm() - 4.0);
        worst = std::max(worst, d);
        sum += d;
        ++n;
      }
  ASSERT_GT(n, 1000);
  EXPECT_LT(sum / n, 0.25 * o.voxel);
  EXPECT_LT(worst, o.voxel);
}

TEST(SynthCt, PetalsPressedIntoContactLeaveNoAirBetween) {
  // Two parallel petals 1 mm apart (mid-surface to mid-surface): 0.55 mm of air between their faces.
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.01, Vec3(0, 0, 0), Vec3(0, 1, 0))));
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.01, Vec3(0, 0.001, 0), Vec3(0, 1, 0))));
  auto air_between = [](const CtScan& s) {
    // Voxels on the line between the two sheets' centre vertices that no organ fills.
    int air = 0;
    const auto& g = s.labels.grid;
    const double y0 = s.truth.organs[0].mesh.positions[220].y() * 1000, y1 = s.truth.organs[1].mesh.positions[220].y() * 1000;
    for (int n = 0; n <= 20; ++n) {
      const Vec3 idx = g.index_of(Vec3(0.1, y0 + (y1 - y0) * n / 20.0, 0.1));
      air += s.labels.at(std::lround(idx.x()), std::lround(idx.y()), std::lround(idx.z())) == 0 ? 1 : 0;
    }
    return air;
  };
  CtOptions o = quiet();
  const CtScan apart = simulate_ct(p, o);
  EXPECT_GT(air_between(apart), 0);
  EXPECT_EQ(apart.pressed_vertices, 0);
  o.contact = true;
  const CtScan pressed = simulate_ct(p, o);
  EXPECT_EQ(air_between(pressed), 0);
  EXPECT_GT(pressed.pressed_vertices, 400);
  // The truth moved with the scan: the sheets' mid-surfaces are now one thickness apart.
  const double y0 = pressed.truth.organs[0].mesh.positions[220].y() * 1000, y1 = pressed.truth.organs[1].mesh.positions[220].y() * 1000;
  EXPECT_NEAR(y1 - y0, 0.9 * o.petal_thickness, 0.02);
  // Even with blur and noise the CT shows no dark gap there: the darkest voxel between the
  // centres is far above the air.
  o.noise = 0.015;
  o.psf_sigma = 0.5;
  const CtScan real = simulate_ct(p, o);
  double darkest = 1e9;
  const auto& g = real.ct.grid;
  for (double y = 0.1; y <= 0.9; y += 0.05) {
    const Vec3 idx = g.index_of(Vec3(0.1, y, 0.1));
    darkest = std::min(darkest, static_cast<double>(real.ct.at(std::lround(idx.x()), std::lround(idx.y()), std::lround(idx.z()))));
  }
  EXPECT_GT(darkest, (o.air + 0.5 * (o.petal_surface - o.air)) * o.full_scale);
}

TEST(SynthCt, SessionGivesShaftPointsBeamCurvesAndHeadSeedsOnTheOrgans) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 2);
  CtOptions o;
  o.noise = 0;
  const CtScan s = simulate_ct(p, o);
  const auto j = nlohmann::json::parse(s.session_json);
  EXPECT_EQ(j["units"], "mm");
  EXPECT_EQ(j["stamens"].size(), static_cast<size_t>(p.count(OrganKind::Stamen)));
  EXPECT_EQ(j["pistils"].size(), static_cast<size_t>(p.count(OrganKind::Pistil)));
  EXPECT_GE(j["stem"]["control_points"].size(), 2u);
  for (const auto& st : j["stamens"]) {
    EXPECT_EQ(st["control_points"].size(), 4u);
    EXPECT_EQ(st["head_seeds"].size(), 1u);
  }
  int petals = 0;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) petals += flower::is_sheet(p.organs[static_cast<size_t>(i)].kind) &&
                                                                          p.organs[static_cast<size_t>(i)].kind != OrganKind::Leaf;
  EXPECT_EQ(static_cast<int>(j["petals"].size()), petals);
  // Every clicked point lies on its petal (within a tenth of a voxel) and on its section.
  for (const auto& pe : j["petals"]) {
    int index = -1;
    for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
      if (p.organ_name(i) == pe["organ"].get<std::string>()) index = i;
    }
    ASSERT_GE(index, 0) << pe["organ"];
    core::TriangleMesh m = p.world_mesh(index);
    for (Vec3& v : m.positions) v *= 1000.0;
    const eval::SurfaceDistance dist(m);
    EXPECT_EQ(pe["beam_curves"].size(), 3u) << pe["organ"];
    for (const auto& c : pe["beam_curves"]) {
      EXPECT_EQ(c["points"].size(), 6u);
      for (const auto& q : c["points"]) {
        const Vec3 x(q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
        EXPECT_LT(dist.distance(x), 0.02);
        if (c["section"]["type"] == "ellipsoid") {
          const auto& ce = c["section"]["center"];
          const Vec3 centre(ce[0].get<double>(), ce[1].get<double>(), ce[2].get<double>());
          EXPECT_NEAR((x - centre).norm(), c["section"]["radii"][0].get<double>(), 1e-6);
        } else {
          const auto& pt = c["section"]["point"];
          const auto& nm = c["section"]["normal"];
          EXPECT_NEAR((x - Vec3(pt[0].get<double>(), pt[1].get<double>(), pt[2].get<double>())).dot(Vec3(nm[0].get<double>(), nm[1].get<double>(), nm[2].get<double>())), 0.0, 1e-6);
        }
      }
    }
  }
}

TEST(SynthCt, SameSeedSameScanAndBadOptionsAreNamed) {
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.003, 3)));
  CtOptions o;
  o.head_only = false;
  const CtScan a = simulate_ct(p, o), b = simulate_ct(p, o);
  EXPECT_TRUE(a.ct == b.ct);
  o.seed = 2;
  EXPECT_FALSE(simulate_ct(p, o).ct == a.ct);
  o.voxel = 0;
  try {
    simulate_ct(p, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ct.voxel"), std::string::npos) << e.what();
  }
  o.voxel = 0.01;
  o.max_dim = 100;
  try {
    simulate_ct(p, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_dim"), std::string::npos) << e.what();
  }
  EXPECT_THROW(simulate_ct(flower::Plant{}, CtOptions{}), InputError);
  o = CtOptions{};
  o.noise = std::nan("");
  EXPECT_THROW(simulate_ct(p, o), InputError);
}

}  // namespace
}  // namespace anthesis::synth
