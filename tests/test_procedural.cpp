#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/self_intersection.h"
#include "core/topology.h"
#include "flower/scene.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/params.h"
#include "procedural/presets.h"
#include "procedural/sheet.h"
#include "procedural/texture.h"
#include "test_util.h"

using namespace anthesis;
using namespace anthesis::procedural;
using flower::OrganKind;

namespace {
OutlineParams petal_outline() {
  OutlineParams p;
  p.length = 0.05;
  p.width = 0.02;
  return p;
}
}  // namespace

TEST(Sheet, OutlineRespectsLengthWidthAndSymmetry) {
  OutlineParams p = petal_outline();
  core::Random rng(4);
  const SheetOutline o = sheet_outline(p, rng);
  EXPECT_NEAR(o.max_width(), p.width, 0.15 * p.width);
  for (size_t i = 0; i < o.x.size(); ++i) EXPECT_EQ(o.right[i], o.left[i]);
  EXPECT_EQ(o.right.back(), 0.0);
  p.symmetric = false;
  const SheetOutline a = sheet_outline(p, rng);
  double diff = 0.0;
  for (size_t i = 0; i < a.x.size(); ++i) diff = std::max(diff, std::abs(a.right[i] - a.left[i]));
  EXPECT_GT(diff, 1e-5);
  // Control points 3 to 10 all give a valid outline; 11 is refused by name.
  for (int n = 3; n <= 10; ++n) {
    p.control_points = n;
    EXPECT_GT(sheet_outline(p, rng).area(), 0.3 * p.length * p.width);
  }
  p.control_points = 11;
  try {
    sheet_outline(p, rng);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("control_points = 11"), std::string::npos) << e.what();
  }
}

TEST(Sheet, ConstrainedDelaunayMeshIsADiskWithTheVeinAsEdges) {
  const OutlineParams p = petal_outline();
  core::Random rng(2);
  const SheetOutline o = sheet_outline(p, rng);
  const FlatSheet f = mesh_sheet(o, p, 0.06 * p.length);
  core::TriangleMesh m;
  for (const auto& q : f.points) m.positions.emplace_back(q.x(), 0.0, q.y());
  m.triangles = f.triangles;
  const auto r = core::analyze_topology(m);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.euler_characteristic, 1);
  EXPECT_EQ(r.degenerate_faces, 0);
  EXPECT_TRUE(r.edge_manifold() && r.vertex_manifold() && r.oriented());
  EXPECT_NEAR(m.area(), o.area(), 0.03 * o.area());
  for (int t = 0; t < m.triangle_count(); ++t) EXPECT_GT(m.triangle_normal(t).y(), 0.999);  // faces +Y
  // Refined: no edge much longer than asked, no sliver (CGAL's B = 0.125 bound, about 20 deg).
  double longest = 0, smallest_angle = 180;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const core::Vec3 a = m.positions[t[k]], b = m.positions[t[(k + 1) % 3]], c = m.positions[t[(k + 2) % 3]];
      longest = std::max(longest, (b - a).norm());
      smallest_angle = std::min(smallest_angle, core::rad_to_deg(std::acos(std::clamp((b - a).normalized().dot((c - a).normalized()), -1.0, 1.0))));
    }
  EXPECT_LT(longest, 0.06 * p.length * 1.01);
  EXPECT_GT(smallest_angle, 5.0);
  // The vein runs base to tip through vertices: consecutive vein vertices are mesh edges (the
  // last step to the tip is left to the mesher, see mesh_sheet).
  ASSERT_GE(f.vein.size(), 10u);
  EXPECT_NEAR(f.points[f.vein.front()].x(), 0.0, 1e-12);
  EXPECT_NEAR(f.points[f.vein.back()].x(), p.length, 1e-12);
  std::set<std::pair<int, int>> edges;
  for (const core::Edge& e : core::mesh_edges(m)) edges.insert({e.a, e.b});
  for (size_t j = 1; j + 1 < f.vein.size(); ++j)
    EXPECT_TRUE(edges.count(std::minmax(f.vein[j - 1], f.vein[j]))) << j;
}

TEST(Texture, PigmentPalesBelowOneAndDeepensAsAPowerAbove) {
  const core::Vec3 c(0.8, 0.3, 0.05);
  const Pigment pig(c);
  EXPECT_LT((pig(1.0) - c).norm(), 1e-12);
  EXPECT_LT((pig(0.0) - core::Vec3::Ones()).norm(), 1e-12);  // no pigment: white
  EXPECT_LT((pig(0.5) - core::Vec3(0.9, 0.65, 0.525)).norm(), 1e-12);
  for (double tau : {1.01, 1.3, 1.77, 2.5, 2.999, 3.0, 4.2}) {
    const core::Vec3 exact(std::pow(0.8, tau), std::pow(0.3, tau), std::pow(0.05, tau));
    EXPECT_LT((pig(tau) - exact).norm(), 1e-5) << tau;  // from the table below 3
  }
}

