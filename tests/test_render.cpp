#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "core/error.h"
#include "core/progress.h"
#include "core/shapes.h"
#include "fixtures.h"
#include "render/render.h"

using namespace anthesis;
using core::Vec3;
using core::Vec4;

namespace {
flower::Plant one_box(const Vec4& color) {
  flower::Plant p;
  flower::Organ o;
  o.kind = flower::OrganKind::Receptacle;
  o.mesh = core::box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  o.material.base_color = color;
  p.add(o);
  return p;
}
}  // namespace

TEST(Render, TransparentBackgroundAndObjectColour) {
  render::RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.background = Vec4(0, 0, 0, 0);
  o.margin = 1.5;
  const core::Image img = render::render_plant(one_box(Vec4(0.8, 0.05, 0.05, 1)), o);
  ASSERT_EQ(img.width, 64);
  ASSERT_EQ(img.height, 48);
  EXPECT_EQ(img.pixel(0, 0)[3], 0);  // corner: background
  EXPECT_EQ(img.pixel(63, 47)[3], 0);
  const uint8_t* c = img.pixel(32, 24);
  EXPECT_EQ(c[3], 255);
  EXPECT_GT(c[0], 2 * c[1]);  // the box is red
  EXPECT_GT(c[0], 60);
}

TEST(Render, PlainBackgroundIsExactAndRenderIsDeterministic) {
  render::RenderOptions o;
  o.width = 40;
  o.height = 40;
  o.background = render::parse_color("#102030");
  o.margin = 2.0;
  const flower::Plant p = one_box(Vec4(0.2, 0.6, 0.2, 1));
  const core::Image a = render::render_plant(p, o), b = render::render_plant(p, o);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.pixel(0, 0)[0], 0x10);
  EXPECT_EQ(a.pixel(0, 0)[1], 0x20);
  EXPECT_EQ(a.pixel(0, 0)[2], 0x30);
  o.projection = render::Projection::Orthographic;
  const core::Image c = render::render_plant(p, o);
  EXPECT_GT(c.pixel(20, 20)[1], c.pixel(20, 20)[0]);  // green box
}

TEST(Render, TexturesShowAndLightComesFromAbove) {
  // A textured petal plant: its pixels carry the texture's hue.
  flower::Plant p = test::small_plant();
  auto tex = std::make_shared<const core::Image>(core::Image(4, 4, Vec4(0.1, 0.2, 0.95, 1)));
  for (auto& o : p.organs)
    if (o.kind == flower::OrganKind::Petal) o.material.texture = tex;
  render::RenderOptions o;
  o.width = 96;
  o.height = 96;
  o.elevation = 80;
  o.frame_flowers = true;
  o.background = Vec4(0, 0, 0, 0);
  const core::Image img = render::render_plant(p, o);
  int blue = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* px = img.pixel(x, y);
      if (px[3] == 255 && px[2] > px[0] + 40 && px[2] > px[1] + 30) ++blue;
    }
  EXPECT_GT(blue, 200);
  // The top of a box (facing the key light and sky) is brighter than its bottom seen from below.
  render::RenderOptions top, bottom;
  top.width = bottom.width = top.height = bottom.height = 32;
  top.elevation = 80;
  bottom.elevation = -80;
  const flower::Plant b = one_box(Vec4(0.7, 0.7, 0.7, 1));
  EXPECT_GT(render::render_plant(b, top).pixel(16, 16)[1], render::render_plant(b, bottom).pixel(16, 16)[1] + 20);
}

TEST(Render, BadOptionsAreNamed) {
  render::RenderOptions o;
  o.width = 3;
  try {
    render::render_plant(one_box(Vec4(1, 1, 1, 1)), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("width"), std::string::npos);
  }
  EXPECT_THROW(render::render_plant(flower::Plant{}, {}), InputError);
  EXPECT_THROW(render::parse_color("red"), InputError);
  EXPECT_THROW(render::parse_color("#12345g"), InputError);
  EXPECT_EQ(render::parse_color("none")[3], 0.0);
}

TEST(Render, ProgressCountsRowsAndCancelStops) {
  const flower::Plant p = test::small_plant();
  render::RenderOptions o;
  o.width = o.height = 64;
  o.ao_samples = 2;
  std::vector<double> seen;
  o.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  const core::Image with = render::render_plant(p, o);
  EXPECT_EQ(seen.size(), 64u);  // one report a row
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  o.progress = {};
  EXPECT_EQ(render::render_plant(p, o).rgba, with.rgba);  // watching changes nothing
  o.progress = [](double f) { return f < 0.25; };
  EXPECT_THROW(render::render_plant(p, o), core::Cancelled);
}
