// The camera a preview needs: flowers framed without a leaf in front, zoom and target, a
// background the plant stands out on, and a moment of a bloom.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "core/error.h"

#include "flower/animation.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "render/render.h"
#include "test_util.h"

using namespace anthesis;
using core::Vec3;

namespace {
flower::Plant tulip() { return procedural::generate_flower(procedural::preset_params("tulip"), 1); }

/// How wide the petals spread.
double petal_width(const flower::Plant& p) {
  core::Bounds b;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i)
    if (p.organs[static_cast<size_t>(i)].kind == flower::OrganKind::Petal) b.add(p.world_mesh(i).bounds());
  return b.extent().x();
}

/// A quick render of `size` pixels a side: one ray a pixel, one shadow ray, no sky rays.
render::RenderOptions quick(int size) {
  render::RenderOptions o;
  o.width = o.height = size;
  o.antialias = 1;
  o.ao_samples = 0;
  o.shadow_samples = 1;
  return o;
}

std::map<flower::OrganKind, int> pixels_by_kind(const flower::Plant& p, const render::RenderOutput& r) {
  std::map<flower::OrganKind, int> n;
  for (const int o : r.organ)
    if (o >= 0) ++n[p.organs[static_cast<size_t>(o)].kind];
  return n;
}
}  // namespace

TEST(RenderCamera, FramedFlowersAreWhollyInViewAndNotHiddenByLeaves) {
  const flower::Plant p = tulip();
  render::RenderOptions o = quick(96);
  o.frame_flowers = true;
  for (const double azimuth : {0.0, 90.0, 180.0, 270.0}) {
    o.azimuth = azimuth;
    const render::RenderOutput r = render::render_plant_output(p, o);
    // Every vertex of every flower organ projects inside the image.
    for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
      const flower::OrganKind k = p.organs[static_cast<size_t>(i)].kind;
      if (k == flower::OrganKind::Stem || k == flower::OrganKind::Leaf) continue;
      for (const Vec3& v : p.world_mesh(i).positions) {
        const core::Vec2 px = r.camera.project(v);
        EXPECT_GE(px.x(), 0.0) << azimuth;
        EXPECT_LE(px.x(), o.width) << azimuth;
        EXPECT_GE(px.y(), 0.0) << azimuth;
        EXPECT_LE(px.y(), o.height) << azimuth;
      }
    }
    // The tepals fill the frame: no leaf between them and the eye.
    const auto n = pixels_by_kind(p, r);
    EXPECT_GT(n.count(flower::OrganKind::Petal) ? n.at(flower::OrganKind::Petal) : 0, o.width * o.height / 6) << azimuth;
    EXPECT_LT(n.count(flower::OrganKind::Leaf) ? n.at(flower::OrganKind::Leaf) : 0, o.width * o.height / 50) << azimuth;
  }
}

TEST(RenderCamera, ZoomAndTargetMoveTheView) {
  const flower::Plant p = tulip();
  render::RenderOptions o = quick(64);
  o.flat = true;
  const auto covered = [&](const render::RenderOptions& x) {
    int n = 0;
    for (const int id : render::render_plant_output(p, x).organ) n += id >= 0;
    return n;
  };
  // Looking at the flower's head: its centre projects to the image's centre.
  const core::Bounds head = p.world_mesh(1).bounds();  // the receptacle
  o.has_target = true;
  o.target = head.center();
  const int whole = covered(o);
  o.zoom = 3.0;
  EXPECT_GT(covered(o), 3 * whole);  // three times as close: the head fills far more of the frame
  o.zoom = 1.0;
  const render::RenderOutput r = render::render_plant_output(p, o);
  const core::Vec2 c = r.camera.project(head.center());
  EXPECT_NEAR(c.x(), 32.0, 0.5);
  EXPECT_NEAR(c.y(), 32.0, 0.5);
}

TEST(RenderCamera, ALightPlantGetsADarkBackground) {
  const render::RenderOptions defaults;
  EXPECT_EQ(render::contrasting_background(tulip()), defaults.background);  // red on light
  flower::Plant grey = tulip();
  for (auto& o : grey.organs) {
    o.material.base_color = core::Vec4(0.8, 0.8, 0.8, 1.0);
    o.material.texture.reset();
  }
  const core::Vec4 bg = render::contrasting_background(grey);
  EXPECT_LT(bg.head<3>().mean(), 0.5);  // a grey solid on slate, not on off-white
}

TEST(RenderCamera, ABloomIsShownAtAMoment) {
  const flower::Plant bloom = procedural::generate_bloom(procedural::preset_params("tulip"), 1, {.frames = 8});
  ASSERT_FALSE(bloom.animations.empty());
  // Read back from its GLB, the animation (node rotations and morph weights) comes too.
  const flower::Plant back = io::gltf_from_bytes(io::gltf_bytes(bloom), "bloom.glb");
  ASSERT_EQ(back.animations.size(), 1u);
  EXPECT_EQ(back.animations[0].times.size(), 8u);
  EXPECT_EQ(back.animations[0].channels.size(), bloom.animations[0].channels.size());
  // The bud at the start is narrower than the open flower at the end.
  const double t_end = back.animations[0].times.back();
  const double bud = petal_width(flower::posed_at(back, 0.0)), open = petal_width(flower::posed_at(back, t_end));
  EXPECT_LT(bud, 0.8 * open);
  // At the last key it is the open flower generate makes, within float rounding.
  const flower::Plant flower = tulip();
  EXPECT_NEAR(open, petal_width(flower), 2e-3 * petal_width(flower));
  EXPECT_TRUE(flower::posed_at(back, 1.0).animations.empty());
  EXPECT_THROW((void)flower::posed_at(back, std::nan("")), InputError);
}

TEST(RenderCamera, TheCliRendersATurntableAndAMoment) {
  test::ScratchDir dir;
  ASSERT_EQ(test::run_cli("bloom --preset tulip --frames 6 -o " + dir.file("b.glb")).status, 0);
  const test::CliRun t = test::run_cli("render " + dir.file("b.glb") + " --frame 0 --turntable 3 --width 32 --height 32 -o " + dir.file("t.png"));
  ASSERT_EQ(t.status, 0) << t.out;
  for (const char* f : {"t_000.png", "t_001.png", "t_002.png"}) EXPECT_TRUE(std::filesystem::exists(dir.file(f))) << f;
  EXPECT_FALSE(std::filesystem::exists(dir.file("t_003.png")));
  EXPECT_EQ(test::run_cli("render " + dir.file("b.glb") + " --frame 6 -o " + dir.file("x.png")).status, 1);  // 6 keys: 0-5
  EXPECT_EQ(test::run_cli("render " + dir.file("b.glb") + " --frame 1 --time 0.1 -o " + dir.file("x.png")).status, 1);
}
