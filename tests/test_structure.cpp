// src/structure: inflorescence and floral diagrams, their edits, stroke-built components,
// mapping onto diagrams, sketch documents.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/topology.h"
#include "structure/document.h"
#include "structure/edits.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"
#include "structure/mapping.h"
#include "structure/sketch.h"

using namespace anthesis;
using namespace anthesis::structure;
using core::Vec2;
using core::Vec3;
using flower::OrganKind;

namespace {

Vec3 apply(const core::Mat4& m, const Vec3& p) { return m.block<3, 3>(0, 0) * p + m.block<3, 1>(0, 3); }

void expect_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

core::TopologyReport topo(const core::TriangleMesh& m) { return core::analyze_topology(m); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Inflorescence diagrams

TEST(Inflorescence, RacemeLayoutFollowsFig3Parameters) {
  InflorescenceDiagram d;  // raceme defaults
  const InflorescenceParams& p = d.params;
  const InflorescenceLayout l = layout(d);
  ASSERT_EQ(l.axes.size(), 1u + p.degree);
  ASSERT_EQ(l.flowers.size(), static_cast<size_t>(p.degree));
  EXPECT_NEAR(l.axes[0].length(), p.stem_height, 1e-12);
  for (int i = 0; i < p.degree; ++i) {
    const DiagramAxis& b = l.axes[static_cast<size_t>(1 + i)];
    EXPECT_NEAR(b.start.y(), p.base_length + i * p.internode, 1e-12) << "branch root " << i;
    EXPECT_NEAR(b.length(), p.branch_length * std::pow(p.length_ratio, i), 1e-12);
    EXPECT_NEAR(std::acos(b.direction().dot(Vec3::UnitY())), core::deg_to_rad(p.down_angle), 1e-9);
    EXPECT_NEAR(l.flowers[static_cast<size_t>(i)].size, p.flower_size * std::pow(p.size_ratio, i), 1e-12);
    if (i > 0) {  // successive branches turn by alpha_r about the stem
      const Vec3 a = l.axes[static_cast<size_t>(i)].direction(), c = b.direction();
      const double turn = std::atan2(a.x() * c.z() - a.z() * c.x(), a.x() * c.x() + a.z() * c.z());
      EXPECT_NEAR(std::remainder(-turn - core::deg_to_rad(p.rotation_angle), 2 * core::kPi), 0.0, 1e-9);
    }
  }
}

TEST(Inflorescence, EveryNamedTypeBuildsWithFlowersOnAxisTips) {
  for (const std::string& name : inflorescence_names()) {
    const InflorescenceDiagram d = named_inflorescence(name);
    const InflorescenceLayout l = layout(d);
    EXPECT_GE(l.flowers.size(), 3u) << name;
    for (const DiagramFlower& f : l.flowers) {
      EXPECT_LT((f.base - l.axes[static_cast<size_t>(f.axis)].end).norm(), 1e-12) << name << " " << f.id;
      EXPECT_GT(f.size, 0) << name;
      EXPECT_NEAR(f.direction.norm(), 1.0, 1e-12);
    }
    for (const DiagramAxis& a : l.axes)
      if (a.parent >= 0) {  // a branch starts on its parent axis
        const DiagramAxis& p = l.axes[static_cast<size_t>(a.parent)];
        const Vec3 d0 = a.start - p.start, u = p.direction();
        EXPECT_LT((d0 - d0.dot(u) * u).norm(), 1e-9) << name << " " << a.id;
        EXPECT_LE(d0.dot(u), p.length() + 1e-9) << name << " " << a.id;
      }
  }
  EXPECT_EQ(layout(named_inflorescence("dichasium")).flowers.size(), 15u);  // 1 + 2 + 4 + 8
  EXPECT_EQ(layout(named_inflorescence("drepanium")).flowers.size(), 7u);
  EXPECT_EQ(layout(named_inflorescence("compound-umbel")).flowers.size(), 80u);
  EXPECT_EQ(layout(named_inflorescence("panicle")).flowers.size(), 20u);
  // A corymb's flowers reach one height.
  const InflorescenceLayout c = layout(named_inflorescence("corymb"));
  for (const DiagramFlower& f : c.flowers) EXPECT_NEAR(f.base.y(), c.flowers.back().base.y(), 1e-9);
  // An umbel's branches all start at the stem's top.
  const InflorescenceLayout u = layout(named_inflorescence("umbel"));
  for (size_t i = 1; i < u.axes.size(); ++i) EXPECT_LT((u.axes[i].start - u.axes[0].end).norm(), 1e-12);
}

TEST(Inflorescence, EachNamedTypeIsNamedBackAndEditsChangeTheName) {
  for (const std::string& name : inflorescence_names()) EXPECT_EQ(derived_type_name(named_inflorescence(name)), name);
  // The gestures an editor makes: a raceme's branches shortened to nothing is a spike; lower
  // branches lengthened until the flowers level off is a corymb; racemes engrafted make a
  // compound raceme, umbels a raceme of umbels.
  const InflorescenceDiagram raceme = named_inflorescence("raceme");
  EXPECT_EQ(derived_type_name(apply_edit(raceme, "Lb=0")), "spike");
  InflorescenceDiagram level = raceme;
  const double top = level.params.stem_height;
  for (int i = 0; i < level.params.degree; ++i) {
    const double root = level.params.base_length + i * level.params.internode;
    level = apply_edit(level, "Lb@" + std::to_string(i) + "=" + std::to_string((top - root) / std::cos(core::deg_to_rad(level.params.down_angle))));
  }
  EXPECT_EQ(derived_type_name(level), "corymb");
  InflorescenceDiagram grafted = raceme;
  for (int i = 0; i < grafted.params.degree; ++i) grafted = apply_edit(grafted, "engraft@" + std::to_string(i) + "=umbel");
  EXPECT_EQ(derived_type_name(grafted), "raceme-of-umbels");
  grafted.grafts.back().diagram = named_inflorescence("dichasium");
  EXPECT_EQ(derived_type_name(grafted), "raceme of mixed inflorescences");
  EXPECT_EQ(derived_type_name(apply_edit(named_inflorescence("drepanium"), "ar=180")), "cincinnus");
}

TEST(Inflorescence, RandomValidParametersBuild) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < 200; ++k) {
    InflorescenceDiagram d;
    d.type = static_cast<InflorescenceType>(k % 4);
    InflorescenceParams& p = d.params;
    p.degree = 1 + static_cast<int>(U(rng) * (is_cyme(d.type) ? 5 : 15));
    p.stem_height = 0.05 + U(rng) * 0.5;
    p.base_length = p.stem_height * (0.01 + 0.5 * U(rng));
    p.internode = (p.stem_height - p.base_length) / std::max(1, p.degree - 1) * (0.05 + 0.95 * U(rng));
    p.branch_length = U(rng) * 0.2;
    p.down_angle = U(rng) * 180;
    p.rotation_angle = -360 + 720 * U(rng);
    p.flower_size = 0.002 + U(rng) * 0.03;
    p.length_ratio = 0.5 + U(rng);
    p.size_ratio = 0.5 + U(rng);
    d.terminal_flower = U(rng) < 0.5;
    const InflorescenceLayout l = layout(d);
    const int branches = branch_count(d);
    EXPECT_EQ(static_cast<int>(l.axes.size()), 1 + branches);
    EXPECT_EQ(static_cast<int>(l.flowers.size()), branches + (is_cyme(d.type) || d.terminal_flower ? 1 : 0));
    for (const DiagramAxis& a : l.axes) EXPECT_TRUE(a.start.allFinite() && a.end.allFinite());
  }
}

