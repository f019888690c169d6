#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "eval/topology.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "procedural/sheet.h"

using namespace anthesis;
using flower::OrganKind;

TEST(Sheet, OutlineRespectsLengthWidthAndSymmetry) {
  procedural::SheetParams p;
  p.length = 0.05;
  p.width = 0.02;
  core::Random rng(4);
  const auto o = procedural::sheet_outline(p, rng);
  double widest = 0.0;
  for (size_t i = 0; i < o.x.size(); ++i) {
    widest = std::max(widest, o.right[i] + o.left[i]);
    EXPECT_EQ(o.right[i], o.left[i]);
  }
  EXPECT_NEAR(widest, p.width, 0.15 * p.width);
  EXPECT_EQ(o.right.back(), 0.0);
  EXPECT_NEAR(o.x.back(), 0.05, 1e-15);
  p.symmetric = false;
  const auto a = procedural::sheet_outline(p, rng);
  double diff = 0.0;
  for (size_t i = 0; i < a.x.size(); ++i) diff = std::max(diff, std::abs(a.right[i] - a.left[i]));
  EXPECT_GT(diff, 1e-5);
}

TEST(Sheet, FlatSheetIsADiskFacingUpWithTheOutlineArea) {
  procedural::SheetParams p;
  p.cup = 0.0;
  p.curl = 0.0;
  p.rows = 60;
  p.columns = 12;
  core::Random rng(2);
  const auto outline = procedural::sheet_outline(p, rng);
  const auto s = procedural::build_sheet(outline, p, rng);
  const auto r = eval::analyze_topology(s.mesh);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.euler_characteristic, 1);
  EXPECT_TRUE(r.edge_manifold());
  EXPECT_TRUE(r.vertex_manifold());
  EXPECT_TRUE(r.oriented());
  EXPECT_EQ(r.degenerate_faces, 0);
  EXPECT_NEAR(s.mesh.area(), outline.area(), 0.01 * outline.area());
  for (int t = 0; t < s.mesh.triangle_count(); ++t) EXPECT_GT(s.mesh.triangle_normal(t).y(), 0.999);
  EXPECT_NEAR(s.vein.length(), p.length, 1e-9);
}

TEST(Sheet, CurlAndCupBendTheRightWay) {
  procedural::SheetParams p;
  p.cup = 0.0;
  p.curl = 1.0;
  core::Random rng(2);
  const auto outline = procedural::sheet_outline(p, rng);
  const auto up = procedural::build_sheet(outline, p, rng);
  EXPECT_GT(up.vein.points.back().y(), 0.2 * p.length);  // tip lifted toward the upper face
  EXPECT_NEAR(up.vein.length(), p.length, 1e-3 * p.length);  // bending keeps the length
  p.curl = -1.0;
  EXPECT_LT(procedural::build_sheet(outline, p, rng).vein.points.back().y(), -0.2 * p.length);
  p.curl = 0.0;
  p.cup = 0.5;
  const auto cup = procedural::build_sheet(outline, p, rng);
  double edge_y = -1;
  for (const auto& v : cup.mesh.positions)
    if (std::abs(v.z()) > 0.4 * p.width) edge_y = std::max(edge_y, v.y());
  EXPECT_GT(edge_y, 0.0);  // the edges rise for omega > 0
}

TEST(Sheet, ParametersOutOfRangeAreNamed) {
  procedural::SheetParams p;
  p.control_points = 11;
  core::Random rng(1);
  try {
    procedural::sheet_outline(p, rng);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("control_points = 11"), std::string::npos) << e.what();
  }
  p = {};
  p.width = std::nan("");
  EXPECT_THROW(procedural::sheet_outline(p, rng), InputError);
}

TEST(Flower, HasEveryOrganKindInTheTree) {
  const flower::Plant p = procedural::generate_flower();
  EXPECT_EQ(p.count(OrganKind::Stem), 1);
  EXPECT_EQ(p.count(OrganKind::Receptacle), 1);
  EXPECT_EQ(p.count(OrganKind::Petal), 6);
  EXPECT_EQ(p.count(OrganKind::Sepal), 5);
  EXPECT_EQ(p.count(OrganKind::Stamen), 14);
  EXPECT_EQ(p.count(OrganKind::Pistil), 1);
  EXPECT_EQ(p.count(OrganKind::Leaf), 2);
  EXPECT_NO_THROW(p.check());
  for (size_t i = 0; i < p.organs.size(); ++i) {
    const auto& o = p.organs[i];
    if (o.kind == OrganKind::Petal || o.kind == OrganKind::Sepal || o.kind == OrganKind::Stamen || o.kind == OrganKind::Pistil) {
      EXPECT_EQ(p.organs[o.parent].kind, OrganKind::Receptacle);
    }
    if (o.kind == OrganKind::Leaf || o.kind == OrganKind::Receptacle) {
      EXPECT_EQ(p.organs[o.parent].kind, OrganKind::Stem);
    }
    EXPECT_TRUE(o.skeleton.has_value() || o.kind == OrganKind::Receptacle) << p.organ_name(static_cast<int>(i));
  }
  const core::Bounds b = p.bounds();
  EXPECT_NEAR(b.max.y(), 0.16 + 0.03, 0.03);  // stem height plus the flower head
  EXPECT_GT(b.extent().x(), 0.05);            // an open flower several centimetres wide
}

TEST(Flower, OrganTopology) {
  for (uint64_t seed : {1u, 2u, 3u, 17u}) {
    const flower::Plant p = procedural::generate_flower({}, seed);
    for (size_t i = 0; i < p.organs.size(); ++i) {
      const auto& o = p.organs[i];
      const auto r = eval::analyze_topology(o.mesh, {.weld = true, .self_intersections = o.kind != OrganKind::Stamen});
      const std::string name = p.organ_name(static_cast<int>(i));
      EXPECT_TRUE(r.edge_manifold()) << name;
      EXPECT_TRUE(r.oriented()) << name;
      EXPECT_EQ(r.degenerate_faces, 0) << name;
      if (flower::is_sheet(o.kind)) {  // a petal is one disk-like sheet
        EXPECT_EQ(r.components, 1) << name;
        EXPECT_EQ(r.boundary_loops, 1) << name;
        EXPECT_EQ(r.euler_characteristic, 1) << name;
        EXPECT_EQ(r.self_intersections, 0) << name;
      } else {  // shafts and bodies are closed, outward
        EXPECT_TRUE(r.closed()) << name;
        EXPECT_GT(r.volume, 0.0) << name;
      }
      if (o.kind == OrganKind::Stem || o.kind == OrganKind::Receptacle) {
        EXPECT_TRUE(r.is_solid()) << name << r.to_text();
      }
    }
  }
}

TEST(Flower, SameSeedSameBytesOtherSeedOtherFlower) {
  const auto a = io::gltf_bytes(procedural::generate_flower({}, 7));
  const auto b = io::gltf_bytes(procedural::generate_flower({}, 7));
  const auto c = io::gltf_bytes(procedural::generate_flower({}, 8));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Flower, EveryPetalCountAndBadParameters) {
  for (int n = 5; n <= 12; ++n) {
    procedural::FlowerParams p;
    p.petal_count = n;
    EXPECT_EQ(procedural::generate_flower(p, 1).count(OrganKind::Petal), n);
  }
  procedural::FlowerParams p;
  p.petal_count = 13;
  try {
    procedural::generate_flower(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "flower.petal_count = 13.000000 is outside [5.000000, 12.000000]");
  }
  p = {};
  p.petal.length = -1;
  EXPECT_THROW(procedural::generate_flower(p), InputError);
}
