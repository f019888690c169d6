#include "procedural/impostor.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "core/error.h"
#include "render/render.h"

namespace anthesis::procedural {

using core::Vec2;
using core::Vec3;
using core::Vec4;

namespace {

/// One card: the view it is baked from and where it stands.
struct Card {
  Vec3 right, up, toward;  ///< the view's frame; the card faces `toward`
  Vec3 centre;
  double width = 0.0, height = 0.0;  ///< metres the tile covers (at least the box's extent)
  int pixels_x = 0, pixels_y = 0;
  int atlas_x = 0;                   ///< the tile's left column in the atlas (inside its border)
  core::Image albedo, normal;
};

constexpr int kBorder = 1;  ///< transparent texels about each tile, so filtering never mixes tiles

/// The card of a view over `extent_x` x `extent_y` metres, `resolution` texels on the longer side.
Card plan_card(const Vec3& right, const Vec3& up, const Vec3& centre, double extent_x, double extent_y, int resolution) {
  Card c;
  c.right = right;
  c.up = up;
  c.toward = right.cross(up);
  c.centre = centre;
  const double pitch = std::max({extent_x, extent_y, 1e-9}) / resolution;
  // The renderer wants at least 16 texels a side; a thin view covers a little more than its box.
  c.pixels_x = std::max(16, static_cast<int>(std::ceil(extent_x / pitch - 1e-9)));
  c.pixels_y = std::max(16, static_cast<int>(std::ceil(extent_y / pitch - 1e-9)));
  c.width = c.pixels_x * pitch;
  c.height = c.pixels_y * pitch;
  return c;
}

/// Bakes the card's albedo (coverage as alpha) and its tangent-space normals.
void bake(const flower::Plant& plant, double reach, const ImpostorOptions& opt, Card& c) {
  core::Camera cam;
  cam.projection = core::Projection::Orthographic;
  cam.forward = -c.toward;
  cam.right = c.right;
  cam.up = c.up;
  cam.eye = c.centre + c.toward * reach;
  cam.half_height = c.height / 2.0;
  render::RenderOptions ro;
  ro.width = c.pixels_x;
  ro.height = c.pixels_y;
  ro.camera = &cam;
  ro.flat = true;  // albedo: the engine lights the card through its normal map
  ro.background = Vec4(0, 0, 0, 0);
  ro.antialias = opt.antialias;
  ro.jitter = false;
  ro.record_normals = true;
  render::RenderOutput out = render::render_plant_output(plant, ro);
  c.albedo = std::move(out.image);
  c.normal = core::Image(c.pixels_x, c.pixels_y);
  for (int y = 0; y < c.pixels_y; ++y)
    for (int x = 0; x < c.pixels_x; ++x) {
      const Vec3& n = out.normal[static_cast<size_t>(y) * c.pixels_x + x];
      // glTF: +X along u (right), +Y toward the top of the image (up), +Z out of the card.
      const Vec3 t = n.squaredNorm() > 0 ? Vec3(n.dot(c.right), n.dot(c.up), std::max(0.0, n.dot(c.toward))) : Vec3(0, 0, 1);
      uint8_t* p = c.normal.pixel(x, y);
      for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(std::lround(std::clamp(0.5 + 0.5 * t[k], 0.0, 1.0) * 255.0));
      p[3] = 255;
    }
}

/// Colour spread from covered texels into cut-away ones next to them (alpha left 0), so
/// filtering and mipmaps do not draw a dark fringe about the flower.
void bleed(core::Image& img, int passes) {
  for (int pass = 0; pass < passes; ++pass) {
    core::Image next = img;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const uint8_t* self = img.pixel(x, y);
        if (self[3] != 0 || self[0] + self[1] + self[2] > 0) continue;  // covered, or filled already
        int sum[3] = {0, 0, 0}, n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int sx = x + dx, sy = y + dy;
            if (sx < 0 || sy < 0 || sx >= img.width || sy >= img.height) continue;
            const uint8_t* q = img.pixel(sx, sy);
            if (q[3] == 0 && q[0] + q[1] + q[2] == 0) continue;
            for (int k = 0; k < 3; ++k) sum[k] += q[k];
            ++n;
          }
        if (n == 0) continue;
        uint8_t* p = next.pixel(x, y);
        for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(sum[k] / n);
      }
    img = std::move(next);
  }
}

}  // namespace