TEST(Inflorescence, ConstraintsAreRefusedByName) {
  InflorescenceDiagram d;
  expect_error([&] { set_parameter(d, {}, "Hb", 0.0); }, "Hb (base length)");
  expect_error([&] { set_parameter(d, {}, "Hd", -0.01); }, "Hd (internode length)");
  expect_error([&] { set_parameter(d, {}, "Hs", 0.2); }, "within the stem height");    // 0.1 + 6 * 0.03 > 0.2
  expect_error([&] { set_parameter(d, {}, "N", 9); }, "within the stem height");       // 0.1 + 8 * 0.03 > 0.3
  expect_error([&] { set_parameter(d, {}, "Hd", 0.04); }, "within the stem height");
  expect_error([&] { set_parameter(d, {}, "Hb", 0.15); }, "within the stem height");
  expect_error([&] { set_parameter(d, {}, "av", 190); }, "av (down angle)");
  expect_error([&] { set_parameter(d, {}, "Rb", std::nan("")); }, "not finite");
  expect_error([&] { set_parameter(d, {}, "Hx", 1); }, "did you mean 'Hs'");
  expect_error([&] { set_parameter(d, {"", 3}, "Hs", 1); }, "not to one branch");
  expect_error([&] { set_parameter(d, {"", 30}, "Lb", 0.1); }, "does not exist");
  expect_error([&] { move_stem_bottom(d, 0.1); }, "Hb (base length)");  // Hb reaches 0
  expect_error([&] { move_stem_bottom(d, 0.3); }, "Hs (stem height)");
  // The input is left as it was, and a valid edit goes through.
  EXPECT_DOUBLE_EQ(d.params.base_length, 0.1);
  const InflorescenceDiagram e = set_parameter(d, {}, "Hs", 0.5);
  EXPECT_DOUBLE_EQ(e.params.stem_height, 0.5);
  // Gesture A: the stem's bottom moves, every branch and the stem's top stay put.
  for (const char* type : {"raceme", "umbel", "dichasium"}) {
    const InflorescenceDiagram x = named_inflorescence(type);
    for (double dy : {0.02, -0.05}) {
      const InflorescenceDiagram m = move_stem_bottom(x, dy);
      const InflorescenceLayout a = layout(x), b = layout(m);
      EXPECT_NEAR(b.axes[0].start.y(), a.axes[0].start.y() + dy, 1e-12) << type;
      EXPECT_NEAR((b.axes[0].end - a.axes[0].end).norm(), 0.0, 1e-12) << type;
      for (size_t i = 0; i < a.flowers.size(); ++i) EXPECT_LT((a.flowers[i].base - b.flowers[i].base).norm(), 1e-12) << type;
    }
  }
}

