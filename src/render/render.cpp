#include "render/render.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/polyline.h"
#include "core/random.h"
#include "render/raycast.h"

namespace anthesis::render {

using core::Vec3;
using core::Vec4;

namespace {

struct Geometry {
  const core::TriangleMesh& mesh;  ///< world coordinates, held by the ray caster's list
  const flower::Organ* organ;
};

/// Cosine-weighted direction about n.
/// Cosine-weighted direction about n from a point (u1, u2) of the unit square.
Vec3 cosine_sample(const Vec3& n, double u1, double u2) {
  const double r = std::sqrt(u1), a = 2.0 * core::kPi * u2;
  const Vec3 t = core::any_perpendicular(n);
  const Vec3 b = n.cross(t);
  return (r * std::cos(a) * t + r * std::sin(a) * b + std::sqrt(std::max(0.0, 1.0 - u1)) * n).normalized();
}

/// Point i of n of a Fibonacci lattice shifted by (r1, r2) (Cranley-Patterson rotation): a few
/// rays cover the hemisphere evenly, with a different shift a sample, so the noise is fine.
void lattice(int i, int n, double r1, double r2, double& u1, double& u2) {
  const double golden = 0.6180339887498949;
  u1 = std::fmod((i + 0.5) / n + r1, 1.0);
  u2 = std::fmod(i * golden + r2, 1.0);
}

/// ACES filmic curve (Narkowicz 2015 fit).
double tonemap(double x) {
  x *= 0.8;
  return std::clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

void check_options(const RenderOptions& o) {
  auto range = [](const char* name, double v, double lo, double hi) { core::require_range(std::string("render: ") + name, v, lo, hi); };
  range("width", o.width, 16, 8192);
  range("height", o.height, 16, 8192);
  range("elevation", o.elevation, -90, 90);
  range("azimuth", o.azimuth, -3600, 3600);
  range("fov", o.fov, 1, 120);
  range("margin", o.margin, 1, 10);
  range("antialias", o.antialias, 1, 8);
  range("ao_samples", o.ao_samples, 0, 256);
  range("shadow_samples", o.shadow_samples, 1, 64);
  range("id_layers", o.id_layers, 0, 16);
}

}  // namespace

core::Vec2 Camera::project(const Vec3& p) const {
  const double aspect = static_cast<double>(width) / height;
  double fx = 0, fy = 0;
  if (projection == Projection::Perspective) {
    const Vec3 q = p - eye;
    const double z = q.dot(forward);
    fx = q.dot(right) / (z * half_height * aspect);
    fy = q.dot(up) / (z * half_height);
  } else {
    const Vec3 q = p - eye;
    fx = q.dot(right) / (half_height * aspect);
    fy = q.dot(up) / half_height;
  }
  return core::Vec2((fx + 1.0) / 2.0 * width, (1.0 - fy) / 2.0 * height);
}

void Camera::ray(double x, double y, Vec3& origin, Vec3& direction) const {
  const double aspect = static_cast<double>(width) / height;
  const double fx = x / width * 2.0 - 1.0, fy = 1.0 - y / height * 2.0;
  if (projection == Projection::Perspective) {
    origin = eye;
    direction = (forward + right * fx * half_height * aspect + up * fy * half_height).normalized();
  } else {
    origin = eye + right * fx * half_height * aspect + up * fy * half_height;
    direction = forward;
  }
}

core::Image render_plant(const flower::Plant& plant, const RenderOptions& opt) { return render_plant_output(plant, opt).image; }

RenderOutput render_plant_output(const flower::Plant& plant, const RenderOptions& opt) {
  check_options(opt);
  plant.check();
  // One world mesh an organ with triangles, shared by the ray caster and the shading.
  std::vector<core::TriangleMesh> meshes;
  std::vector<int> organ_of;  // geometry -> organ index
  core::Bounds bounds;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    if (plant.organs[i].mesh.empty()) continue;
    organ_of.push_back(i);
    meshes.push_back(plant.world_mesh(i));
    if (!meshes.back().has_normals()) meshes.back().compute_normals();
    bounds.add(meshes.back().bounds());
  }
  if (meshes.empty()) throw InputError("render: the plant has no triangles to draw");
  std::vector<Geometry> geoms;
  for (size_t n = 0; n < meshes.size(); ++n) geoms.push_back({meshes[n], &plant.organs[static_cast<size_t>(organ_of[n])]});
  const RayCaster scene(meshes);