TEST(Texture, StreaksDeepenTheColourAllAlongTheirPaths) {
  // The same texture twice, the streaks weighed 1.1-1.2 and then 1 (no effect): every texel a
  // path crosses must be deeper in the first, so no stretch of a streak is left undrawn (the
  // segments of a path share its texels at their joints).
  const OutlineParams op = petal_outline();
  core::Random r(5);
  const SheetOutline o = sheet_outline(op, r);
  const FlatSheet f = mesh_sheet(o, op, 0.08 * op.length);
  PetalTextureParams with;
  with.max_weight = 1.2;
  with.min_weight = 1.1;
  with.streak_num = 9;
  with.size = 256;
  PetalTextureParams without = with;
  without.max_weight = without.min_weight = 1.0;
  core::Random ra(9), rb(9), rp(9);
  const core::Image a = petal_texture(f, with, ra), b = petal_texture(f, without, rb);
  petal_density(f, with, rp);  // the paths come next from the same draws
  const auto paths = streak_paths(f, with, rp);
  ASSERT_EQ(paths.size(), 9u);
  const int N = with.size;
  int checked = 0;
  for (const auto& path : paths)
    for (size_t j = 1; j < path.size(); ++j)
      for (double t = 0.0; t < 1.0; t += 0.05) {
        const core::Vec2 q = (1.0 - t) * path[j - 1] + t * path[j];
        const int x = static_cast<int>((q.y() / f.width + 0.5) * N), y = static_cast<int>((1.0 - q.x() / f.length) * N);
        if (x < 0 || y < 0 || x >= N || y >= N) continue;
        const uint8_t *pa = a.pixel(x, y), *pb = b.pixel(x, y);
        // The pigment's green and blue fall as the density rises above 1.
        EXPECT_LT(pa[1] + pa[2], pb[1] + pb[2]) << "texel " << x << ", " << y;
        ++checked;
      }
  EXPECT_GT(checked, 2000);
}

TEST(Sheet, NarrowedSheetKeepsItsMeshAndScalesAcrossTheVein) {
  const OutlineParams op = petal_outline();
  core::Random r(3);
  const SheetOutline o = sheet_outline(op, r);
  const FlatSheet f = mesh_sheet(o, op, 0.08 * op.length);
  std::vector<double> factor(o.x.size());
  for (size_t i = 0; i < factor.size(); ++i) factor[i] = 0.6 + 0.4 * o.x[i] / op.length;  // 0.6 at the base, 1 at the tip
  const FlatSheet n = narrowed(f, o.x, factor);
  ASSERT_EQ(n.points.size(), f.points.size());
  EXPECT_EQ(n.triangles, f.triangles);
  EXPECT_EQ(n.vein, f.vein);
  for (size_t i = 0; i < f.points.size(); ++i) {
    EXPECT_EQ(n.points[i].x(), f.points[i].x());
    EXPECT_NEAR(n.points[i].y(), f.points[i].y() * (0.6 + 0.4 * std::clamp(f.points[i].x() / op.length, 0.0, 1.0)), 1e-12 * op.length);
  }
  EXPECT_EQ(n.width, f.width);  // the UV width is the caller's to set
  EXPECT_EQ(narrowed(f, o.x, std::vector<double>(o.x.size(), 0.5)).width, f.width);
  EXPECT_THROW(narrowed(f, o.x, {1.0}), InputError);
}

TEST(Sheet, ProbeIsTheOutlineAndVeinTheMeshStartsFrom) {
  const OutlineParams op = petal_outline();
  core::Random r(4);
  const SheetOutline o = sheet_outline(op, r);
  const double h = 0.08 * op.length;
  const FlatSheet f = mesh_sheet(o, op, h), probe = sheet_probe(o, op, h);
  EXPECT_TRUE(probe.triangles.empty());
  EXPECT_LT(probe.points.size(), f.points.size());
  // Every probe point is a vertex of the mesh; its boundary points are the mesh's boundary.
  for (size_t i = 0; i < probe.points.size(); ++i) {
    double nearest = 1e9;
    size_t at = 0;
    for (size_t j = 0; j < f.points.size(); ++j)
      if ((f.points[j] - probe.points[i]).norm() < nearest) nearest = (f.points[j] - probe.points[i]).norm(), at = j;
    EXPECT_LT(nearest, 1e-12 * op.length) << i;
    if (probe.on_boundary[i]) EXPECT_TRUE(f.on_boundary[at]) << i;
  }
  // The vein from base to tip.
  ASSERT_GE(probe.vein.size(), 3u);
  EXPECT_NEAR(probe.points[probe.vein.front()].x(), 0.0, 1e-15);
  EXPECT_NEAR(probe.points[probe.vein.back()].x(), op.length, 1e-12);
  for (size_t j = 1; j < probe.vein.size(); ++j) EXPECT_GT(probe.points[probe.vein[j]].x(), probe.points[probe.vein[j - 1]].x());
}

