#include "render/render.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/polyline.h"
#include "core/random.h"
#include "core/raycast.h"

namespace anthesis::render {

using core::Vec3;
using core::Vec4;
using core::RayCaster;
using core::RayHit;

namespace {

struct Geometry {
  const core::TriangleMesh& mesh;  ///< world coordinates, held by the ray caster's list
  const flower::Organ* organ;
};

/// Cosine-weighted direction about n, in the frame (t, b, n), from a point (u1, u2) of the unit
/// square.
Vec3 cosine_sample(const Vec3& n, const Vec3& t, const Vec3& b, double u1, double u2) {
  const double r = std::sqrt(u1), a = 2.0 * core::kPi * u2;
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


}  // namespace

core::Image render_plant(const flower::Plant& plant, const RenderOptions& opt) { return render_plant_output(plant, opt).image; }

namespace {

/// The plant's organs with triangles, in world coordinates, for the ray caster and the shading.
struct Scene {
  std::vector<core::TriangleMesh> meshes;
  std::vector<int> organ_of;  ///< mesh -> organ index
  std::vector<Geometry> geoms;
  core::Bounds bounds;
};

Scene world_scene(const flower::Plant& plant) {
  Scene sc;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    if (plant.organs[i].mesh.empty()) continue;
    sc.organ_of.push_back(i);
    sc.meshes.push_back(plant.world_mesh(i));
    if (!sc.meshes.back().has_normals()) sc.meshes.back().compute_normals();
    sc.bounds.add(sc.meshes.back().bounds());
  }
  if (sc.meshes.empty()) throw InputError("render: the plant has no triangles to draw");
  for (size_t n = 0; n < sc.meshes.size(); ++n) sc.geoms.push_back({sc.meshes[n], &plant.organs[static_cast<size_t>(sc.organ_of[n])]});
  return sc;
}

/// The camera framing the plant (or its flowers) tightly, and what the lighting derives from it.
struct Frame {
  Camera cam;
  Vec3 toward_eye;            ///< unit, from the plant toward the eye
  double scene_radius = 0.0;  ///< half the diagonal of every organ's box
};

Frame frame_scene(const Scene& sc, const RenderOptions& opt) {
  if (opt.camera) {  // the caller's camera
    Frame f;
    f.cam = *opt.camera;
    f.cam.width = opt.width;
    f.cam.height = opt.height;
    f.toward_eye = -f.cam.forward.normalized();
    f.scene_radius = std::max(sc.bounds.diagonal() / 2.0, 1e-9);
    return f;
  }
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
  for (const Geometry& g : sc.geoms)
    if (framed(g)) frame_bounds.add(g.mesh.bounds());
  if (frame_bounds.empty()) frame_bounds = sc.bounds;
  for (const Geometry& g : sc.geoms) {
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
  Vec3 look = frame_bounds.center() + right * (x0 + x1) / 2.0 + up * (y0 + y1) / 2.0;
  double fit_h = half_h;
  if (opt.has_target) {  // the same extent, centred on the target
    const Vec3 shift = opt.target - look;
    fit_h = half_h + std::max(std::abs(shift.dot(up)), std::abs(shift.dot(right)) / aspect) * opt.margin;
    look = opt.target;
  }
  fit_h /= opt.zoom;
  const double tan_half = std::tan(core::deg_to_rad(opt.fov) / 2.0);
  Frame f;
  f.toward_eye = d;
  f.scene_radius = std::max(sc.bounds.diagonal() / 2.0, 1e-9);
  // Perspective: the frame fits at the plane through the nearest point of the plant.
  const double dist = fit_h / tan_half + z1;
  Camera& cam = f.cam;
  cam.projection = opt.projection;
  cam.eye = look + d * (opt.projection == Projection::Perspective ? dist : z1 + f.scene_radius);
  cam.forward = fwd;
  cam.right = right;
  cam.up = up;
  cam.half_height = opt.projection == Projection::Perspective ? tan_half : fit_h;
  // Framing the flowers, a leaf or stem between them and the eye would hide them: the near
  // plane lies just in front of the nearest flower (a close-up photograph's depth of field
  // does the same), so nothing nearer is seen.
  if (opt.frame_flowers) cam.near = 0.9 * (opt.projection == Projection::Perspective ? dist - z1 : f.scene_radius);
  cam.width = opt.width;
  cam.height = opt.height;
  return f;
}

constexpr double kFar = 1e30;  ///< primary rays reach this far

/// The shading normal n and the geometric normal ng of a hit, both turned toward the ray's
/// origin (a sheet is seen from either side).
void hit_normals(const Geometry& g, const RayHit& rh, const Vec3& dir, Vec3& n, Vec3& ng) {
  const core::Triangle& tri = g.mesh.triangles[static_cast<size_t>(rh.triangle)];
  const double bu = rh.u, bv = rh.v, bw = 1.0 - bu - bv;
  n = (bw * g.mesh.normals[tri[0]] + bu * g.mesh.normals[tri[1]] + bv * g.mesh.normals[tri[2]]);
  ng = rh.normal.norm() > 0 ? rh.normal : n;
  if (n.norm() < 1e-12) n = ng;
  n.normalize();
  if (ng.dot(dir) > 0) ng = -ng;  // seen from this side
  if (n.dot(ng) < 0) n = -n;
}

/// True when the hit lies where its material's alpha mask cuts the surface away.
bool cut_away(const Scene& sc, const RayHit& rh) {
  const Geometry& g = sc.geoms[static_cast<size_t>(rh.mesh)];
  const flower::Material& m = g.organ->material;
  if (m.alpha_cutoff <= 0.0 || !m.texture || !g.mesh.has_uvs()) return false;
  const core::Triangle& tri = g.mesh.triangles[static_cast<size_t>(rh.triangle)];
  const core::Vec2 uv = (1.0 - rh.u - rh.v) * g.mesh.uvs[tri[0]] + rh.u * g.mesh.uvs[tri[1]] + rh.v * g.mesh.uvs[tri[2]];
  return m.texture->sample(uv.x(), uv.y())[3] < m.alpha_cutoff;
}

/// The first hit along the ray past tnear that its material's alpha mask keeps.
RayHit visible_hit(const Scene& sc, const RayCaster& caster, const Vec3& origin, const Vec3& dir, double tnear, double eps) {
  for (int guard = 0; guard < 32; ++guard) {
    const RayHit rh = caster.intersect(origin, dir, kFar, tnear);
    if (!rh.hit || !cut_away(sc, rh)) return rh;
    tnear = rh.t + eps;
  }
  return {};
}

/// A key light with soft shadows, a sky with ambient occlusion, light through thin sheets and
/// a little specular, tone-mapped; or the flat base colour.
class Shader {
 public:
  /// `caster` holds what casts shadows (alpha-masked cards do not).
  Shader(const Scene& sc, const RayCaster& caster, const Frame& f, const RenderOptions& opt)
      : sc_(sc), caster_(caster), opt_(opt) {
    const Vec3& right = f.cam.right;
    const Vec3& up = f.cam.up;
    key_ = (-0.45 * right + 0.85 * up + 0.55 * f.toward_eye).normalized();
    key_t_ = core::any_perpendicular(key_);
    key_b_ = key_.cross(key_t_);
    ao_dist_ = 0.3 * f.scene_radius;
    eps_ = 1e-5 * f.scene_radius;
  }
  double eps() const { return eps_; }

  /// The displayed colour (linear, tone-mapped per sample) of the hit of the ray origin + t dir.
  Vec3 shade(const RayHit& rh, const Vec3& origin, const Vec3& dir, core::Random& rng) const {
    const Geometry& g = sc_.geoms[static_cast<size_t>(rh.mesh)];
    const core::Triangle& tri = g.mesh.triangles[static_cast<size_t>(rh.triangle)];
    const double bu = rh.u, bv = rh.v, bw = 1.0 - bu - bv;
    Vec3 n, ng;
    hit_normals(g, rh, dir, n, ng);
    const flower::Material& mat = g.organ->material;
    Vec3 base = mat.base_color.head<3>();
    if (g.mesh.has_colors())
      base = base.cwiseProduct((bw * g.mesh.colors[tri[0]] + bu * g.mesh.colors[tri[1]] + bv * g.mesh.colors[tri[2]]).head<3>());
    if (mat.texture && g.mesh.has_uvs()) {
      const core::Vec2 uv = bw * g.mesh.uvs[tri[0]] + bu * g.mesh.uvs[tri[1]] + bv * g.mesh.uvs[tri[2]];
      const Vec4 t = mat.texture->sample(uv.x(), uv.y());
      for (int k = 0; k < 3; ++k) base[k] *= core::srgb_to_linear(t[k]);
    }
    if (opt_.flat) return base;
    const Vec3 p = origin + dir * rh.t + ng * eps_;
    // Smooth normals on coarse facets light parts that the facets themselves shadow
    // (the shadow terminator problem): secondary rays skip the first part of a facet's size.
    const double bias = 0.4 * std::sqrt(g.mesh.triangle_area(rh.triangle));
    const double ndl = n.dot(key_);
    const double vis = key_visibility(p, ng, bias, rng);
    const double sky = sky_light(p, n, ng, bias, rng);
    const bool sheet = mat.double_sided;
    const double diffuse = std::max(0.0, ndl) * vis;
    // Thin sheets let some light through from behind (petals glow against the light).
    const double through = sheet ? 0.35 * std::max(0.0, -ndl) * vis : 0.0;
    const Vec3 h = (key_ - dir).normalized();
    const double shin = 2.0 + 60.0 * (1.0 - mat.roughness) * (1.0 - mat.roughness);
    const double spec = ndl > 0 ? 0.12 * (1.0 - mat.roughness) * std::pow(std::max(0.0, n.dot(h)), shin) * vis : 0.0;
    const Vec3 c = base * (2.3 * diffuse + 2.3 * through + 0.95 * sky) + Vec3::Constant(spec);
    return Vec3(tonemap(c.x()), tonemap(c.y()), tonemap(c.z()));
  }

 private:
  /// The key light's soft shadow: the fraction of rays toward a small disc of it that escape.
  double key_visibility(const Vec3& p, const Vec3& ng, double bias, core::Random& rng) const {
    double vis = 0.0;
    for (int s = 0; s < opt_.shadow_samples; ++s) {
      const double r = 0.06 * std::sqrt(rng.uniform()), a = 2.0 * core::kPi * rng.uniform();
      const Vec3 l = (key_ + r * std::cos(a) * key_t_ + r * std::sin(a) * key_b_).normalized();
      const Vec3 po = ng.dot(l) >= 0 ? p : Vec3(p - 2.0 * ng * eps_);
      vis += caster_.occluded(po, l, 1e30, bias) ? 0.0 : 1.0;
    }
    return vis / opt_.shadow_samples;
  }

  /// Sky light with ambient occlusion: brighter from above.
  double sky_light(const Vec3& p, const Vec3& n, const Vec3& ng, double bias, core::Random& rng) const {
    if (opt_.ao_samples <= 0) return 0.55 + 0.45 * n.y();
    double sky = 0.0;
    const double r1 = rng.uniform(), r2 = rng.uniform();
    const Vec3 t = core::any_perpendicular(n), b = n.cross(t);
    for (int s = 0; s < opt_.ao_samples; ++s) {
      double u1, u2;
      lattice(s, opt_.ao_samples, r1, r2, u1, u2);
      Vec3 l = cosine_sample(n, t, b, u1, u2);
      // Rays about the shading normal may dip below the true surface: mirror them up.
      if (l.dot(ng) < 0) l -= 2.0 * l.dot(ng) * ng;
      if (!caster_.occluded(p, l, ao_dist_, bias)) sky += 0.55 + 0.45 * l.y();
    }
    return sky / opt_.ao_samples;
  }

  const Scene& sc_;
  const RayCaster& caster_;
  const RenderOptions& opt_;
  Vec3 key_, key_t_, key_b_;
  double ao_dist_ = 0.0, eps_ = 0.0;
};

/// What the centre ray of pixel `at` meets: the first organ (and its normal, when asked), and
/// every organ behind it.
void record_organs(const Scene& sc, const RayCaster& caster, const Camera& cam, double eps, int id_layers, int px, int py,
                   RenderOutput& out) {
  Vec3 o, dir;
  cam.ray(px + 0.5, py + 0.5, o, dir);
  const size_t at = static_cast<size_t>(py) * cam.width + px;
  double t0 = cam.near_t(dir);
  int found = 0;
  for (int guard = 0; guard < 64; ++guard) {
    const RayHit rh = visible_hit(sc, caster, o + dir * t0, dir, 0.0, eps);
    if (!rh.hit) break;
    const int organ = sc.organ_of[static_cast<size_t>(rh.mesh)];
    if (guard == 0) out.organ[at] = organ;
    if (guard == 0 && !out.normal.empty()) {
      Vec3 n, ng;
      hit_normals(sc.geoms[static_cast<size_t>(rh.mesh)], rh, dir, n, ng);
      out.normal[at] = n;
    }
    if (found >= id_layers) break;
    bool seen = false;
    for (int l = 0; l < found; ++l) seen = seen || out.layers[at * id_layers + l] == organ;
    if (!seen) out.layers[at * static_cast<size_t>(id_layers) + static_cast<size_t>(found++)] = organ;
    t0 += rh.t + eps;
  }
}

}  // namespace

const core::OptionTable<RenderOptions>& render_option_table() {
  using O = RenderOptions;
  static const core::OptionTable<O> table = {
      {"width", &O::width, 16, 8192, "pixels", "Image width"},
      {"height", &O::height, 16, 8192, "pixels", "Image height"},
      {"azimuth", &O::azimuth, -3600, 3600, "degrees", "Camera azimuth about +Y"},
      {"elevation", &O::elevation, -90, 90, "degrees", "Camera elevation"},
      {"fov", &O::fov, 1, 120, "degrees", "Vertical field of view"},
      {"margin", &O::margin, 1, 10, "", "Frame size over the tight fit of the plant"},
      {"antialias", &O::antialias, 1, 8, "", "Rays per pixel along each axis"},
      {"ao_samples", &O::ao_samples, 0, 256, "", "Sky-light rays per sample"},
      {"shadow_samples", &O::shadow_samples, 1, 64, "", "Key-light rays per sample"},
      {"id_layers", &O::id_layers, 0, 16, "", "Organs recorded along each pixel's centre ray"},
      {"seed", &O::seed, 0, 0, "", "Sampling seed"},
      {"frame_flowers", &O::frame_flowers, 0, 0, "", "Fit the view to the flowers, not the stems and leaves"},
      {"zoom", &O::zoom, 0.05, 50.0, "", "Move in (> 1) or out (< 1) from the frame that fits"},
  };
  return table;
}

RenderOutput render_plant_output(const flower::Plant& plant, const RenderOptions& opt) {
  core::check_options(opt, render_option_table(), "render: ");
  plant.check();
  const Scene sc = world_scene(plant);
  const RayCaster caster(sc.meshes);
  // Alpha-masked cards (impostors) cast no shadows: their cut-away texels would shade as squares.
  std::unique_ptr<RayCaster> opaque;
  std::vector<bool> masked;
  for (const Geometry& g : sc.geoms) masked.push_back(g.organ->material.alpha_cutoff > 0.0);
  if (std::find(masked.begin(), masked.end(), true) != masked.end()) opaque = std::make_unique<RayCaster>(sc.meshes, masked);
  const Frame f = frame_scene(sc, opt);
  const Shader shader(sc, opaque ? *opaque : caster, f, opt);

  RenderOutput out_all;
  out_all.camera = f.cam;
  const Camera& cam = out_all.camera;
  const size_t pixels = static_cast<size_t>(opt.width) * static_cast<size_t>(opt.height);
  out_all.organ.assign(pixels, -1);
  out_all.layers.assign(pixels * static_cast<size_t>(opt.id_layers), -1);
  if (opt.record_normals) out_all.normal.assign(pixels, Vec3::Zero());
  core::Image& img = out_all.image;
  img = core::Image(opt.width, opt.height);
  const bool transparent = opt.background[3] <= 0.0;
  Vec3 bg_lin;
  for (int k = 0; k < 3; ++k) bg_lin[k] = core::srgb_to_linear(opt.background[k]);
  const int aa = opt.antialias;

  const core::Progress progress(opt.progress);
  std::atomic<int> rows{0};
  tbb::parallel_for(0, opt.height, [&](int py) {
    progress.check();
    for (int px = 0; px < opt.width; ++px) {
      core::Random rng(opt.seed, static_cast<uint64_t>(py) * opt.width + px);
      record_organs(sc, caster, cam, shader.eps(), opt.id_layers, px, py, out_all);
      Vec3 sum = Vec3::Zero();
      double coverage = 0.0;
      for (int sy = 0; sy < aa; ++sy)
        for (int sx = 0; sx < aa; ++sx) {
          const double jx = opt.jitter ? rng.uniform() : 0.5, jy = opt.jitter ? rng.uniform() : 0.5;
          Vec3 origin, dir;
          cam.ray(px + (sx + jx) / aa, py + (sy + jy) / aa, origin, dir);
          const RayHit rh = visible_hit(sc, caster, origin, dir, cam.near_t(dir), shader.eps());
          if (!rh.hit) {
            if (!transparent) sum += bg_lin;
            continue;
          }
          coverage += 1.0;
          sum += shader.shade(rh, origin, dir, rng);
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
    progress.report(static_cast<double>(++rows) / opt.height);
  });
  return out_all;
}

Vec4 contrasting_background(const flower::Plant& plant) {
  const RenderOptions defaults;
  // Mean luminance of the organs' colours (linear base colour times the texture's mean), by area.
  double lum = 0.0, area = 0.0;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const flower::Organ& o = plant.organs[static_cast<size_t>(i)];
    if (o.mesh.triangles.empty()) continue;
    const double a = plant.world_mesh(i).area();
    double l = 0.2126 * o.material.base_color[0] + 0.7152 * o.material.base_color[1] + 0.0722 * o.material.base_color[2];
    if (o.material.texture && !o.material.texture->empty()) {
      const Vec3 m = core::mean_color(*o.material.texture, true);
      l *= 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2];
    }
    lum += a * l;
    area += a;
  }
  if (area > 0.0 && lum / area > 0.35) return Vec4(0.36, 0.39, 0.42, 1.0);  // slate
  return defaults.background;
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