  // Camera basis: d points from the plant toward the eye.
  const double az = core::deg_to_rad(opt.azimuth), el = core::deg_to_rad(opt.elevation);
  const Vec3 d(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const Vec3 fwd = -d;
  // Straight down (or up) the azimuth still says which way is right.
  const Vec3 right = std::abs(std::sin(el)) > 0.9999 ? Vec3(std::cos(az), 0.0, -std::sin(az)) : Vec3(fwd.cross(Vec3::UnitY()).normalized());
  const Vec3 up = right.cross(fwd);
  // Tight fit: project every vertex onto the image plane.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, z1 = -1e300;
  auto framed = [&](const Geometry& g) {
    const auto k = g.organ->kind;
    return !opt.frame_flowers || (k != flower::OrganKind::Stem && k != flower::OrganKind::Leaf);
  };
  core::Bounds frame_bounds;
  for (const Geometry& g : geoms)
    if (framed(g)) frame_bounds.add(g.mesh.bounds());
  if (frame_bounds.empty()) frame_bounds = bounds;
  for (const Geometry& g : geoms) {
    if (!framed(g)) continue;
    for (const Vec3& p : g.mesh.positions) {
      const Vec3 q = p - frame_bounds.center();
      x0 = std::min(x0, q.dot(right));
      x1 = std::max(x1, q.dot(right));
      y0 = std::min(y0, q.dot(up));
      y1 = std::max(y1, q.dot(up));
      z1 = std::max(z1, q.dot(d));
    }
  }
  const double aspect = static_cast<double>(opt.width) / opt.height;
  const double half_h = std::max({(y1 - y0) / 2.0, (x1 - x0) / 2.0 / aspect, 1e-9}) * opt.margin;
  const Vec3 look = frame_bounds.center() + right * (x0 + x1) / 2.0 + up * (y0 + y1) / 2.0;
  const double tan_half = std::tan(core::deg_to_rad(opt.fov) / 2.0);
  const double scene_radius = std::max(bounds.diagonal() / 2.0, 1e-9);
  // Perspective: the frame fits at the plane through the nearest point of the plant.
  const double dist = half_h / tan_half + z1;
  const Vec3 eye = look + d * (opt.projection == Projection::Perspective ? dist : z1 + scene_radius);
  const double tfar_primary = 1e30;

  const Vec3 key = (-0.45 * right + 0.85 * up + 0.55 * d).normalized();
  const Vec3 key_t = core::any_perpendicular(key), key_b = key.cross(key_t);
  const double ao_dist = 0.3 * scene_radius;
  const double eps = 1e-5 * scene_radius;

  RenderOutput out_all;
  Camera& cam = out_all.camera;
  cam.projection = opt.projection;
  cam.eye = eye;
  cam.forward = fwd;
  cam.right = right;
  cam.up = up;
  cam.half_height = opt.projection == Projection::Perspective ? tan_half : half_h;
  cam.width = opt.width;
  cam.height = opt.height;
  const size_t pixels = static_cast<size_t>(opt.width) * static_cast<size_t>(opt.height);
  out_all.organ.assign(pixels, -1);
  out_all.layers.assign(pixels * static_cast<size_t>(opt.id_layers), -1);
  core::Image& img = out_all.image;
  img = core::Image(opt.width, opt.height);
  const bool transparent = opt.background[3] <= 0.0;
  Vec3 bg_lin;
  for (int k = 0; k < 3; ++k) bg_lin[k] = core::srgb_to_linear(opt.background[k]);
  const int aa = opt.antialias;

  tbb::parallel_for(0, opt.height, [&](int py) {
    for (int px = 0; px < opt.width; ++px) {
      core::Random rng(opt.seed, static_cast<uint64_t>(py) * opt.width + px);
      // What the pixel's centre ray meets: the first organ, and every organ behind it.
      {
        Vec3 o, dir;
        cam.ray(px + 0.5, py + 0.5, o, dir);
        const size_t at = static_cast<size_t>(py) * opt.width + px;
        double t0 = 0.0;
        int found = 0;
        for (int guard = 0; guard < 64; ++guard) {
          const RayHit rh = scene.intersect(o + dir * t0, dir, tfar_primary);
          if (!rh.hit) break;
          const int organ = organ_of[static_cast<size_t>(rh.mesh)];
          if (guard == 0) out_all.organ[at] = organ;
          if (found >= opt.id_layers) break;
          bool seen = false;
          for (int l = 0; l < found; ++l) seen = seen || out_all.layers[at * opt.id_layers + l] == organ;
          if (!seen) out_all.layers[at * static_cast<size_t>(opt.id_layers) + static_cast<size_t>(found++)] = organ;
          t0 += rh.t + eps;
        }
      }
      Vec3 sum = Vec3::Zero();
      double coverage = 0.0;
      for (int sy = 0; sy < aa; ++sy)
        for (int sx = 0; sx < aa; ++sx) {
          const double jx = opt.jitter ? rng.uniform() : 0.5, jy = opt.jitter ? rng.uniform() : 0.5;
          Vec3 origin, dir;
          cam.ray(px + (sx + jx) / aa, py + (sy + jy) / aa, origin, dir);
          const RayHit rh = scene.intersect(origin, dir, tfar_primary);
          if (!rh.hit) {
            if (!transparent) sum += bg_lin;
            continue;
          }
          coverage += 1.0;
          const Geometry& g = geoms[static_cast<size_t>(rh.mesh)];
          const core::Triangle& tri = g.mesh.triangles[static_cast<size_t>(rh.triangle)];
          const double bu = rh.u, bv = rh.v, bw = 1.0 - bu - bv;
          Vec3 n = (bw * g.mesh.normals[tri[0]] + bu * g.mesh.normals[tri[1]] + bv * g.mesh.normals[tri[2]]);
          Vec3 ng = rh.normal.norm() > 0 ? rh.normal : n;
          if (n.norm() < 1e-12) n = ng;
          n.normalize();
          if (ng.dot(dir) > 0) ng = -ng;  // seen from this side
          if (n.dot(ng) < 0) n = -n;
          const flower::Material& mat = g.organ->material;
          Vec3 base = mat.base_color.head<3>();
          if (g.mesh.has_colors())
            base = base.cwiseProduct((bw * g.mesh.colors[tri[0]] + bu * g.mesh.colors[tri[1]] + bv * g.mesh.colors[tri[2]]).head<3>());
          if (mat.texture && g.mesh.has_uvs()) {
            const core::Vec2 uv = bw * g.mesh.uvs[tri[0]] + bu * g.mesh.uvs[tri[1]] + bv * g.mesh.uvs[tri[2]];
            const Vec4 t = mat.texture->sample(uv.x(), uv.y());
            for (int k = 0; k < 3; ++k) base[k] *= core::srgb_to_linear(t[k]);
          }
          if (opt.flat) {
            sum += base;
            continue;
          }
          const Vec3 p = origin + dir * rh.t + ng * eps;
          // Smooth normals on coarse facets light parts that the facets themselves shadow
          // (the shadow terminator problem): secondary rays skip the first part of a facet's size.
          const double bias = 0.4 * std::sqrt(g.mesh.triangle_area(rh.triangle));
          // Key light with soft shadows.
          double vis = 0.0;
          const double ndl = n.dot(key);
          for (int s = 0; s < opt.shadow_samples; ++s) {
            const double r = 0.06 * std::sqrt(rng.uniform()), a = 2.0 * core::kPi * rng.uniform();
            const Vec3 l = (key + r * std::cos(a) * key_t + r * std::sin(a) * key_b).normalized();
            const Vec3 po = ng.dot(l) >= 0 ? p : Vec3(p - 2.0 * ng * eps);
            vis += scene.occluded(po, l, 1e30, bias) ? 0.0 : 1.0;
          }
          vis /= opt.shadow_samples;
          // Sky light with ambient occlusion: brighter from above.
          double sky = 0.0;
          if (opt.ao_samples > 0) {
            const double r1 = rng.uniform(), r2 = rng.uniform();
            for (int s = 0; s < opt.ao_samples; ++s) {
              double u1, u2;
              lattice(s, opt.ao_samples, r1, r2, u1, u2);
              Vec3 l = cosine_sample(n, u1, u2);
              // Rays about the shading normal may dip below the true surface: mirror them up.
              if (l.dot(ng) < 0) l -= 2.0 * l.dot(ng) * ng;
              if (!scene.occluded(p, l, ao_dist, bias)) sky += 0.55 + 0.45 * l.y();
            }
            sky /= opt.ao_samples;
          } else {
            sky = 0.55 + 0.45 * n.y();
          }
          const bool sheet = mat.double_sided;
          const double diffuse = std::max(0.0, ndl) * vis;
          // Thin sheets let some light through from behind (petals glow against the light).
          const double through = sheet ? 0.35 * std::max(0.0, -ndl) * vis : 0.0;
          const Vec3 h = (key - dir).normalized();
          const double shin = 2.0 + 60.0 * (1.0 - mat.roughness) * (1.0 - mat.roughness);
          const double spec = ndl > 0 ? 0.12 * (1.0 - mat.roughness) * std::pow(std::max(0.0, n.dot(h)), shin) * vis : 0.0;
          const Vec3 c = base * (2.3 * diffuse + 2.3 * through + 0.95 * sky) + Vec3::Constant(spec);
          sum += Vec3(tonemap(c.x()), tonemap(c.y()), tonemap(c.z()));
        }
      // Tone-mapped per sample, so edges average what is displayed.
      const double samples = aa * aa;
      Vec4 out = opt.background;
      if (transparent) {
        if (coverage > 0)
          for (int k = 0; k < 3; ++k) out[k] = core::linear_to_srgb(sum[k] / coverage);
        out[3] = coverage / samples;
      } else if (coverage > 0) {
        for (int k = 0; k < 3; ++k) out[k] = core::linear_to_srgb(sum[k] / samples);
      }
      img.set(px, py, out);
    }
  });
  return out_all;
}

Vec4 parse_color(const std::string& text) {
  if (text == "none" || text == "transparent") return Vec4(0, 0, 0, 0);
  auto hex = [&](size_t i) {
    const std::string h = text.substr(i, 2);
    char* end = nullptr;
    const long v = std::strtol(h.c_str(), &end, 16);
    if (end != h.c_str() + 2) throw InputError("colour '" + text + "' is not #rrggbb, #rrggbbaa or none");
    return v / 255.0;
  };
  if ((text.size() == 7 || text.size() == 9) && text[0] == '#')
    return Vec4(hex(1), hex(3), hex(5), text.size() == 9 ? hex(7) : 1.0);
  throw InputError("colour '" + text + "' is not #rrggbb, #rrggbbaa or none");
}

}  // namespace anthesis::render
