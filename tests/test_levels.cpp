// Levels of detail and impostors (issue 26): the chain of a flower, the cards baked from it,
// and a garden's instances levelled at a camera within a triangle budget.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "eval/distance.h"
#include "flower/animation.h"
#include "flower/plant_json.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/levels.h"
#include "procedural/presets.h"
#include "procedural/wind.h"
#include "render/render.h"
#include "test_util.h"

using namespace anthesis;
using namespace anthesis::procedural;

namespace {

/// The coverage mask (alpha over half) of an orthographic flat render from +Z framing `box`.
std::vector<bool> front_mask(const flower::Plant& p, const core::Bounds& box, int size) {
  core::Camera cam;
  cam.projection = core::Projection::Orthographic;
  cam.forward = -core::Vec3::UnitZ();
  cam.eye = box.center() + core::Vec3(0, 0, box.diagonal());
  cam.half_height = 0.55 * std::max(box.extent().x(), box.extent().y());
  render::RenderOptions ro;
  ro.width = ro.height = size;
  ro.camera = &cam;
  ro.flat = true;
  ro.background = core::Vec4(0, 0, 0, 0);
  ro.jitter = false;
  const core::Image img = render::render_plant(p, ro);
  std::vector<bool> mask;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) mask.push_back(img.pixel(x, y)[3] > 127);
  return mask;
}

/// The glTF JSON chunk of GLB bytes.
nlohmann::json glb_json(const std::vector<uint8_t>& glb) {
  uint32_t length = 0;
  std::memcpy(&length, glb.data() + 12, 4);
  return nlohmann::json::parse(std::string(glb.begin() + 20, glb.begin() + 20 + length));
}

}  // namespace

TEST(Impostor, ThreeCardsShowTheFlowersSilhouetteWithItsNormals) {
  const flower::Plant daisy = generate_flower(preset_params("daisy"), 3);
  const flower::Plant imp = make_impostor(daisy);
  ASSERT_EQ(imp.organs.size(), 1u);
  const flower::Organ& card = imp.organs[0];
  EXPECT_EQ(card.mesh.vertex_count(), 12);
  EXPECT_EQ(card.mesh.triangle_count(), 6);
  EXPECT_EQ(card.material.alpha_cutoff, 0.5);
  EXPECT_TRUE(card.material.double_sided);
  ASSERT_TRUE(card.material.texture && card.material.normal_texture);
  EXPECT_EQ(card.material.texture->width, card.material.normal_texture->width);
  // The cards cover the flower's box, by less than a few texels more.
  const core::Bounds a = daisy.bounds(), b = imp.bounds();
  const double texel = a.max_extent() / 128.0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(b.min[k], a.min[k] + 1e-9) << k;
    EXPECT_GE(b.max[k], a.max[k] - 1e-9) << k;
    EXPECT_LT(b.extent()[k] - a.extent()[k], std::max(3.0 * texel, 16 * texel - a.extent()[k])) << k;
  }
  // Seen from the front, the impostor's cut-out (the renderer honours its alpha mask) is the
  // flower's silhouette: intersection over union above 0.85 at 96 pixels.
  const std::vector<bool> m0 = front_mask(daisy, a, 96), m1 = front_mask(imp, a, 96);
  int inter = 0, uni = 0, covered = 0;
  for (size_t i = 0; i < m0.size(); ++i) {
    inter += m0[i] && m1[i];
    uni += m0[i] || m1[i];
    covered += m0[i];
  }
  EXPECT_GT(covered, 300);
  EXPECT_GT(static_cast<double>(inter) / uni, 0.85) << inter << " / " << uni;
  // The normal map: where the flower is, normals lean out of the card (blue over half) and vary.
  const core::Image& n = *card.material.normal_texture;
  const core::Image& c = *card.material.texture;
  double blue = 0, red_lo = 255, red_hi = 0;
  int seen = 0;
  for (int y = 0; y < n.height; ++y)
    for (int x = 0; x < n.width; ++x) {
      if (c.pixel(x, y)[3] < 128) continue;
      blue += n.pixel(x, y)[2];
      red_lo = std::min<double>(red_lo, n.pixel(x, y)[0]);
      red_hi = std::max<double>(red_hi, n.pixel(x, y)[0]);
      ++seen;
    }
  ASSERT_GT(seen, 500);
  EXPECT_GT(blue / seen, 170.0);
  EXPECT_GT(red_hi - red_lo, 100.0);
  // glTF tangents for the normal map: along +u, and the bitangent (normal x tangent, times w)
  // toward the top of the texture, which is up on the upright cards.
  const std::vector<core::Vec4> tangents = card.mesh.tangents();
  ASSERT_EQ(tangents.size(), 12u);
  for (int v = 0; v < 8; ++v) {
    const core::Vec3 t = tangents[static_cast<size_t>(v)].head<3>();
    const core::Vec3 bitangent = card.mesh.normals[static_cast<size_t>(v)].cross(t) * tangents[static_cast<size_t>(v)][3];
    EXPECT_NEAR(bitangent.y(), 1.0, 1e-9) << v;
    EXPECT_NEAR(std::abs(t.y()), 0.0, 1e-9) << v;
  }
  // Written and read back (glTF alphaMode MASK, normalTexture; plant JSON), the same material.
  const flower::Plant back = io::gltf_from_bytes(io::gltf_bytes(imp), "impostor.glb");
  ASSERT_EQ(back.organs.size(), 1u);
  EXPECT_NEAR(back.organs[0].material.alpha_cutoff, 0.5, 1e-6);
  ASSERT_TRUE(back.organs[0].material.normal_texture);
  EXPECT_EQ(*back.organs[0].material.normal_texture, n);
  const flower::Plant json_back = flower::plant_from_json(flower::plant_to_json(imp));
  EXPECT_EQ(json_back.organs[0].material.alpha_cutoff, 0.5);
  ASSERT_TRUE(json_back.organs[0].material.normal_texture);
  EXPECT_EQ(*json_back.organs[0].material.normal_texture, n);
  ImpostorOptions bad;
  bad.resolution = 4;
  EXPECT_THROW(make_impostor(daisy, bad), InputError);
}