TEST(Inflorescence, EngraftingKeepsTheChildUpToASimilarity) {
  const InflorescenceDiagram parent = named_inflorescence("raceme");
  InflorescenceDiagram child = named_inflorescence("umbel");
  child.params.root = Vec3(0.3, -0.1, 0.2);  // the child's own placement does not matter
  const int branch = 2;
  const InflorescenceDiagram g = engraft(parent, "", branch, child);
  const core::Mat4 m = graft_transform(parent, branch, child);
  const double s = std::cbrt(m.block<3, 3>(0, 0).determinant());
  const core::Mat3 r = m.block<3, 3>(0, 0) / s;
  EXPECT_LT((r.transpose() * r - core::Mat3::Identity()).norm(), 1e-12);  // a rotation times a scale
  const InflorescenceLayout lc = layout(child), lg = layout(g), lp = layout(parent);
  const std::string prefix = "b" + std::to_string(branch);
  int matched = 0;
  for (const DiagramAxis& a : lc.axes) {
    const std::string id = a.id == "stem" ? prefix : prefix + "/" + a.id;
    const int k = lg.find_axis(id);
    ASSERT_GE(k, 0) << id;
    EXPECT_LT((apply(m, a.start) - lg.axes[static_cast<size_t>(k)].start).norm(), 1e-12) << id;
    EXPECT_LT((apply(m, a.end) - lg.axes[static_cast<size_t>(k)].end).norm(), 1e-12) << id;
    ++matched;
  }
  EXPECT_EQ(matched, static_cast<int>(lc.axes.size()));
  // The child's stem took the branch's place: same root, direction and length.
  const DiagramAxis& b = lp.axes[static_cast<size_t>(lp.find_axis(prefix))];
  const DiagramAxis& gs = lg.axes[static_cast<size_t>(lg.find_axis(prefix))];
  EXPECT_LT((b.start - gs.start).norm(), 1e-12);
  EXPECT_LT((b.end - gs.end).norm(), 1e-12);
  EXPECT_NEAR(s, b.length() / child.params.stem_height, 1e-12);
  // Flowers: the parent loses branch 2's flower and gains the umbel's.
  EXPECT_EQ(lg.flowers.size(), lp.flowers.size() - 1 + lc.flowers.size());
  for (const DiagramFlower& f : lc.flowers) {
    bool found = false;
    for (const DiagramFlower& h : lg.flowers)
      if (h.id == prefix + "/" + f.id) {
        found = true;
        EXPECT_NEAR(h.size, f.size * s, 1e-12);
      }
    EXPECT_TRUE(found) << f.id;
  }
  expect_error([&] { engraft(g, "", branch, child); }, "already carries");
  expect_error([&] { engraft(parent, "", 99, child); }, "has 7 branches");
  // Engrafting into a sub-level: a compound of three levels.
  const InflorescenceDiagram g2 = engraft(g, "b2", 1, named_inflorescence("dichasium"));
  EXPECT_GE(layout(g2).find_axis("b2/b1/b0"), 0);
}