TEST(Sheet, SerratedLeafHasTeethOnItsOutline) {
  OutlineParams p = petal_outline();
  core::Random r1(3), r2(3);
  const SheetOutline o = sheet_outline(p, r1);
  const FlatSheet smooth = mesh_sheet(o, p, 0.05 * p.length);
  p.serrate = true;
  p.teeth = 11;
  p.tooth_height = 0.15;
  const FlatSheet toothed = mesh_sheet(o, p, 0.05 * p.length);
  auto perimeter = [](const FlatSheet& f) {
    core::TriangleMesh m;
    for (const auto& q : f.points) m.positions.emplace_back(q.x(), 0.0, q.y());
    m.triangles = f.triangles;
    double len = 0;
    for (const core::Edge& e : core::mesh_edges(m))
      if (e.is_boundary()) len += (m.positions[e.a] - m.positions[e.b]).norm();
    return len;
  };
  EXPECT_GT(perimeter(toothed), 1.15 * perimeter(smooth));
  // Teeth cut into the outline, never beyond it.
  for (const auto& q : toothed.points) EXPECT_LE(std::abs(q.y()), std::max(o.right_at(q.x()), o.left_at(q.x())) + 1e-9);
}

TEST(Sheet, Algorithm1WeightsAndTheShapeOfOmega) {
  const OutlineParams p = petal_outline();
  core::Random rng(2);
  const FlatSheet f = mesh_sheet(sheet_outline(p, rng), p, 0.06 * p.length);
  const Rigging rig = rigging_weights(f, 12.0);
  for (size_t i = 0; i < f.points.size(); ++i) {
    // Three nearest vein vertices, weights Distance_i / sum * omega (they sum to omega).
    EXPECT_NEAR(rig.weights[i][0] + rig.weights[i][1] + rig.weights[i][2], 12.0, 1e-9);
    EXPECT_LE(rig.distances[i][0], rig.distances[i][1]);
    EXPECT_LE(rig.distances[i][1], rig.distances[i][2]);
    for (int v : f.vein) EXPECT_GE((f.points[i] - f.points[v]).norm() + 1e-15, rig.distances[i][0]);
  }
  PoseParams flat;
  const VeinCurve straight = VeinCurve::from_angles(p.length, [](double) { return 0.0; });
  const Sheet s0 = pose_sheet(f, rig, straight, flat);
  for (const auto& v : s0.mesh.positions) EXPECT_NEAR(v.y(), 0.0, 1e-12);  // omega 0: a plane (Fig. 6)
  PoseParams up = flat;
  up.curl = 60.0;
  const Sheet s1 = pose_sheet(f, rig, straight, up);
  PoseParams down = flat;
  down.curl = -60.0;
  const Sheet s2 = pose_sheet(f, rig, straight, down);
  double max_up = 0, min_down = 0;
  for (const auto& v : s1.mesh.positions) max_up = std::max(max_up, v.y());
  for (const auto& v : s2.mesh.positions) min_down = std::min(min_down, v.y());
  EXPECT_GT(max_up, 0.1 * p.width);    // omega > 0 curls the edges up
  EXPECT_LT(min_down, -0.1 * p.width); // omega < 0 curls them down
  // Fitting the vein to a curve (Fig. 4): the vein follows it and keeps its length.
  const VeinCurve bent = VeinCurve::from_angles(p.length, [](double s) { return 1.2 * s; });
  PoseParams keep;
  keep.chord_to_x = false;
  const Sheet s3 = pose_sheet(f, rig, bent, keep);
  EXPECT_NEAR(s3.vein.length(), p.length, 0.01 * p.length);
  EXPECT_LT((s3.vein.points.back() - bent.points.back()).norm(), 1e-9);
}