TEST(Levels, ChainOfQuarterAndSixteenthWithHalvedTexturesCloseToTheFull) {
  const flower::Plant poppy = generate_flower(preset_params("poppy"), 2);
  const std::vector<flower::Plant> chain = level_chain(poppy);
  ASSERT_EQ(chain.size(), 4u);
  EXPECT_EQ(chain[1].name, poppy.name + ".lod1");
  EXPECT_EQ(chain[3].name, poppy.name + ".impostor");
  const double full = static_cast<double>(poppy.triangle_count());
  const double r1 = chain[1].triangle_count() / full, r2 = chain[2].triangle_count() / full;
  EXPECT_NEAR(r1, 0.25, 0.03);
  EXPECT_NEAR(r2, 0.0625, 0.015);
  EXPECT_EQ(chain[3].triangle_count(), 6);
  // Textures: halved a level.
  for (size_t i = 0; i < poppy.organs.size(); ++i) {
    if (!poppy.organs[i].material.texture) continue;
    const int w = poppy.organs[i].material.texture->width;
    if (w <= 16) continue;
    const int w1 = (w + 1) / 2;  // textures of 16 texels or fewer are kept
    EXPECT_EQ(chain[1].organs[i].material.texture->width, w1);
    EXPECT_EQ(chain[2].organs[i].material.texture->width, w1 <= 16 ? w1 : (w1 + 1) / 2);
  }
  // Each level's Hausdorff distance to the full flower, over its box's diagonal.
  const core::TriangleMesh truth = poppy.merged_mesh();
  eval::DistanceOptions d;
  d.samples = 20000;
  const double h1 = eval::compare_meshes(truth, chain[1].merged_mesh(), d).hausdorff_by_diagonal();
  const double h2 = eval::compare_meshes(truth, chain[2].merged_mesh(), d).hausdorff_by_diagonal();
  std::cout << "Hausdorff over the diagonal: lod1 " << h1 << ", lod2 " << h2 << "\n";
  EXPECT_LT(h1, 0.03);
  EXPECT_LT(h2, 0.06);
  LevelOptions bad;
  bad.ratios = {0.25, 0.5};
  EXPECT_THROW(level_chain(poppy, bad), InputError);
}

