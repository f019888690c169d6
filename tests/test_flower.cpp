#include <gtest/gtest.h>

#include "core/error.h"
#include "fixtures.h"
#include "flower/plant_json.h"
#include "test_util.h"

using namespace anthesis;
using namespace anthesis::flower;

TEST(Organ, KindNames) {
  for (OrganKind k : kAllOrganKinds) EXPECT_EQ(organ_kind_from_name(organ_kind_name(k)), k);
  EXPECT_FALSE(organ_kind_from_name("petals").has_value());
  EXPECT_TRUE(is_sheet(OrganKind::Petal));
  EXPECT_FALSE(is_sheet(OrganKind::Stem));
}

TEST(Plant, NamesTreeAndWorldTransforms) {
  const Plant p = test::small_plant();
  EXPECT_EQ(p.organ_name(0), "stem.0");
  EXPECT_EQ(p.organ_name(4), "petal.2");
  EXPECT_EQ(p.count(OrganKind::Petal), 3);
  // The petal's base (organ origin) sits at stem top + receptacle offset + petal offset.
  const core::Vec3 base = (p.world_matrix(2) * core::Vec4(0, 0, 0, 1)).head<3>();
  EXPECT_TRUE(base.isApprox(core::Vec3(0.002, 0.101, 0.0)));
  Organ bad;
  bad.parent = 7;
  Plant q = p;
  EXPECT_THROW(q.add(bad), InputError);
  const core::TriangleMesh all = p.merged_mesh(true);
  int total = 0;
  for (const Organ& o : p.organs) total += o.mesh.vertex_count();
  EXPECT_EQ(all.vertex_count(), total);
  EXPECT_EQ(all.colors.size(), static_cast<size_t>(total));
}

TEST(PlantJson, RoundTripIsExact) {
  const Plant p = test::small_plant();
  const std::string text = plant_to_json(p);
  const Plant q = plant_from_json(text);
  ASSERT_EQ(q.organs.size(), p.organs.size());
  EXPECT_EQ(q.name, p.name);
  for (size_t i = 0; i < p.organs.size(); ++i) {
    const Organ &a = p.organs[i], &b = q.organs[i];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_EQ(a.mesh.positions, b.mesh.positions);
    EXPECT_EQ(a.mesh.normals, b.mesh.normals);
    EXPECT_EQ(a.mesh.uvs, b.mesh.uvs);
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    EXPECT_EQ(a.local.translation, b.local.translation);
    EXPECT_TRUE(a.local.rotation.coeffs().isApprox(b.local.rotation.coeffs(), 1e-15));
    EXPECT_EQ(a.local.scale, b.local.scale);
    EXPECT_EQ(a.material.base_color, b.material.base_color);
    EXPECT_EQ(a.material.double_sided, b.material.double_sided);
    EXPECT_EQ(a.attributes, b.attributes);
    EXPECT_EQ(a.skeleton.has_value(), b.skeleton.has_value());
    EXPECT_EQ(static_cast<bool>(a.material.texture), static_cast<bool>(b.material.texture));
    if (a.material.texture) {
      EXPECT_TRUE(*a.material.texture == *b.material.texture);
    }
  }
  // The three petals still share one texture after the round trip.
  EXPECT_EQ(q.organs[2].material.texture.get(), q.organs[4].material.texture.get());
  ASSERT_EQ(q.inflorescence.flowers.size(), 1u);
  EXPECT_EQ(q.inflorescence.flowers[0].root, 1);
  EXPECT_TRUE(plant_to_json(q) == text);  // a second round trip changes nothing
}

TEST(PlantJson, MorphTargetsAndAnimationsRoundTrip) {
  Plant p = test::small_plant();
  MorphTarget t;
  t.name = "open";
  t.positions.assign(p.organs[2].mesh.positions.size(), core::Vec3(0.001, 0.0, 0.0));
  p.organs[2].morph_targets = {t};
  p.organs[2].morph_weights = {0.25};
  Animation a;
  a.name = "bloom";
  a.times = {0.0, 0.5, 1.0};
  a.channels.push_back({2, AnimationChannel::Path::Weights, {0.0, 0.5, 1.0}});
  a.channels.push_back({2, AnimationChannel::Path::Rotation, {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}});
  p.animations.push_back(a);
  const Plant q = plant_from_json(plant_to_json(p));
  ASSERT_EQ(q.organs[2].morph_targets.size(), 1u);
  EXPECT_TRUE(q.organs[2].morph_targets[0] == t);
  EXPECT_EQ(q.organs[2].morph_weights, (std::vector<double>{0.25}));
  ASSERT_EQ(q.animations.size(), 1u);
  EXPECT_EQ(q.animations[0].times, a.times);
  EXPECT_EQ(q.animations[0].channels[1].values, a.channels[1].values);
  a.channels[0].values.pop_back();  // a channel short of keys is refused by name
  p.animations = {a};
  EXPECT_THROW(plant_from_json(plant_to_json(p)), FormatError);
}