TEST(Inflorescence, EditScopesWholeLevelAndComponent) {
  const InflorescenceDiagram d = named_inflorescence("compound-raceme");
  // Whole: every level takes the value.
  const InflorescenceDiagram w = set_parameter(d, {}, "av", 30);
  EXPECT_DOUBLE_EQ(w.params.down_angle, 30);
  for (const Graft& g : w.grafts) EXPECT_DOUBLE_EQ(g.diagram.params.down_angle, 30);
  // Sub-level: only the diagram on branch 1.
  const InflorescenceDiagram s = set_parameter(d, {"b1", -1}, "av", 20);
  EXPECT_DOUBLE_EQ(diagram_at(s, "b1").params.down_angle, 20);
  EXPECT_DOUBLE_EQ(diagram_at(s, "b0").params.down_angle, diagram_at(d, "b0").params.down_angle);
  EXPECT_DOUBLE_EQ(s.params.down_angle, d.params.down_angle);
  // Component: one branch's flower size.
  const InflorescenceDiagram c = set_parameter(named_inflorescence("raceme"), {"", 3}, "Rb", 0.05);
  const InflorescenceLayout lc = layout(c);
  EXPECT_DOUBLE_EQ(lc.flowers[3].size, 0.05);
  EXPECT_DOUBLE_EQ(lc.flowers[2].size, layout(named_inflorescence("raceme")).flowers[2].size);
  // Gesture F: the dragged flower lands on the point.
  const Vec3 target(0.08, 0.22, 0.03);
  const InflorescenceDiagram f = drag_flower(named_inflorescence("raceme"), "", 4, target);
  EXPECT_NEAR(std::acos(layout(f).axes[5].direction().dot(Vec3::UnitY())),
              std::acos((target - layout(f).axes[5].start).normalized().dot(Vec3::UnitY())), 1e-9);
  EXPECT_NEAR(layout(f).axes[5].length(), (target - layout(f).axes[5].start).norm(), 1e-12);
  EXPECT_LT((layout(f).flowers[4].base - target).norm(), 1e-12);  // it lands on the point
  // Dragging for the whole level sets Lb and av: the other branches follow the new angle.
  const InflorescenceDiagram fa = drag_flower(named_inflorescence("raceme"), "", 4, target, true);
  EXPECT_TRUE(fa.edits.empty());
  const double av = core::rad_to_deg(std::acos((target - layout(f).axes[5].start).normalized().dot(Vec3::UnitY())));
  EXPECT_NEAR(fa.params.down_angle, av, 1e-9);
  EXPECT_NEAR(layout(fa).axes[5].length(), (target - layout(f).axes[5].start).norm(), 1e-12);
  // The edit strings of the CLI reach the same operations.
  EXPECT_DOUBLE_EQ(apply_edit(d, "b1:av=20").grafts[1].diagram.params.down_angle, 20);
  EXPECT_DOUBLE_EQ(apply_edit(named_inflorescence("raceme"), "Rb@3=0.05").edits[0].second.flower_size.value(), 0.05);
  EXPECT_NEAR(apply_edit(named_inflorescence("raceme"), "translate=1,2,3").params.root.y(), 2.0, 1e-12);
  EXPECT_EQ(apply_edit(named_inflorescence("raceme"), "engraft@0=umbel").grafts.size(), 1u);
  expect_error([&] { apply_edit(d, "b9:av=20"); }, "no diagram is engrafted on branch b9");
  expect_error([&] { apply_edit(d, "Hs"); }, "expected NAME=VALUE");
  expect_error([&] { apply_edit(d, "Hs=abc"); }, "not a number");
}