TEST(Params, SchemaHoldsThePaperAndNamesItsErrors) {
  int paper = 0;
  std::set<std::string> names;
  for (const ParamSpec& s : parameter_schema()) {
    paper += s.source.rfind("004 Table", 0) == 0;
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_FALSE(s.help.empty()) << s.name;
    for (double d : s.def) {
      EXPECT_GE(d, s.min) << s.name;
      EXPECT_LE(d, s.max) << s.name;
    }
  }
  EXPECT_EQ(paper, 84);
  ParamSet p;
  try {
    p.set_text("petal.widht", "0.3");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean petal.width"), std::string::npos) << e.what();
  }
  try {
    p.set_assignment("petal.width=0.9");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "petal.width = 0.9 is outside [0.05, 0.4] scene (scene units: a length of 1 is flower.scale metres, 0.1 m unless set, so 0.2 is 2 cm)");
  }
  EXPECT_THROW(p.set_assignment("petal.control_points=4.5"), InputError);
  EXPECT_THROW(p.set_assignment("petal.symmetry=maybe"), InputError);
  EXPECT_THROW(p.set_assignment("petal.width"), InputError);
  EXPECT_THROW(p.set_assignment("petal.width=nan"), InputError);
  p.set_assignment("petal.width=0.3");
  EXPECT_EQ(p.num("petal.width"), 0.3);
  p.set_assignment("petals.layer_x_num=[4,6]");
  EXPECT_EQ(p.list("petals.layer_x_num"), (std::vector<double>{4, 6, 6, 6, 6}));
  p.set_assignment("petal_texture.color=#ff0000");
  EXPECT_NEAR(p.color("petal_texture.color").x(), 1.0, 1e-12);
  p.merge_json(R"({"petal": {"length": 0.2}, "stamens.num": 7, "leaf": {"serrate_mode": true}})");
  EXPECT_EQ(p.num("petal.length"), 0.2);
  EXPECT_EQ(p.integer("stamens.num"), 7);
  EXPECT_TRUE(p.flag("leaf.serrate_mode"));
  ParamSet q;
  q.merge_json(p.to_json());
  EXPECT_TRUE(q == p);
  EXPECT_THROW(q.merge_json("{\"petal\": {\"length\": 2}}"), InputError);
  EXPECT_THROW(q.merge_json("{oops"), FormatError);
}

TEST(Flower, DefaultFlowerHasEveryOrganInTheTree) {
  const flower::Plant p = generate_flower(ParamSet{});
  EXPECT_EQ(p.count(OrganKind::Stem), 1);
  EXPECT_EQ(p.count(OrganKind::Receptacle), 1);
  EXPECT_EQ(p.count(OrganKind::Petal), 6);
  EXPECT_EQ(p.count(OrganKind::Sepal), 5);
  EXPECT_EQ(p.count(OrganKind::Stamen), 16);
  EXPECT_EQ(p.count(OrganKind::Pistil), 1);
  EXPECT_EQ(p.count(OrganKind::Leaf), 2);
  for (size_t i = 0; i < p.organs.size(); ++i) {
    const auto& o = p.organs[i];
    const bool on_receptacle = o.kind == OrganKind::Petal || o.kind == OrganKind::Sepal || o.kind == OrganKind::Stamen ||
                               o.kind == OrganKind::Pistil;
    if (on_receptacle) {
      EXPECT_EQ(p.organs[o.parent].kind, OrganKind::Receptacle);
    }
  }
  // 16 stamens in distinct cells of the spiral (Eq. 1).
  std::set<double> cells;
  for (const auto& o : p.organs)
    if (o.kind == OrganKind::Stamen) cells.insert(std::get<double>(o.attributes.at("cell")));
  EXPECT_EQ(cells.size(), 16u);
}