TEST(Levels, GardenInstancesLevelledAtTheCameraWithinTheBudget) {
  GardenOptions o;
  o.count = test::cases(400, 120);
  o.presets = {"daisy", "cosmos"};
  o.variants = 2;
  const flower::Scene garden = make_garden(o);
  const ViewCamera cam = default_garden_camera(garden);
  LevelOptions lo;
  lo.impostor_options.resolution = 32;
  LevelReport free_report;
  const flower::Scene unlimited = garden_levels(garden, lo, cam, 0, 0, &free_report);
  EXPECT_EQ(free_report.coverage_scale, 1.0);
  const int64_t budget = free_report.triangles / 4;
  LevelReport r;
  const flower::Scene s = garden_levels(garden, lo, cam, budget, 0, &r);
  EXPECT_LE(r.triangles, budget);
  EXPECT_GT(r.triangles, budget / 2);  // coarsened only as far as needed
  EXPECT_GT(r.coverage_scale, 1.0);
  EXPECT_LT(r.triangles, r.full_triangles);
  EXPECT_LE(r.triangles_in_view, r.triangles);
  ASSERT_EQ(s.instances.size(), garden.instances.size());
  int per_level = 0;
  for (int n : r.instances_per_level) per_level += n;
  EXPECT_EQ(per_level, static_cast<int>(garden.instances.size()));
  ASSERT_EQ(r.instances_per_level.size(), 4u);
  EXPECT_GT(r.instances_per_level[3], 0);  // impostors far away
  // The scene's own count agrees, every prototype is used, and nearer flowers are never coarser.
  int64_t counted = 0;
  std::set<int> used;
  for (const auto& i : s.instances) {
    counted += s.prototypes[static_cast<size_t>(i.prototype)].triangle_count();
    used.insert(i.prototype);
  }
  EXPECT_EQ(counted, r.triangles);
  EXPECT_EQ(used.size(), s.prototypes.size());
  auto rank = [](const std::string& name) {
    return name.find(".impostor") != std::string::npos ? 3 : name.find(".lod2") != std::string::npos ? 2 : name.find(".lod1") != std::string::npos ? 1 : 0;
  };
  // Among flowers well inside the view (within 15 degrees of its axis), the full ones are all
  // nearer than any impostor.
  const core::Vec3 axis = (cam.target - cam.eye).normalized();
  double nearest_impostor = 1e300, farthest_full = 0;
  for (size_t i = 1; i < s.instances.size(); ++i) {  // instance 0 is the ground
    const core::Vec3 to = s.instances[i].transform.translation - cam.eye;
    if (to.normalized().dot(axis) < std::cos(15.0 * 3.14159265358979 / 180.0)) continue;
    const double d = to.norm();
    const int l = rank(s.prototypes[static_cast<size_t>(s.instances[i].prototype)].name);
    if (l == 3 && d < nearest_impostor) nearest_impostor = d;
    if (l == 0) farthest_full = std::max(farthest_full, d);
  }
  EXPECT_LT(farthest_full, nearest_impostor);
  // The file: one instanced mesh a prototype level, impostors alpha-masked with normal maps, and
  // the draw calls counted are its primitives.
  const nlohmann::json j = glb_json(io::scene_gltf_bytes(s));
  int primitives = 0;
  for (const auto& m : j["meshes"]) primitives += static_cast<int>(m["primitives"].size());
  EXPECT_EQ(primitives, r.draw_calls);
  int masked = 0;
  for (const auto& m : j["materials"])
    if (m.value("alphaMode", "") == "MASK") masked += m.contains("normalTexture");
  EXPECT_GT(masked, 0);
  // A cap on the draw calls: groups move coarser until it is met, the triangles only fall.
  const int cap = r.draw_calls / 2;
  LevelReport rc;
  const flower::Scene capped = garden_levels(garden, lo, cam, budget, cap, &rc);
  EXPECT_LE(rc.draw_calls, cap);
  EXPECT_LE(rc.triangles, r.triangles);
  EXPECT_EQ(capped.instances.size(), garden.instances.size());
  int64_t capped_count = 0;
  for (const auto& i : capped.instances) capped_count += capped.prototypes[static_cast<size_t>(i.prototype)].triangle_count();
  EXPECT_EQ(capped_count, rc.triangles);
  // A budget below every flower at its coarsest: an error naming the least.
  EXPECT_THROW(garden_levels(garden, lo, cam, 10, 0, nullptr), InputError);
  ViewCamera blind = cam;
  blind.target = blind.eye;
  EXPECT_THROW(garden_levels(garden, lo, blind, 0, 0, nullptr), InputError);
}