TEST(Inflorescence, JsonRoundTripAndErrors) {
  const InflorescenceDiagram d = apply_edit(named_inflorescence("panicle"), "Lb@1=0.07");
  const InflorescenceDiagram e = inflorescence_from_json(inflorescence_to_json(d));
  EXPECT_EQ(inflorescence_to_json(d), inflorescence_to_json(e));
  const InflorescenceLayout a = layout(d), b = layout(e);
  ASSERT_EQ(a.axes.size(), b.axes.size());
  for (size_t i = 0; i < a.axes.size(); ++i) EXPECT_LT((a.axes[i].end - b.axes[i].end).norm(), 1e-12);
  expect_error([] { inflorescence_from_json(R"({"type": "raceme", "Hss": 1})"); }, "unknown key 'Hss'");
  expect_error([] { inflorescence_from_json(R"({"edits": [{"branch": 4294967299, "Lb": 0.1}]})"); }, "is outside [0, 1000000]");
  expect_error([] { inflorescence_from_json(R"({"edits": [{"branch": 1, "Lb": 0.1}, {"branch": 1, "av": 3}]})"); }, "two edits");
  expect_error([] { apply_edit(apply_edit(named_inflorescence("raceme"), "engraft@3=umbel"), "Lb@3=0"); }, "branch of length 0");
  expect_error([] { apply_edit(named_inflorescence("raceme"), "Lb@1e10=0.1"); }, "is not an index");
  expect_error([] { inflorescence_from_json(R"({"type": "spiral"})"); }, "is not raceme");
  expect_error([] { inflorescence_from_json(R"({"Hb": 0.2, "Hd": 0.05, "N": 5})"); }, "within the stem height");
  EXPECT_THROW(inflorescence_from_json("{"), FormatError);
  EXPECT_EQ(inflorescence_from_json(R"({"preset": "spike", "N": 4})").params.degree, 4);
}

// ---------------------------------------------------------------------------------------------
// Floral diagram