TEST(PlantJson, FileRoundTrip) {
  test::ScratchDir dir;
  const Plant p = test::small_plant();
  write_plant_json(p, dir.file("p.json"));
  const Plant q = read_plant_json(dir.file("p.json"));
  EXPECT_EQ(q.organs.size(), 5u);
}

namespace {
std::string error_of(const std::string& text) {
  try {
    plant_from_json(text, "in.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PlantJson, MalformedInputIsRejectedWithItsPath) {
  const std::string good = plant_to_json(test::small_plant());
  EXPECT_NE(error_of("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("[]").find("is not an object"), std::string::npos);
  EXPECT_NE(error_of(R"({"format":"x"})").find("format"), std::string::npos);
  EXPECT_NE(error_of(R"({"format":"anthesis.plant","schema_version":99,"organs":[]})").find("schema_version"), std::string::npos);
  const std::string base = R"({"format":"anthesis.plant","schema_version":1,"organs":[)";
  EXPECT_NE(error_of(base + R"({"kind":"petals","parent":-1,"mesh":{"positions":[],"triangles":[]}}]})").find("organs[0].kind"),
            std::string::npos);
  EXPECT_NE(error_of(base + R"({"kind":"petal","parent":0,"mesh":{"positions":[],"triangles":[]}}]})").find("organs[0].parent"),
            std::string::npos);
  const std::string e = error_of(base + R"({"kind":"petal","parent":-1,"mesh":{"positions":[0,0,0,1,0,0,0,1,0],"triangles":[0,1,5]}}]})");
  EXPECT_NE(e.find("organs[0].mesh.triangles[2] = 5 is out of range [0, 3)"), std::string::npos) << e;
  EXPECT_NE(error_of(base + R"({"kind":"petal","parent":-1,"mesh":{"positions":[0,0],"triangles":[]}}]})").find("multiple of 3"),
            std::string::npos);
  EXPECT_NE(error_of(base + R"({"kind":"petal","parent":-1,"mesh":{"positions":[0,0,"a"],"triangles":[]}}]})").find("positions[2]"),
            std::string::npos);
  // Every truncation of a valid file is rejected cleanly.
  for (size_t n = 0; n < good.size(); n += std::max<size_t>(1, good.size() / 97))
    EXPECT_THROW(plant_from_json(good.substr(0, n)), FormatError) << n;
}

TEST(OrganKind, NamesFromOtherToolsSuggestKinds) {
  using anthesis::flower::OrganKind;
  using anthesis::flower::organ_kind_guess;
  EXPECT_EQ(organ_kind_guess("Leaf.003"), OrganKind::Leaf);
  EXPECT_EQ(organ_kind_guess("stalk"), OrganKind::Stem);
  EXPECT_EQ(organ_kind_guess("Tepal_2"), OrganKind::Petal);
  EXPECT_EQ(organ_kind_guess("anther_left"), OrganKind::Stamen);
  EXPECT_EQ(organ_kind_guess("STAMEN"), OrganKind::Stamen);  // not "stem"
  EXPECT_EQ(organ_kind_guess("calyx"), OrganKind::Sepal);
  EXPECT_EQ(organ_kind_guess("petiole.1"), OrganKind::Stem);
  EXPECT_FALSE(organ_kind_guess("Pot"));
  EXPECT_FALSE(organ_kind_guess("Flower.001_Plane.006"));
}

TEST(Plant, ScalesUniformlyThroughItsRoots) {
  anthesis::flower::Plant p;
  anthesis::flower::Organ root;
  root.mesh = anthesis::core::icosphere(1.0, 1);
  root.local.translation = anthesis::core::Vec3(10, 0, 0);
  p.organs.push_back(root);
  anthesis::flower::Organ child = root;
  child.parent = 0;
  child.local.translation = anthesis::core::Vec3(0, 5, 0);
  p.organs.push_back(child);
  p.scale_uniformly(0.01);
  EXPECT_NEAR((p.world_mesh(1).bounds().center() - anthesis::core::Vec3(0.1, 0.05, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(p.world_mesh(1).bounds().extent().x(), 0.02, 1e-12);
  EXPECT_THROW(p.scale_uniformly(0), anthesis::InputError);
}