namespace {
/// The invariants every generated flower keeps.
void expect_valid_flower(const flower::Plant& p, const std::string& what, bool check_intersections) {
  ASSERT_NO_THROW(p.check()) << what;
  int receptacle = -1;
  for (size_t i = 0; i < p.organs.size(); ++i)
    if (p.organs[i].kind == OrganKind::Receptacle) receptacle = static_cast<int>(i);
  ASSERT_GE(receptacle, 0) << what;
  const core::Bounds rb = p.world_mesh(receptacle).bounds();
  std::map<double, core::TriangleMesh> layers;
  std::map<double, std::vector<int>> layer_faces_owner;
  for (size_t i = 0; i < p.organs.size(); ++i) {
    const auto& o = p.organs[i];
    const core::TriangleMesh w = p.world_mesh(static_cast<int>(i));
    for (const auto& v : w.positions) ASSERT_TRUE(v.allFinite()) << what << " " << p.organ_name(static_cast<int>(i));
    for (int t = 0; t < w.triangle_count(); ++t)
      ASSERT_GT(w.triangle_area(t), 0.0) << what << " " << p.organ_name(static_cast<int>(i)) << " triangle " << t;
    if (o.kind == OrganKind::Stamen) {  // the stamen's base sits on the receptacle
      const core::Vec3 base = (p.world_matrix(static_cast<int>(i)) * core::Vec4(0, 0, 0, 1)).head<3>();
      const double slack = 0.05 * rb.diagonal();
      EXPECT_TRUE((base.array() >= rb.min.array() - slack).all() && (base.array() <= rb.max.array() + slack).all())
          << what << " " << p.organ_name(static_cast<int>(i));
    }
    if (o.kind == OrganKind::Petal && check_intersections) {
      const double layer = std::get<double>(o.attributes.at("layer"));
      for (int t = 0; t < w.triangle_count(); ++t) layer_faces_owner[layer].push_back(static_cast<int>(i));
      layers[layer].append(w);
    }
  }
  for (const auto& [layer, mesh] : layers) {
    const auto& owner = layer_faces_owner[layer];
    int crossings = 0;
    for (const auto& [a, b] : core::self_intersecting_pairs(mesh))
      if (owner[a] != owner[b]) ++crossings;
    EXPECT_EQ(crossings, 0) << what << ": petals of layer " << layer << " intersect each other";
  }
}

ParamSet random_params(const ParamSet& base, core::Random& rng) {
  ParamSet p = base;
  for (const ParamSpec& s : parameter_schema()) {
    if (rng.uniform() > 0.35) continue;  // keep most of the preset, vary a third of it
    // Costly knobs stay modest so the test stays fast; their full ranges are tested alone.
    double hi = s.max;
    if (s.name == "capitulum.florets") hi = 600;
    if (s.name == "petal_texture.size") hi = 128;
    if (s.name == "stamens.num") hi = 80;
    std::vector<double> v(s.def.size());
    for (double& x : v) {
      x = rng.uniform(s.min, hi);
      if (s.type == ParamType::Int || s.type == ParamType::IntList || s.type == ParamType::Bool) x = std::round(x);
    }
    if (s.name == "petal.mesh_size") v[0] = std::max(v[0], 0.05);
    p.set(s.name, v);
  }
  return p;
}
}  // namespace

TEST(Flower, EveryPresetIsValid) {
  for (const Preset& pr : presets()) {
    const flower::Plant p = generate_flower(preset_params(pr.name), 3);
    expect_valid_flower(p, pr.name, true);
    EXPECT_GT(p.count(OrganKind::Petal), 0) << pr.name;
  }
}

class RandomSets : public ::testing::TestWithParam<std::string> {};