TEST(FloralDiagram, SitesFollowTheTwelveParameters) {
  FloralDiagram d;
  d.pistil_center = Vec2(0.001, -0.002);
  const std::vector<FloralSite> s = layout(d);
  ASSERT_EQ(s.size(), 6u + 6u + 1u);
  const Whorl& pw = d.whorls[0];
  for (int i = 0; i < 6; ++i) {
    const FloralSite& f = s[static_cast<size_t>(i)];
    EXPECT_EQ(f.kind, OrganKind::Petal);
    const Vec3 r = f.base - Vec3(0.001, 0, -0.002);
    EXPECT_NEAR(r.norm(), pw.distance, 1e-12);
    // Right-handed about +Y (as the inflorescence's azimuths): X turns toward -Z.
    EXPECT_NEAR(std::atan2(-r.z(), r.x()), std::remainder(core::deg_to_rad(pw.rotation + 60.0 * i), 2 * core::kPi), 1e-9);
    EXPECT_NEAR(std::asin(-f.direction.y()), core::deg_to_rad(pw.down_angle), 1e-9);
    EXPECT_NEAR(f.direction.dot(f.normal), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(f.size, pw.size);
  }
  EXPECT_EQ(s.back().kind, OrganKind::Pistil);
  EXPECT_DOUBLE_EQ(s.back().size, d.pistil_size);
  // Gestures.
  const FloralDiagram e = apply_edit(d, "petal.count=5");
  EXPECT_EQ(layout(e).size(), 5u + 6u + 1u);
  const FloralDiagram f = apply_edit(d, "stamen[2].rotation=100");
  EXPECT_NEAR(std::atan2(-(layout(f)[8].base.z() + 0.002), layout(f)[8].base.x() - 0.001), core::deg_to_rad(100), 1e-9);
  EXPECT_NEAR(layout(apply_edit(d, "center=0.01,0"))[0].base.x(), 0.011 + pw.distance, 1e-12);
  EXPECT_DOUBLE_EQ(apply_edit(d, "pistil.size=0.02").pistil_size, 0.02);
  EXPECT_DOUBLE_EQ(apply_edit(d, "ring1.down_angle=-10").whorls[1].down_angle, -10);
  expect_error([&] { apply_edit(d, "petal.count=0"); }, "whorls[0].count");
  expect_error([&] { apply_edit(d, "petal.down_angle=100"); }, "down_angle");
  expect_error([&] { apply_edit(d, "sepal.size=0.1"); }, "no such sepal ring");
  expect_error([&] { apply_edit(d, "petal[9].size=0.1"); }, "has 6 elements");
  expect_error([&] { apply_edit(d, "petal.width=0.1"); }, "not a ring parameter");
  const FloralDiagram g = floral_from_json(floral_to_json(f));
  EXPECT_EQ(floral_to_json(g), floral_to_json(f));
  expect_error([] { floral_from_json(R"({"whorls": [{"kind": "leaf"}]})"); }, "is not petal, sepal or stamen");
}

// ---------------------------------------------------------------------------------------------
// Stroke-built components

TEST(Sketch, TeddyInflationIsAClosedRoundSolid) {
  // A circle of radius 10: Teddy's round sections make a sphere-like solid of height ~ radius.
  std::vector<Vec2> circle;
  for (int i = 0; i < 64; ++i) circle.push_back(10.0 * Vec2(std::cos(2 * core::kPi * i / 64), std::sin(2 * core::kPi * i / 64)));
  const core::TriangleMesh m = inflate_outline(circle, 1.0, 48);
  const core::TopologyReport t = topo(m);
  EXPECT_TRUE(t.is_solid()) << t.to_text();
  EXPECT_EQ(t.components, 1);
  double zmax = 0;
  for (const Vec3& p : m.positions) zmax = std::max(zmax, p.z());
  EXPECT_NEAR(zmax, 10.0, 1.0);
  EXPECT_NEAR(m.volume(), 4.0 / 3.0 * core::kPi * 1000.0, 0.08 * 4.0 / 3.0 * core::kPi * 1000.0);  // a sphere's
  // An elongated ellipse keeps round sections: height ~ its half-width, not its half-length.
  std::vector<Vec2> ellipse;
  for (int i = 0; i < 64; ++i) ellipse.push_back(Vec2(12.0 * std::cos(2 * core::kPi * i / 64), 3.0 * std::sin(2 * core::kPi * i / 64)));
  const core::TriangleMesh e = inflate_outline(ellipse, 1.0, 64);
  EXPECT_TRUE(topo(e).is_solid()) << topo(e).to_text();
  zmax = 0;
  for (const Vec3& p : e.positions) zmax = std::max(zmax, p.z());
  EXPECT_NEAR(zmax, 3.0, 0.5);
  // A crossing outline is refused.
  expect_error([] { inflate_outline({{0, 0}, {1, 1}, {1, 0}, {0, 1}}); }, "crosses itself");
}

TEST(Sketch, ExampleComponentsAreCleanAndCanonical) {
  const SketchDocument doc = example_sketch("lily");
  for (const ComponentSketch& s : doc.components) {
    const Component c = build_component(s);
    SCOPED_TRACE(c.name);
    EXPECT_GT(c.length, 0);
    const core::TopologyReport t = topo(c.mesh);
    EXPECT_EQ(t.degenerate_faces, 0) << t.to_text();
    EXPECT_TRUE(t.edge_manifold() && t.vertex_manifold() && t.oriented()) << t.to_text();
    if (flower::is_sheet(c.kind)) {
      EXPECT_EQ(t.boundary_loops, 1) << t.to_text();  // one disc-like sheet
      EXPECT_EQ(t.components, 1);
      EXPECT_EQ(t.euler_characteristic, 1);
      // The vein (u = 0.5) runs from the base at the origin to the tip on +X.
      EXPECT_LT(c.skeleton.points.front().norm(), 1e-9);
      EXPECT_NEAR(c.skeleton.points.back().x(), c.length, 1e-9);
      EXPECT_NEAR(c.skeleton.points.back().y(), 0.0, 1e-9);
    } else {
      EXPECT_TRUE(t.closed()) << t.to_text();
      if (c.kind != OrganKind::Stamen) {
        EXPECT_TRUE(t.is_solid()) << t.to_text();
      }
      EXPECT_LT(c.skeleton.points.front().norm(), 1e-9);
      EXPECT_NEAR(c.skeleton.points.back().x(), 0.0, 0.2 * c.length);
    }
    if (c.kind == OrganKind::Stamen) {  // filament and anther: two closed pieces that overlap
      const auto pieces = core::split_components(c.mesh);
      ASSERT_EQ(pieces.size(), 2u);
      for (const auto& p : pieces) EXPECT_TRUE(topo(p).is_solid()) << topo(p).to_text();
    }
  }
}

TEST(Sketch, StrokeErrorsNameTheComponent) {
  ComponentSketch s;
  s.kind = OrganKind::Petal;
  s.name = "p";
  s.strokes.push_back({{{0, 0}, {0, 10}}, {}});
  expect_error([&] { build_component(s); }, "petal 'p': needs 2 strokes");
  s.strokes.push_back({{{0, 0}, {0, 10}}, {}});
  expect_error([&] { build_component(s); }, "no width");
  s.kind = OrganKind::Stem;
  s.strokes = {{{{1, 1}, {1, 1}}, {}}};
  expect_error([&] { build_component(s); }, "at least 2 distinct points");
  s.strokes = {{{{0, 0}, {std::nan(""), 1}}, {}}};
  expect_error([&] { build_component(s); }, "not finite");
  s.kind = OrganKind::Leaf;
  s.strokes = {{{{0, 0}, {0, 1}}, {}}};
  expect_error([&] { build_component(s); }, "strokes build");
}

// ---------------------------------------------------------------------------------------------
// Mapping and documents

TEST(Mapping, ComponentsGoOnlyWhereTheirKindBelongs) {
  const SketchDocument doc = example_sketch("lily");
  ComponentSet set;
  for (const ComponentSketch& s : doc.components) set.components.push_back(build_component(s));
  const Component& stem = *set.find(OrganKind::Stem);
  const Component& petal = *set.find(OrganKind::Petal);
  FloralSite site = layout(doc.floral).front();
  expect_error([&] { map_onto_site(stem, site); }, "a stem component cannot go onto a petal site");
  DiagramAxis axis{"b0", -1, Vec3(0, 0, 0), Vec3(0, 0.1, 0), Vec3::UnitX(), 0, false};
  expect_error([&] { map_onto_axis(petal, axis); }, "a petal component cannot go onto a stem");
  // The petal's vein lands on the site: base at the site, tip at base + size * direction.
  const core::Transform t = map_onto_site(petal, site);
  EXPECT_LT((t.apply_point(Vec3::Zero()) - site.base).norm(), 1e-12);
  EXPECT_LT((t.apply_point(Vec3(petal.length, 0, 0)) - (site.base + site.size * site.direction)).norm(), 1e-12);
  EXPECT_LT((t.apply_vector(Vec3::UnitY()).normalized() - site.normal).norm(), 1e-12);
  // A stem's chord lands on the axis.
  const core::Transform ta = map_onto_axis(stem, axis);
  EXPECT_LT((ta.apply_point(stem.skeleton.points.back()) - axis.end).norm(), 1e-9);
}

TEST(Mapping, SketchedFlowerAndInflorescenceArePlants) {
  const flower::Plant lily = build_plant(example_sketch("lily"));
  EXPECT_NO_THROW(lily.check());
  EXPECT_EQ(lily.count(OrganKind::Petal), 6);
  EXPECT_EQ(lily.count(OrganKind::Stamen), 6);
  EXPECT_EQ(lily.count(OrganKind::Pistil), 1);
  EXPECT_EQ(lily.count(OrganKind::Receptacle), 1);
  EXPECT_EQ(lily.count(OrganKind::Stem), 1);
  EXPECT_EQ(lily.inflorescence.flowers.size(), 1u);
  // Petals keep the sizes of the floral diagram: tip distance from base = ring size.
  const SketchDocument doc = example_sketch("lily");
  for (int i = 0; i < static_cast<int>(lily.organs.size()); ++i) {
    const flower::Organ& o = lily.organs[static_cast<size_t>(i)];
    if (o.kind != OrganKind::Petal) continue;
    const core::Mat4 w = lily.world_matrix(i);
    const double len = (apply(w, o.skeleton->points.back()) - apply(w, o.skeleton->points.front())).norm();
    const int whorl = static_cast<int>(std::get<double>(o.attributes.at("whorl")));
    EXPECT_NEAR(len, doc.floral.whorls[static_cast<size_t>(whorl)].size, 1e-9);
  }
  // A 20-flower panicle: every flower's receptacle sits on the tip of its axis, scaled to Rb.
  const SketchDocument pd = example_sketch("lily-panicle");
  const flower::Plant pan = build_plant(pd);
  const InflorescenceLayout l = layout(*pd.inflorescence);
  ASSERT_EQ(pan.inflorescence.flowers.size(), 20u);
  for (size_t k = 0; k < l.flowers.size(); ++k) {
    const int root = pan.inflorescence.flowers[k].root;
    EXPECT_EQ(pan.organs[static_cast<size_t>(root)].kind, OrganKind::Receptacle);
    EXPECT_LT((apply(pan.world_matrix(root), Vec3::Zero()) - l.flowers[k].base).norm(), 0.06 * l.flowers[k].size + 1e-9);
    double r = 0;  // the flower's radius about its axis
    const core::Vec3 c = l.flowers[k].base, ax = l.flowers[k].direction;
    for (int i = 0; i < static_cast<int>(pan.organs.size()); ++i)
      if (std::get<std::string>(pan.organs[static_cast<size_t>(i)].attributes.at(
              pan.organs[static_cast<size_t>(i)].attributes.count("flower") ? "flower" : "axis")) == "flower." + l.flowers[k].id)
        for (const Vec3& p : pan.world_mesh(i).positions) {
          const Vec3 d = p - c + 0.05 * l.flowers[k].size * ax;
          r = std::max(r, (d - d.dot(ax) * ax).norm());
        }
    EXPECT_NEAR(r, l.flowers[k].size, 1e-6) << l.flowers[k].id;
  }
  // Levels of detail: a flower mapped at a quarter of its drawn size keeps far fewer triangles
  // than the drawn one, and switching LOD off keeps them all.
  auto flower_triangles = [](const flower::Plant& p, const std::string& id) {
    int n = 0;
    for (const flower::Organ& o : p.organs)
      if (o.attributes.count("flower") && std::get<std::string>(o.attributes.at("flower")) == id) n += o.mesh.triangle_count();
    return n;
  };
  SketchDocument lily_full = example_sketch("lily");
  lily_full.mapping.lod = false;
  const int drawn = flower_triangles(build_plant(lily_full), "flower.0");
  const int mapped = flower_triangles(pan, "flower.b0/b0");
  EXPECT_LT(mapped, 0.4 * drawn) << mapped << " vs " << drawn;
  EXPECT_GT(mapped, 0.1 * drawn) << mapped << " vs " << drawn;
  SketchDocument no_lod = pd;
  no_lod.mapping.lod = false;
  const flower::Plant full = build_plant(no_lod);
  EXPECT_EQ(flower_triangles(full, "flower.b0/b0"), drawn);
  for (size_t i = 0; i < pan.organs.size(); ++i) {  // the same organs, each a valid mesh
    EXPECT_EQ(pan.organs[i].kind, full.organs[i].kind);
    EXPECT_NO_THROW(pan.organs[i].mesh.check());
  }
}

TEST(Mapping, DocumentJsonRoundTrip) {
  const SketchDocument doc = example_sketch("bellflower-raceme");
  const SketchDocument back = sketch_from_json(sketch_to_json(doc));
  const flower::Plant a = build_plant(doc), b = build_plant(back);
  ASSERT_EQ(a.organs.size(), b.organs.size());
  for (size_t i = 0; i < a.organs.size(); ++i) {
    ASSERT_EQ(a.organs[i].mesh.vertex_count(), b.organs[i].mesh.vertex_count());
    for (size_t k = 0; k < a.organs[i].mesh.positions.size(); k += 17)
      EXPECT_LT((a.organs[i].mesh.positions[k] - b.organs[i].mesh.positions[k]).norm(), 1e-12);
  }
  expect_error([] { sketch_from_json(R"({"components": []})"); }, "non-empty array");
  expect_error([] { sketch_from_json(R"({"components": [{"kind": "petal", "strokes": [[[0, 0], [1]]]}]})"); },
               "components[0].strokes[0][1] must be [x, y]");
  expect_error([] { sketch_from_json(R"({"components": [{"kind": "petal", "strokes": [], "cupp": 1}]})"); },
               "did you mean 'cup'");
  expect_error([] {
    sketch_from_json(R"({"view": {"matrix": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, "components": [{"kind": "stem", "strokes": []}]})");
  }, "must be rigid");
  EXPECT_THROW(sketch_from_json("not json"), FormatError);
}