flower::Plant make_impostor(const flower::Plant& plant, const ImpostorOptions& opt) {
  if (opt.resolution < 16 || opt.resolution > 2048)
    throw InputError("impostor: resolution " + std::to_string(opt.resolution) + " is outside [16, 2048]");
  if (!(opt.alpha_cutoff > 0.0 && opt.alpha_cutoff < 1.0))
    throw InputError("impostor: alpha cutoff " + std::to_string(opt.alpha_cutoff) + " is outside (0, 1)");
  if (opt.antialias < 1 || opt.antialias > 8) throw InputError("impostor: antialias " + std::to_string(opt.antialias) + " is outside [1, 8]");
  const core::Bounds box = plant.bounds();
  if (box.empty() || !(box.diagonal() > 0.0)) throw InputError("impostor: plant '" + plant.name + "' has no extent to draw");
  // The level card stands at the height of the flowers (what a camera above sees first).
  core::Bounds heads;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const auto k = plant.organs[i].kind;
    if (k != flower::OrganKind::Stem && k != flower::OrganKind::Leaf && !plant.organs[i].mesh.empty()) heads.add(plant.world_mesh(i).bounds());
  }
  const Vec3 c = box.center(), e = box.extent();
  const double head_y = heads.empty() ? c.y() : heads.center().y();
  std::array<Card, 3> cards = {
      plan_card(Vec3::UnitX(), Vec3::UnitY(), c, e.x(), e.y(), opt.resolution),             // front, from +Z
      plan_card(-Vec3::UnitZ(), Vec3::UnitY(), c, e.z(), e.y(), opt.resolution),            // side, from +X
      plan_card(Vec3::UnitX(), -Vec3::UnitZ(), Vec3(c.x(), head_y, c.z()), e.x(), e.z(), opt.resolution)};  // top
  tbb::parallel_for(0, 3, [&](int k) { bake(plant, box.diagonal(), opt, cards[static_cast<size_t>(k)]); });

  // One atlas, the tiles side by side, each in a transparent border.
  int atlas_w = 0, atlas_h = 0;
  for (Card& card : cards) {
    card.atlas_x = atlas_w + kBorder;
    atlas_w += card.pixels_x + 2 * kBorder;
    atlas_h = std::max(atlas_h, card.pixels_y + 2 * kBorder);
  }
  auto albedo = std::make_shared<core::Image>(atlas_w, atlas_h);
  auto normal = std::make_shared<core::Image>(atlas_w, atlas_h, Vec4(0.5, 0.5, 1.0, 1.0));
  flower::Organ o;
  o.kind = flower::OrganKind::Other;
  for (const Card& card : cards) {
    for (int y = 0; y < card.pixels_y; ++y)
      for (int x = 0; x < card.pixels_x; ++x) {
        std::copy_n(card.albedo.pixel(x, y), 4, albedo->pixel(card.atlas_x + x, kBorder + y));
        std::copy_n(card.normal.pixel(x, y), 4, normal->pixel(card.atlas_x + x, kBorder + y));
      }
    const int base = static_cast<int>(o.mesh.positions.size());
    const double u0 = static_cast<double>(card.atlas_x) / atlas_w, u1 = static_cast<double>(card.atlas_x + card.pixels_x) / atlas_w;
    const double v0 = static_cast<double>(kBorder) / atlas_h, v1 = static_cast<double>(kBorder + card.pixels_y) / atlas_h;
    const Vec3 hx = card.right * card.width / 2.0, hy = card.up * card.height / 2.0;
    // Bottom left, bottom right, top right, top left: counter-clockwise seen from `toward`.
    o.mesh.positions.insert(o.mesh.positions.end(), {card.centre - hx - hy, card.centre + hx - hy, card.centre + hx + hy, card.centre - hx + hy});
    o.mesh.uvs.insert(o.mesh.uvs.end(), {Vec2(u0, v1), Vec2(u1, v1), Vec2(u1, v0), Vec2(u0, v0)});
    o.mesh.normals.insert(o.mesh.normals.end(), 4, card.toward);
    o.mesh.triangles.push_back({base, base + 1, base + 2});
    o.mesh.triangles.push_back({base, base + 2, base + 3});
  }
  bleed(*albedo, 3);
  o.material.base_color = Vec4(1, 1, 1, 1);
  o.material.roughness = 0.8;
  o.material.double_sided = true;
  o.material.alpha_cutoff = opt.alpha_cutoff;
  o.material.texture = std::move(albedo);
  o.material.normal_texture = std::move(normal);
  o.attributes["impostor"] = true;
  o.attributes["source_name"] = plant.name;
  flower::Plant out;
  out.name = plant.name + ".impostor";
  out.add(std::move(o));
  return out;
}

}  // namespace anthesis::procedural