TEST_P(RandomSets, AreValidFlowers) {
  // 200 sets a preset, every one checked for crossing petals; 4 under the sanitizers, which
  // run about ten times slower, 2 for the capitula of hundreds of florets there (8 and 4 took
  // 100 of the sanitized run's 1,000 test-seconds; ANTHESIS_RANDOM_SETS sets another count).
  // One test a preset, so ctest runs them side by side.
#if defined(ANTHESIS_SANITIZED)
  int sets = GetParam() == "sunflower" || GetParam() == "glass_spiral" ? 2 : 4;
#else
  int sets = 200;
#endif
  if (const char* env = std::getenv("ANTHESIS_RANDOM_SETS")) sets = std::max(1, std::atoi(env));
  const std::string name = GetParam();
  uint64_t index = 0;
  while (presets()[index].name != name) ++index;
  core::Random rng(2024 + index);
  const ParamSet base = preset_params(name);
  for (int k = 0; k < sets; ++k) {
    const ParamSet p = random_params(base, rng);
    flower::Plant plant;
    ASSERT_NO_THROW(plant = generate_flower(p, k)) << name << " set " << k << "\n" << p.to_json(true);
    expect_valid_flower(plant, name + " set " + std::to_string(k) + " " + p.to_json(true), true);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryPreset, RandomSets, ::testing::ValuesIn([] {
                           std::vector<std::string> names;
                           for (const Preset& pr : presets()) names.push_back(pr.name);
                           return names;
                         }()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(Flower, SameSeedSameBytesOtherSeedOtherFlower) {
  const ParamSet p = preset_params("lily");
  const auto a = io::gltf_bytes(generate_flower(p, 7));
  const auto b = io::gltf_bytes(generate_flower(p, 7));
  const auto c = io::gltf_bytes(generate_flower(p, 8));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Flower, PetalsOfALayerShareOneMeshInTheGlb) {
  const flower::Plant p = generate_flower(preset_params("daisy"));
  const flower::Plant q = io::gltf_from_bytes(io::gltf_bytes(p));
  EXPECT_EQ(q.count(OrganKind::Petal), 34);
  // 34 petals in 2 layers: the file holds far fewer meshes than organs.
  const std::vector<uint8_t> glb = io::gltf_bytes(p);
  const std::string text(glb.begin(), glb.end());
  size_t meshes = 0;
  for (size_t at = text.find("\"primitives\""); at != std::string::npos; at = text.find("\"primitives\"", at + 1)) ++meshes;
  EXPECT_LT(meshes, 12u);
}

TEST(Bloom, FirstAndLastFramesAreTheClosedAndOpenFlowers) {
  ParamSet params = preset_params("tulip");
  params.set("sepals.num", 3);
  const flower::Plant bloom = generate_bloom(params, 5);
  ASSERT_EQ(bloom.animations.size(), 1u);
  const flower::Animation& a = bloom.animations[0];
  EXPECT_EQ(static_cast<int>(a.times.size()), params.integer("animation.frame_num"));
  EXPECT_NEAR(a.times[1] - a.times[0], 1.0 / params.integer("animation.fps"), 1e-12);
  FlowerOptions closed_opt, open_opt;
  closed_opt.open = 0.0;
  open_opt.open = 1.0;
  const flower::Plant closed = generate_flower(params, 5, closed_opt), open = generate_flower(params, 5, open_opt);
  int checked = 0;
  for (const flower::AnimationChannel& c : a.channels) {
    if (c.path != flower::AnimationChannel::Path::Rotation) continue;
    const int i = c.organ;
    const bool petal = bloom.organs[i].kind == OrganKind::Petal;
    ASSERT_TRUE(petal || bloom.organs[i].kind == OrganKind::Sepal);
    // Petals change shape by a morph target; sepals only turn.
    ASSERT_EQ(bloom.organs[i].morph_targets.size(), petal ? 1u : 0u);
    for (int frame : {0, static_cast<int>(a.times.size()) - 1}) {
      const double w = frame == 0 ? 0.0 : 1.0;
      flower::Plant at = bloom;  // apply the frame: rotation key and morph weight
      at.organs[i].local.rotation = core::Quat(c.values[4 * frame + 3], c.values[4 * frame], c.values[4 * frame + 1], c.values[4 * frame + 2]);
      if (petal) {
        const auto& morph = bloom.organs[i].morph_targets[0];
        for (size_t v = 0; v < morph.positions.size(); ++v) at.organs[i].mesh.positions[v] += w * morph.positions[v];
      }
      const core::TriangleMesh got = at.world_mesh(i), want = (frame == 0 ? closed : open).world_mesh(i);
      ASSERT_EQ(got.vertex_count(), want.vertex_count());
      for (int v = 0; v < got.vertex_count(); ++v) ASSERT_LT((got.positions[v] - want.positions[v]).norm(), 1e-5) << frame;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2 * (closed.count(OrganKind::Petal) + closed.count(OrganKind::Sepal)));
  EXPECT_GT(closed.count(OrganKind::Sepal), 0);
  // Stamens grow from stamen_growth of their size to their size, with the petals' schedule.
  int stamens = 0;
  const double g = params.num("animation.stamen_growth");
  for (const flower::AnimationChannel& c : a.channels) {
    if (c.path != flower::AnimationChannel::Path::Scale) continue;
    ASSERT_EQ(bloom.organs[c.organ].kind, OrganKind::Stamen);
    const core::Vec3 rest = bloom.organs[c.organ].local.scale;
    const size_t last = 3 * (a.times.size() - 1);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(c.values[k], g * rest[k], 1e-12);
      EXPECT_NEAR(c.values[last + k], rest[k], 1e-12);
    }
    ++stamens;
  }
  EXPECT_EQ(stamens, bloom.count(OrganKind::Stamen));
  EXPECT_GT(stamens, 0);
  // The schedule of Eq. 5 runs from 0 to 1, never backwards, slower at the ends when curved.
  const auto xs = bloom_schedule(50, 1.0);
  EXPECT_EQ(xs.front(), 0.0);
  EXPECT_EQ(xs.back(), 1.0);
  for (size_t i = 1; i < xs.size(); ++i) EXPECT_GE(xs[i], xs[i - 1]);
  EXPECT_LT(xs[1] - xs[0], xs[25] - xs[24]);
  const auto lin = bloom_schedule(11, 0.0);
  EXPECT_NEAR(lin[5], 0.5, 1e-12);
}

TEST(Bloom, EveryPresetClosesIntoABud) {
  // Closed, every petal's base-to-tip chord points up or in over the axis (a flat petal, 90
  // degrees, is what a bud circle too wide for the petal to climb used to give). Open, the
  // petals are the same whether or not the bud was made again, gathered: the bloom's petal
  // (its closed mesh plus its "open" morph target) is the open flower's petal, vertex by vertex.
  // Under the sanitizers every third preset: the same code paths.
  int index = 0;
  for (const Preset& pr : presets()) {
    if (test::kSanitized && index++ % 3 != 0) continue;
    const ParamSet params = preset_params(pr.name);
    FlowerOptions closed_opt, open_opt;
    closed_opt.open = 0.0;
    open_opt.open = 1.0;
    const flower::Plant closed = generate_flower(params, 4, closed_opt), open = generate_flower(params, 4, open_opt);
    const flower::Plant bloom = generate_bloom(params, 4, {.frames = 3});
    ASSERT_EQ(closed.organs.size(), open.organs.size()) << pr.name;
    ASSERT_EQ(bloom.organs.size(), open.organs.size()) << pr.name;
    for (size_t i = 0; i < closed.organs.size(); ++i) {
      if (closed.organs[i].kind != OrganKind::Petal) continue;
      EXPECT_LT(std::get<double>(closed.organs[i].attributes.at("close_angle")), 45.0) << pr.name << " petal " << i;
      const core::TriangleMesh& want = open.organs[i].mesh;
      const flower::Organ& b = bloom.organs[i];
      ASSERT_EQ(b.mesh.vertex_count(), want.vertex_count()) << pr.name << " petal " << i;
      double worst = 0.0;
      for (int v = 0; v < want.vertex_count(); ++v)
        worst = std::max(worst, (b.mesh.positions[v] + b.morph_targets.at(0).positions[v] - want.positions[v]).norm());
      EXPECT_LT(worst, 1e-12) << pr.name << " petal " << i;
    }
  }
}

TEST(Bloom, SepalsClaspTheBudAndOpenWithTheFlower) {
  // In the bud the sepals lie along the closed petals, clear of them; open, they turn out to
  // sepals.open_angle. The angle between a sepal's chord and the axis follows x. Under the
  // sanitizers every other flower with sepals.
  int with_sepals = 0;
  for (const Preset& pr : presets()) {
    const ParamSet params = preset_params(pr.name);
    if (params.integer("sepals.num") == 0) continue;
    if (test::kSanitized && with_sepals++ % 2 != 0) continue;
    for (double x : {0.0, 0.5, 1.0}) {
      FlowerOptions opt;
      opt.open = x;
      const flower::Plant p = generate_flower(params, 2, opt);
      core::TriangleMesh petals;
      for (size_t i = 0; i < p.organs.size(); ++i)
        if (p.organs[i].kind == OrganKind::Petal) petals.append(p.world_mesh(static_cast<int>(i)));
      for (size_t i = 0; i < p.organs.size(); ++i) {
        if (p.organs[i].kind != OrganKind::Sepal) continue;
        const double close = std::get<double>(p.organs[i].attributes.at("close_angle"));
        const double open = std::get<double>(p.organs[i].attributes.at("open_angle"));
        EXPECT_NEAR(open, params.num("sepals.open_angle"), 3.0) << pr.name;  // the angles' jitter: 0.05 rad
        EXPECT_GE(close, params.num("sepals.close_angle") - 3.0) << pr.name;
        EXPECT_LE(close, open + 1e-9) << pr.name;
        const core::Vec3 chord = (p.organs[i].local.rotation * core::Vec3::UnitX()).normalized();
        const double angle = core::rad_to_deg(std::acos(std::clamp(chord.y(), -1.0, 1.0)));
        EXPECT_NEAR(angle, (1.0 - x) * close + x * open, 1e-6) << pr.name << " x " << x;
        EXPECT_FALSE(core::meshes_intersect(p.world_mesh(static_cast<int>(i)), petals)) << pr.name << " x " << x << " sepal " << i;
      }
    }
  }
}

TEST(Lod, LevelsKeepTheOrgansWithFewerTriangles) {
  const flower::Plant p = generate_flower(preset_params("rose"));
  const flower::Plant l1 = flower::level_of_detail(p, 0.5), l2 = flower::level_of_detail(p, 0.25);
  ASSERT_EQ(l1.organs.size(), p.organs.size());
  ASSERT_EQ(l2.organs.size(), p.organs.size());
  auto tris = [](const flower::Plant& q) {
    int n = 0;
    for (const auto& o : q.organs) n += o.mesh.triangle_count();
    return n;
  };
  EXPECT_LT(tris(l1), 0.8 * tris(p));
  EXPECT_LT(tris(l2), tris(l1));
  for (size_t i = 0; i < p.organs.size(); ++i) {
    EXPECT_EQ(l2.organs[i].kind, p.organs[i].kind);
    EXPECT_GT(l2.organs[i].mesh.triangle_count(), 0);
    EXPECT_NO_THROW(l2.organs[i].mesh.check());
  }
}

TEST(Garden, InstancedWithExtMeshGpuInstancingAndReadBackTheSame) {
  // One node a distinct flower carrying EXT_mesh_gpu_instancing, its instances' TRS in the
  // scene's order; read back, the same organs in the same places as the file with a node a
  // flower, in fewer bytes.
  GardenOptions o;
  o.count = test::cases(120, 16);  // reading back under the sanitizers took 25 s at 120
  o.variants = 2;
  const flower::Scene s = make_garden(o);
  const std::vector<uint8_t> inst = io::scene_gltf_bytes(s, true, true), plain = io::scene_gltf_bytes(s, true, false);
  EXPECT_LT(inst.size(), plain.size());
  // The GLB's JSON chunk.
  uint32_t json_length = 0;
  std::memcpy(&json_length, inst.data() + 12, 4);
  const nlohmann::json j = nlohmann::json::parse(std::string(inst.begin() + 20, inst.begin() + 20 + json_length));
  ASSERT_TRUE(j.contains("extensionsUsed"));
  EXPECT_EQ(j["extensionsUsed"], nlohmann::json::array({"EXT_mesh_gpu_instancing"}));
  EXPECT_FALSE(j.contains("extensionsRequired"));
  std::set<int> prototypes;
  for (const auto& i : s.instances) prototypes.insert(i.prototype);
  ASSERT_EQ(j["nodes"].size(), prototypes.size());
  size_t instances = 0;
  for (const auto& n : j["nodes"]) {
    const auto& at = n["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
    const size_t count = j["accessors"][at["TRANSLATION"].get<size_t>()]["count"];
    EXPECT_EQ(j["accessors"][at["ROTATION"].get<size_t>()]["count"].get<size_t>(), count);
    EXPECT_EQ(j["accessors"][at["ROTATION"].get<size_t>()]["type"], "VEC4");
    // Instance attributes' buffer views have no target.
    EXPECT_FALSE(j["bufferViews"][j["accessors"][at["TRANSLATION"].get<size_t>()]["bufferView"].get<size_t>()].contains("target"));
    instances += count;
  }
  EXPECT_EQ(instances, s.instances.size());
  // Read back: the same organs, the same world-space vertices (as float), whichever the file.
  const flower::Plant a = io::gltf_from_bytes(inst, "instanced"), b = io::gltf_from_bytes(plain, "plain");
  ASSERT_EQ(a.organs.size(), b.organs.size());
  double sa = 0, sb = 0;
  size_t va = 0, vb = 0;
  for (int i = 0; i < static_cast<int>(a.organs.size()); ++i) {
    for (const core::Vec3& p : a.world_mesh(i).positions) sa += p.sum(), ++va;
    for (const core::Vec3& p : b.world_mesh(i).positions) sb += p.sum(), ++vb;
  }
  EXPECT_EQ(va, vb);
  EXPECT_NEAR(sa, sb, 1e-6 * static_cast<double>(va));
  // An instance whose ROTATION is zero is refused by name.
  std::vector<uint8_t> broken = inst;
  const auto& first = j["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
  const auto& acc = j["accessors"][first["ROTATION"].get<size_t>()];
  const auto& view = j["bufferViews"][acc["bufferView"].get<size_t>()];
  const size_t at = 20 + json_length + 8 + view.value("byteOffset", size_t{0}) + acc.value("byteOffset", size_t{0});
  ASSERT_LT(at + 16, broken.size());
  std::fill(broken.begin() + static_cast<std::ptrdiff_t>(at), broken.begin() + static_cast<std::ptrdiff_t>(at + 16), uint8_t{0});
  try {
    io::gltf_from_bytes(broken, "broken.glb");
    ADD_FAILURE() << "a zero quaternion was read";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("instance 0's ROTATION is not a unit quaternion (length 0"), std::string::npos) << e.what();
  }
}

TEST(Garden, ClustersOfSharedFlowers) {
  GardenOptions o;
  o.count = 300;
  o.presets = {"daisy", "poppy"};
  o.variants = 3;
  const flower::Scene s = make_garden(o);
  EXPECT_EQ(s.instances.size(), 301u);  // the flowers and the ground
  EXPECT_EQ(s.prototypes.size(), 7u);
  std::set<int> used;
  for (const auto& i : s.instances) used.insert(i.prototype);
  EXPECT_EQ(used.size(), 7u);
  const auto glb = io::scene_gltf_bytes(s);
  const auto again = io::scene_gltf_bytes(make_garden(o));
  EXPECT_EQ(glb, again);
  // Instances share meshes: the file is far smaller than 300 flowers would be.
  EXPECT_LT(glb.size(), 12u * io::gltf_bytes(s.prototypes[0]).size());
  o.presets = {"dasiy"};
  EXPECT_THROW(make_garden(o), InputError);
}