TEST(Levels, OneFlowerAssetWithMsftLodAndScreenCoverages) {
  const flower::Plant daisy = generate_flower(preset_params("daisy"), 4);
  LevelOptions lo;
  lo.impostor_options.resolution = 48;
  const std::vector<flower::Plant> chain = level_chain(daisy, lo);
  const std::vector<double> coverage = {0.25, 0.08, 0.025, 0.0};
  const std::vector<uint8_t> glb = io::lod_gltf_bytes(chain, coverage);
  const nlohmann::json j = glb_json(glb);
  EXPECT_EQ(j["extensionsUsed"], nlohmann::json::array({"MSFT_lod"}));
  EXPECT_FALSE(j.contains("extensionsRequired"));
  ASSERT_EQ(j["scenes"][0]["nodes"].size(), 1u);
  const auto& top = j["nodes"][j["scenes"][0]["nodes"][0].get<size_t>()];
  EXPECT_EQ(top["name"], daisy.name);
  const auto& ids = top["extensions"]["MSFT_lod"]["ids"];
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_EQ(j["nodes"][ids[0].get<size_t>()]["name"], daisy.name + ".lod1");
  EXPECT_EQ(j["nodes"][ids[2].get<size_t>()]["name"], daisy.name + ".impostor");
  ASSERT_EQ(top["extras"]["MSFT_screencoverage"].size(), 4u);
  EXPECT_EQ(top["extras"]["MSFT_screencoverage"][1].get<double>(), 0.08);
  // A reader without the extension sees the full flower.
  const flower::Plant back = io::gltf_from_bytes(glb, "asset.glb");
  EXPECT_EQ(back.organs.size(), daisy.organs.size());  // the level's node, without a mesh, is no organ
  EXPECT_EQ(back.triangle_count(), daisy.triangle_count());
  EXPECT_THROW(io::lod_gltf_bytes(chain, {0.25, 0.3, 0.1, 0.0}), InputError);
  EXPECT_THROW(io::lod_gltf_bytes(chain, {0.25, 0.0}), InputError);
}

TEST(Wind, LoopsSeamlesslySwaysAboutTheBaseAndKeepsTheBloom) {
  flower::Plant p = generate_bloom(preset_params("daisy"), 2);
  const flower::Animation bloom = p.animations.at(0);
  WindOptions w;
  w.sway = 4.0;
  w.frequency = 0.5;
  add_wind(p, w);
  ASSERT_EQ(p.animations.size(), 2u);
  EXPECT_EQ(p.animations[0].times, bloom.times);  // the bloom is as it was
  EXPECT_EQ(p.animations[0].channels.size(), bloom.channels.size());
  const flower::Animation& wind = p.animations[1];
  EXPECT_EQ(wind.name, "wind");
  EXPECT_NEAR(wind.times.back(), 2.0, 1e-12);  // one cycle at 0.5 Hz
  int sheets = 0, roots = 0;
  for (const auto& o : p.organs) {
    sheets += o.kind == flower::OrganKind::Petal || o.kind == flower::OrganKind::Sepal || o.kind == flower::OrganKind::Leaf;
    roots += o.parent < 0;
  }
  EXPECT_EQ(static_cast<int>(wind.channels.size()), sheets + roots);
  // First and last keys equal within 1e-6, and the posed flower too.
  for (const auto& c : wind.channels)
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(c.values[static_cast<size_t>(k)], c.values[c.values.size() - 4 + static_cast<size_t>(k)], 1e-6);
  const flower::Plant a = flower::posed_at(p, 0.0, 1), b = flower::posed_at(p, wind.times.back(), 1), q = flower::posed_at(p, 0.5, 1);
  const core::TriangleMesh ma = a.merged_mesh(), mb = b.merged_mesh(), mq = q.merged_mesh();
  ASSERT_EQ(ma.vertex_count(), mb.vertex_count());
  double same = 0, moved = 0;
  for (int i = 0; i < ma.vertex_count(); ++i) {
    same = std::max(same, (ma.positions[static_cast<size_t>(i)] - mb.positions[static_cast<size_t>(i)]).norm());
    moved = std::max(moved, (ma.positions[static_cast<size_t>(i)] - mq.positions[static_cast<size_t>(i)]).norm());
  }
  EXPECT_LT(same, 1e-6);
  // A quarter cycle in, the top has leaned by about the height times sin(4 degrees); the base stays.
  const double height = a.bounds().extent().y();
  EXPECT_GT(moved, 0.6 * height * std::sin(4.0 * 3.14159265358979 / 180.0));
  EXPECT_LT(moved, 2.0 * height * std::sin(9.0 * 3.14159265358979 / 180.0));
  // The glTF has both clips.
  const nlohmann::json j = glb_json(io::gltf_bytes(p));
  ASSERT_EQ(j["animations"].size(), 2u);
  EXPECT_EQ(j["animations"][1]["name"], "wind");
  w.flutter_ratio = 0;
  EXPECT_THROW(add_wind(p, w), InputError);
}
