#include "procedural/assembly.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "core/bspline.h"
#include "core/error.h"
#include "core/self_intersection.h"
#include "core/shapes.h"
#include "procedural/shaft.h"
#include "procedural/sheet.h"
#include "procedural/texture.h"

namespace anthesis::procedural {

using core::smoothstep;

using core::Quat;
using core::Vec2;
using core::Vec3;
using core::Vec4;
using flower::Organ;
using flower::OrganKind;

namespace {

Quat about(const Vec3& axis, double rad) { return Quat(Eigen::AngleAxisd(rad, axis)); }

/// Orientation of a sheet on a ring: turn by `azimuth` about the axis (+Y), then open by `open`
/// from it. The sheet's chord (+X) then points outward and up, its upper face (+Y) inward.
Quat ring_orientation(double azimuth, double open) {
  return about(Vec3::UnitY(), -azimuth) * about(Vec3::UnitZ(), 0.5 * core::kPi - open);
}

flower::Material material(const Vec3& c, double roughness, bool sheet, std::shared_ptr<const core::Image> tex = nullptr) {
  flower::Material m;
  m.base_color = tex ? Vec4(1, 1, 1, 1) : Vec4(c.x(), c.y(), c.z(), 1.0);
  m.roughness = roughness;
  m.double_sided = sheet;
  m.texture = std::move(tex);
  return m;
}

/// The vein of a petal in the open state: straight at central_curve 0.5, its tip turned by up
/// to 90 degrees toward the lower face (> 0.5) or the upper face (< 0.5).
VeinCurve open_vein(double length, double central_curve) {
  const double tip = -(central_curve - 0.5) * 2.0 * (0.5 * core::kPi);
  return VeinCurve::from_angles(length, [tip](double s) { return tip * std::pow(s, 1.6); });
}

/// The vein of a closed petal (Fig. 10), in the axial plane (r outward, h up) from the petal's
/// base at radius `base_r`: it leaves the base at the close angle from the axis, touches the
/// bud's maximum circle (radius `bud_r`) with a vertical tangent at fraction `bud_pos` of its
/// length, and turns in toward the axis at the tip. Two cubic Hermite arcs, scaled in height
/// until the vein has the petal's length.
std::vector<Vec2> bud_profile(double length, double base_r, double close, double bud_r, double bud_pos, double tip_frac = 0.12) {
  const double R = std::max(bud_r, base_r + 1e-6);
  const double tip_r = tip_frac * R, converge = core::deg_to_rad(65.0 * (1.0 - tip_frac));
  auto hermite = [](const Vec2& p0, const Vec2& t0, const Vec2& p1, const Vec2& t1, double t) {
    const double t2 = t * t, t3 = t2 * t;
    return Vec2((2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * t0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * t1);
  };
  const double ub = std::clamp(bud_pos, 0.05, 0.95);
  auto profile = [&](double k) {
    const Vec2 p0(base_r, 0.0), p1(R, ub * k), p2(tip_r, k);
    const double l1 = (p1 - p0).norm(), l2 = (p2 - p1).norm();
    const Vec2 t0 = l1 * Vec2(std::sin(close), std::cos(close)), t1a = l1 * Vec2(0, 1), t1b = l2 * Vec2(0, 1);
    const Vec2 t2 = l2 * Vec2(-std::sin(converge), std::cos(converge));
    std::vector<Vec2> pts;
    const int n = 48;
    for (int i = 0; i <= n; ++i) pts.push_back(hermite(p0, t0, p1, t1a, static_cast<double>(i) / n));
    for (int i = 1; i <= n; ++i) pts.push_back(hermite(p1, t1b, p2, t2, static_cast<double>(i) / n));
    return pts;
  };
  auto arc = [](const std::vector<Vec2>& pts) {
    double a = 0;
    for (size_t i = 1; i < pts.size(); ++i) a += (pts[i] - pts[i - 1]).norm();
    return a;
  };
  // The arc length grows with the height k: bisect for the petal's length.
  double lo = 0.0, hi = 2.0 * length;
  if (arc(profile(lo)) > length) return profile(lo);  // the petal is too short to reach the circle
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (arc(profile(mid)) < length ? lo : hi) = mid;
  }
  return profile(0.5 * (lo + hi));
}

/// The bud profile as a vein curve in the petal frame (X along the base-to-tip chord, Y toward
/// the axis), and the chord's angle from the axis (the closed direction d_a of Eq. 3).
VeinCurve bud_vein(const std::vector<Vec2>& prof, double& chord_angle) {
  const Vec2 c = (prof.back() - prof.front()).normalized();
  chord_angle = std::atan2(c.x(), c.y());
  const Vec2 inward(-c.y(), c.x());
  std::vector<Vec3> pts;
  for (const Vec2& q : prof) pts.emplace_back((q - prof.front()).dot(c), (q - prof.front()).dot(inward), 0.0);
  return VeinCurve::from_polyline(pts);
}

/// Radial distance of the profile at arc length s.
double profile_radius(const std::vector<Vec2>& prof, double s) {
  double acc = 0.0;
  for (size_t i = 1; i < prof.size(); ++i) {
    const double l = (prof[i] - prof[i - 1]).norm();
    if (acc + l >= s) return prof[i - 1].x() + (prof[i].x() - prof[i - 1].x()) * ((s - acc) / std::max(l, 1e-300));
    acc += l;
  }
  return prof.back().x();
}

/// A layer of identical petals (mesh and texture shared; size, angles and place per petal).
struct PetalLayer {
  core::TriangleMesh closed, open;  ///< in the petal frame: chord along +X
  core::Polyline closed_vein, open_vein;
  std::shared_ptr<const core::Image> texture;
};

struct PetalPlacement {
  int organ = -1;
  int layer = 0;
  double azimuth = 0, close = 0, open = 0;  ///< radians
};

struct Builder {
  const ParamSet& P;
  uint64_t seed;
  core::Random root;
  double u;  ///< metres per unit
  flower::Plant plant;
  std::vector<PetalLayer> layers;
  std::vector<PetalPlacement> petals;
  std::vector<PetalPlacement> sepals;  ///< layer unused
  int stem = -1, receptacle = -1;
  core::Polyline stem_axis;
  std::vector<double> stem_radii;
  double top_y = 0;    ///< receptacle top, receptacle frame
  double rim_r = 0;    ///< petal ring radius of layer 1

  Builder(const ParamSet& p, uint64_t s) : P(p), seed(s), root(s), u(p.num("flower.scale")) {}

  OutlineParams outline(const char* group, double size) const {
    const std::string g = group;
    OutlineParams o;
    o.length = P.num(g + ".length") * u * size;
    o.width = P.num(g + ".width") * u * size;
    o.control_points = P.integer(g + ".control_points");
    o.symmetric = P.flag(g + ".symmetry");
    o.widest_at = P.num(g + ".widest_at");
    o.base_width = P.num(g + ".base_width");
    o.tip_sharpness = P.num(g + ".tip_sharpness");
    if (g == "petal") o.jitter = P.num("petal.jitter");
    if (g == "leaf") {
      o.serrate = P.flag("leaf.serrate_mode");
      o.teeth = P.integer("leaf.sawt_num");
      o.tooth_height = P.num("leaf.saw_height");
      o.tooth_pattern = P.integer("leaf.saw_pattern");
    }
    return o;
  }

  void build_stem() {
    const double len = P.num("receptacle.branch_length") * u;
    const double rmax = 0.5 * P.num("receptacle.max_width") * u;
    const int de = P.integer("receptacle.divide_extent");
    core::Random r = root.fork(1);
    if (len <= 0.0) return;
    const double bend = P.num("receptacle.branch_curve") * core::deg_to_rad(60.0);
    const double az = r.uniform(0.0, 2.0 * core::kPi);
    const int rings = 6 * de;
    Vec3 pos = Vec3::Zero();
    for (int i = 0; i < rings; ++i) {
      const double s = static_cast<double>(i) / (rings - 1);
      if (i > 0) {
        const double th = bend * s * s;  // bends more toward the top, as a nodding stem
        pos += (len / (rings - 1)) * Vec3(std::sin(th) * std::cos(az), std::cos(th), std::sin(th) * std::sin(az));
      }
      stem_axis.points.push_back(pos);
      stem_radii.push_back(P.num("receptacle.branch_radius") * rmax * (1.0 - 0.3 * s));
    }
    Organ o;
    o.kind = OrganKind::Stem;
    o.mesh = core::sweep_tube(stem_axis, stem_radii, {.segments = 2 * de + 4});
    o.skeleton = stem_axis;
    o.material = material(Vec3(0.16, 0.34, 0.08), 0.55, false,
                          std::make_shared<const core::Image>(disturbed_texture(Vec3(0.16, 0.34, 0.08), 0.06, r, 32)));
    o.attributes["length"] = len;
    stem = plant.add(std::move(o));
  }

  /// Receptacle: a surface of revolution from MinWidth at the base through MaxWidth to a domed
  /// top of the given height (Table 2), or the disc of a capitulum covered in florets.
  void build_receptacle() {
    const double wmin = 0.5 * P.num("receptacle.min_width") * u, wmax = 0.5 * P.num("receptacle.max_width") * u;
    const double h = P.num("receptacle.height") * u;
    const int de = P.integer("receptacle.divide_extent");
    core::Random r = root.fork(2);
    const bool cap = P.flag("capitulum.enabled");
    const double R = cap ? P.num("capitulum.radius") * u : wmax;
    const double wm = cap ? std::max(wmax, 0.6 * R) : wmax;
    std::vector<Vec3> ctrl = {Vec3(0, 0, 0), Vec3(wmin, 0.0, 0), Vec3(wm, 0.45 * h, 0), Vec3(cap ? R : 0.8 * wm, 0.85 * h, 0),
                              Vec3(cap ? 0.7 * R : 0.35 * wm, h, 0), Vec3(0, h, 0)};
    if (cap) {
      const double dome = P.num("capitulum.dome") * R;
      ctrl.back() = Vec3(0, h + dome, 0);
      ctrl[4] = Vec3(0.6 * R, h + 0.8 * dome, 0);
    }
    const core::BSplineCurve prof(ctrl, core::KnotType::Clamped, 3);
    std::vector<Vec2> profile;
    const int n = 4 * de;
    for (const Vec3& q : prof.sample(n)) profile.emplace_back(std::max(0.0, q.x()), q.y());
    profile.front().x() = 0;
    profile.back().x() = 0;
    Organ o;
    o.kind = OrganKind::Receptacle;
    o.mesh = core::surface_of_revolution(profile, {.segments = 6 * de});
    for (Vec3& v : o.mesh.positions) v *= 1.0 + r.jitter(0.01);  // the paper's random fluctuation
    o.mesh.compute_normals();
    const Vec3 col = P.color("receptacle_texture.color");
    o.material = material(col, 0.6, false,
                          std::make_shared<const core::Image>(disturbed_texture(col, P.num("receptacle_texture.weight_random"), r)));
    top_y = cap ? h : 0.9 * h;
    if (cap) add_florets(o, h, R);
    if (stem >= 0) {
      o.parent = stem;
      o.local.translation = stem_axis.points.back();
      o.local.rotation = core::rotation_between(Vec3::UnitY(), stem_axis.tangents().back());
    }
    receptacle = plant.add(std::move(o));
    plant.inflorescence.flowers.push_back({"flower.0", receptacle});
  }

  /// Disc florets by Vogel's model: floret i at radius R sqrt(i / N), angle i * 137.5 degrees,
  /// on the dome; the youngest (inner) ones greener. One mesh with the receptacle.
  void add_florets(Organ& o, double h, double R) {
    const int N = P.integer("capitulum.florets");
    if (N <= 0) return;
    const double dome = P.num("capitulum.dome") * R;
    const double golden = core::kPi * (3.0 - std::sqrt(5.0));
    const double spacing = R * std::sqrt(core::kPi / N);
    const Vec3 outer = P.color("capitulum.floret_color"), inner = P.color("capitulum.center_color");
    core::TriangleMesh unit = core::icosphere(1.0, N > 300 ? 0 : 1);
    core::TriangleMesh florets;
    core::Random r = root.fork(3);
    for (int i = 0; i < N; ++i) {
      const double rr = R * 0.97 * std::sqrt((i + 0.5) / N), a = i * golden;
      const double y = h + dome * (1.0 - (rr / R) * (rr / R));
      core::TriangleMesh f = unit;
      const double s = 0.55 * spacing * (1.0 + r.jitter(0.08));
      const Vec3 c(rr * std::cos(a), y, rr * std::sin(a));
      const double t = std::sqrt(static_cast<double>(i) / N);
      const Vec3 col = (1.0 - smoothstep(0.0, 0.45, t)) * inner + smoothstep(0.0, 0.45, t) * outer;
      for (Vec3& v : f.positions) v = c + Vec3(v.x() * s, v.y() * s * 0.9, v.z() * s);  // half sunk in the disc
      f.colors.assign(f.positions.size(), Vec4(col.x() * 3.0, col.y() * 3.0, col.z() * 3.0, 1.0));
      florets.append(f);
    }
    florets.compute_normals();
    // The disc keeps the receptacle colour; florets carry theirs as vertex colours over white.
    o.mesh.colors.assign(o.mesh.positions.size(), Vec4(1, 1, 1, 1));
    florets.uvs.assign(florets.positions.size(), Vec2(0.5, 0.5));
    for (Vec4& c : florets.colors) c = c.cwiseMin(1.0);
    o.mesh.append(florets);
    o.attributes["florets"] = static_cast<double>(N);
    const Vec3 rc = P.color("receptacle_texture.color");
    for (size_t i = o.mesh.positions.size() - florets.positions.size(); i < o.mesh.positions.size(); ++i)
      o.mesh.colors[i] = o.mesh.colors[i].cwiseQuotient(Vec4(std::max(rc.x(), 0.05) * 3.0, std::max(rc.y(), 0.05) * 3.0,
                                                              std::max(rc.z(), 0.05) * 3.0, 1.0)).cwiseMin(1.0);
  }

  /// Sepals on a ring under the petals. Like the petals they turn from their closed angle,
  /// clasping the bud, to their open angle as the flower opens (same x_t, same Eq. 3-4).
  void build_sepals(double x) {
    const int n = P.integer("sepals.num");
    if (n == 0) return;
    core::Random r = root.fork(4);
    OutlineParams o;
    o.length = P.num("sepals.length") * u;
    o.width = P.num("sepals.width") * u;
    o.widest_at = 0.35;
    o.base_width = 0.35;
    o.tip_sharpness = 0.9;
    const SheetOutline out = sheet_outline(o, r);
    const FlatSheet flat = mesh_sheet(out, o, 0.15 * o.length);
    const Rigging rig = rigging_weights(flat, 6.0);
    PoseParams pp;
    pp.curl = curl_from_weight(6.0, 0.5 * o.width);
    const Sheet s = pose_sheet(flat, rig, open_vein(o.length, 0.4), pp);
    const double wmax = 0.5 * P.num("receptacle.max_width") * u;
    const Vec3 col = P.color("sepals.color");
    for (int i = 0; i < n; ++i) {
      const double az = 2.0 * core::kPi * (i + 0.5) / n + r.jitter(0.05);
      Organ so;
      so.kind = OrganKind::Sepal;
      so.mesh = s.mesh;
      so.skeleton = s.vein;
      so.material = material(col, 0.6, true);
      so.parent = receptacle;
      so.local.translation = Vec3(0.8 * wmax * std::cos(az), 0.35 * P.num("receptacle.height") * u, 0.8 * wmax * std::sin(az));
      const double jitter = r.jitter(0.05);
      PetalPlacement pl;
      pl.azimuth = az;
      pl.close = core::deg_to_rad(P.num("sepals.close_angle")) + jitter;
      pl.open = core::deg_to_rad(P.num("sepals.open_angle")) + jitter;
      so.local.rotation = ring_rotation(pl, x);
      so.attributes["open_angle"] = core::rad_to_deg(pl.open);
      so.attributes["close_angle"] = core::rad_to_deg(pl.close);
      pl.organ = plant.add(std::move(so));
      sepals.push_back(pl);
    }
  }

  /// Curvature across a sheet from the weight omega (Fig. 6): omega degrees x 3 of arc at the
  /// edge, so omega = 30 rolls the edges by 90 degrees.
  static double curl_from_weight(double omega, double half_width) { return core::deg_to_rad(3.0 * omega) / std::max(half_width, 1e-12); }

  void build_petals(double state) {
    const int nl = P.integer("petals.layer_num");
    const auto& counts = P.list("petals.layer_x_num");
    const auto& sizes = P.list("petals.layer_x_size");
    const bool golden = P.integer("petals.arrangement") == 1;
    const bool cap = P.flag("capitulum.enabled");
    int total = 0;
    for (int k = 0; k < nl; ++k) total += static_cast<int>(counts[k]);
    const double r0 = std::max(P.num("petals.radius") * u, cap ? 0.92 * P.num("capitulum.radius") * u : 0.0);
    rim_r = r0;
    const double close0 = core::deg_to_rad(P.num("petals.close_angle"));
    const double open0 = core::deg_to_rad(P.num("petals.open_angle"));
    const double step = core::deg_to_rad(P.num("petals.layer_open_step"));
    const double omega = P.num("petals.weight");
    const double bud_r = P.num("petals.bud_radius") * u, bud_pos = P.num("petals.bud_position");
    core::Random rl = root.fork(5);
    PetalTextureParams tp;
    tp.color = P.color("petal_texture.color");
    tp.contour_width = P.num("petal_texture.contour_width");
    tp.contour_weight = P.num("petal_texture.contour_weight");
    tp.streak_width = P.num("petal_texture.streak_width");
    tp.max_weight = P.num("petal_texture.max_weight");
    tp.min_weight = P.num("petal_texture.min_weight");
    tp.root_width = P.num("petal_texture.root_width");
    tp.root_weight = P.num("petal_texture.root_weight");
    tp.curve_num = P.integer("petal_texture.curve_num");
    tp.curve_weight = P.num("petal_texture.curve_weight");
    tp.weight_random = P.num("petal_texture.weight_random");
    tp.root_color = P.color("petal_texture.root_color");
    tp.root_mix = P.num("petal_texture.root_mix");
    tp.streak_num = P.integer("petal_texture.streak_num");
    tp.size = P.integer("petal_texture.size");
    for (int k = 0; k < nl; ++k) {
     // A layer is built, checked with exact intersection tests, and built again narrower if
     // neighbouring petals still cross (the wedge test below is a fast first answer).
     const core::Random rl_saved = rl;
     for (double narrow = 1.0;; narrow *= 0.85) {
      rl = rl_saved;
      const int n = static_cast<int>(counts[k]);
      const double rk = r0 + k * P.num("petals.delta_radius") * u;
      // An open layer points at least straight up: a negative open angle (a strongly negative
      // layer_open_step on outer layers) would fold open petals in over the centre, where no
      // narrowing keeps them apart.
      const double openk = std::clamp(open0 + k * step, 0.0, core::deg_to_rad(150.0));
      core::Random r = root.fork(100 + k);
      OutlineParams op = outline("petal", sizes[k]);
      SheetOutline out = sheet_outline(op, r);
      for (double& w : out.right) w *= narrow;
      for (double& w : out.left) w *= narrow;
      // Collision interval in a layer (Fig. 8): a petal may not be wider than its share of the
      // ring, in the open and in the closed state, with a small gap.
      // Collision interval in a layer (Fig. 8): open, the petals share a cone; closed, they
      // wrap the bud. A golden-angle spiral leaves uneven gaps (at worst about 0.6 of the even
      // share), so it counts as more petals.
      const double share = golden ? n / 0.6 : n;
      if (share >= 2) {
        out.clamp([&](double x) { return 0.92 * std::sin(core::kPi / share) * (rk + x * std::sin(openk)); });
      }
      // The bud's maximum circle grows when the layer's petals would not fit round it.
      double bud_rk = bud_r + k * P.num("petals.delta_radius") * u;
      if (share >= 2) bud_rk = std::max(bud_rk, 0.5 * out.max_width() / (0.92 * core::kPi / share));
      double tip_frac = 0.12;  // the closed tips' distance from the axis, over R
      std::vector<Vec2> prof = bud_profile(op.length, rk, close0, bud_rk, bud_pos, tip_frac);
      if (share >= 2) out.clamp([&](double x) { return 0.92 * (core::kPi / share) * profile_radius(prof, x); });
      // Azimuths of this layer's petals, and the narrowest gap to a neighbour in the layer.
      std::vector<double> az(n);
      for (int j = 0; j < n; ++j) {
        const int index = static_cast<int>(petals.size()) + j;
        az[j] = golden ? index * core::kPi * (3.0 - std::sqrt(5.0)) : 2.0 * core::kPi * j / n + k * P.num("petals.delta_angle");
      }
      double gap = 2.0 * core::kPi;
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
          const double d = std::remainder(az[a] - az[b], 2.0 * core::kPi);
          gap = std::min(gap, std::abs(d));
        }
      const double sector = 0.5 * gap * 0.9;  // each petal keeps to its own wedge about the axis
      const double cos2_sector = std::cos(sector) * std::cos(sector);
      const double size_hi = 1.0 + P.num("petals.size_random");
      FlatSheet flat;
      Rigging rig;
      Sheet open, closed;
      PoseParams po, pc;
      double chord_angle = 0.0;
      double bend = P.num("petals.central_curve") - 0.5;  // softened if the vein would cross the axis
      bool in_wedges = n < 2;  // every petal proved inside its own wedge
      // Collision interval within the layer: every vertex of a petal, open or closed, at the
      // largest random size, must stay inside its wedge, in every bloom state. Where it does
      // not, `excess` says by how much, a station of the outline.
      struct Wedges {
        bool ok = true, vein_crosses = false, open_crosses = false;
        std::vector<double> excess;
      };
      auto wedges = [&](const core::TriangleMesh& open_mesh, const core::TriangleMesh& closed_mesh, double chord) {
        Wedges res;
        res.excess.assign(out.x.size(), 0.0);
        bool state_open = false;
        auto check = [&](const core::TriangleMesh& m, double angle) {
          // Only the world x and z of a vertex matter: two rows of the rotation, applied once
          // for both sizes.
          const Eigen::Matrix3d rot = ring_orientation(0.0, angle).toRotationMatrix();
          const Vec3 row_x = rot.row(0).transpose(), row_z = rot.row(2).transpose();
          for (size_t v = 0; v < m.positions.size(); ++v) {
            const double px = row_x.dot(m.positions[v]), pz = row_z.dot(m.positions[v]);
            // Both ends of the random size: a smaller petal can reach further round the axis.
            for (const double size : {2.0 - size_hi, size_hi}) {
              const double wx = rk + size * px, wz = size * pz;
              // Inside the wedge when the angle from +X is at most `sector` (< 90 degrees):
              // x >= rho cos(sector), compared squared to spare the root and the arc tangent.
              if (wx >= 0.0 && wx * wx >= cos2_sector * (wx * wx + wz * wz)) continue;
              const double a = std::abs(std::atan2(wz, wx));
              if (a <= sector) continue;
              res.ok = false;
              if (std::abs(flat.points[v].y()) < 1e-12 * op.length) {  // the vein reaches over the axis
                res.vein_crosses = true;
                res.open_crosses = res.open_crosses || state_open;
              }
              const double fx = std::clamp(flat.points[v].x() / op.length, 0.0, 1.0);
              const size_t bin = static_cast<size_t>(std::lround(fx * (out.x.size() - 1)));
              res.excess[bin] = std::max(res.excess[bin], a / sector);
            }
          }
        };
        const double jitter = core::deg_to_rad(P.num("petals.open_random"));
        // Every bloom state, not just the two ends: Eq. 2 moves the vertices on straight lines
        // and Eq. 3 turns the petal, so states in between can reach further.
        const double cj = core::deg_to_rad(P.num("petals.close_random"));
        core::TriangleMesh mid = open_mesh;
        for (double x : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, state}) {
          state_open = x == 1.0;
          for (size_t i = 0; i < mid.positions.size(); ++i) mid.positions[i] = (1.0 - x) * closed_mesh.positions[i] + x * open_mesh.positions[i];
          for (double c : {0.0, cj})
            for (double o : {-jitter, jitter}) check(mid, (1.0 - x) * (chord + c) + x * std::max(0.0, openk + o));
        }
        return res;
      };
      // Spread each station's excess to its neighbours as factors below 1; after several tries
      // one factor for the whole petal, by the worst excess.
      auto factors = [&](const std::vector<double>& ex, int attempt) {
        std::vector<double> f(out.x.size(), 1.0);
        if (attempt >= 7) {
          const double worst = *std::max_element(ex.begin(), ex.end());
          std::fill(f.begin(), f.end(), 0.9 / std::max(worst, 1.0));
        }
        for (size_t b = 0; b < ex.size(); ++b) {
          if (ex[b] <= 0.0) continue;
          for (int d = -4; d <= 4; ++d) {
            const long c = static_cast<long>(b) + d;
            if (c >= 0 && c < static_cast<long>(f.size())) f[c] = std::min(f[c], 0.95 / ex[b]);
          }
        }
        return f;
      };
      // The outline is searched on the sheet's outline and vein points alone (sheet_probe),
      // and meshed once it fits; the mesh is tested again, and if it still leaves its wedge the
      // search goes on with meshes. A petal narrowed by a try is then its meshed sheet narrowed
      // across (the same outline to within the blend between stations) while no station has
      // lost more than half its width; beyond that it is meshed again, as the triangles would
      // grow too thin.
      const double mesh_size = P.num("petal.mesh_size") * op.length;
      bool probing = n >= 2;
      FlatSheet meshed;
      std::vector<double> since_meshed;  // the narrowing since, a station
      for (int attempt = 0; attempt < 14; ++attempt) {
        if (attempt == 13) probing = false;  // the last try is a mesh, whatever it shows
        if (probing) {
          flat = sheet_probe(out, op, mesh_size);
        } else if (since_meshed.empty() || *std::min_element(since_meshed.begin(), since_meshed.end()) < 0.5) {
          meshed = mesh_sheet(out, op, mesh_size);
          since_meshed.assign(out.x.size(), 1.0);
          flat = meshed;
        } else {
          flat = narrowed(meshed, out.x, since_meshed);
          flat.width = std::max(out.max_width(), 1e-12);  // as mesh_sheet gives the outline
        }
        rig = rigging_weights(flat, omega);
        po = PoseParams{};
        po.curl = curl_from_weight(omega, 0.5 * flat.width);
        po.wave = P.num("petal.wave");
        po.wave_phase = r.fork(attempt).uniform(0.0, 2.0 * core::kPi);
        open = pose_sheet(flat, rig, open_vein(op.length, 0.5 + bend), po);
        pc = po;
        pc.curl = std::max(po.curl, 0.95 / std::max(bud_rk, 1e-9));  // closed petals wrap the bud
        pc.wave = 0.3 * po.wave;
        closed = pose_sheet(flat, rig, bud_vein(prof, chord_angle), pc);
        if (n < 2) break;
        const Wedges wd = wedges(open.mesh, closed.mesh, chord_angle);
        if (wd.ok && probing) {  // the outline fits: the same try again, on its mesh
          probing = false;
          --attempt;
          continue;
        }
        if (wd.ok) {
          in_wedges = true;
          break;
        }
        if (wd.vein_crosses) {  // no width fits: the vein itself reaches over the centre
          if (wd.open_crosses) bend *= 0.6;  // open: curl the tip in less
          else {                             // closing or closed: keep the bud's tips further out
            tip_frac = std::min(0.9, tip_frac * 1.8);
            prof = bud_profile(op.length, rk, close0, bud_rk, bud_pos, tip_frac);
          }
          continue;
        }
        const std::vector<double> f = factors(wd.excess, attempt);
        for (size_t b = 0; b < f.size(); ++b) {
          out.right[b] *= f[b];
          out.left[b] *= f[b];
          if (!probing) since_meshed[b] *= f[b];
        }
      }
      // Beyond the paper: a circle wider than (0.7 L + base radius) / 1.88 leaves the petal no
      // length to rise to it (Fig. 10's vein must climb to the circle and turn in above it), and
      // the closed petal lies flat; this happens where wide petals (a camellia's, a rose's)
      // grew the circle to fit round it. The outline and the open petal stay as they are; the
      // bud is made again on the circle the petal can climb, each petal gathered across (its
      // closed shape narrower than its open one, station by station) to its share of that
      // circle and further where it leaves its wedge. Eq. 2 blends the gathered closed shape
      // into the full open one. If no gathering keeps every bloom state in its wedge, or the
      // regathered layer fails the exact test below, the flat bud stays. The layer's outline
      // is settled with the paper's bud first and the regathered one only swapped in after, and
      // only where a closed state is shown (a bud, a flower part open, a bloom), so the open
      // flower is the same either way.
      const double climbable = std::max((0.7 * op.length + rk) / 1.88, rk + 1e-6);
      std::optional<std::pair<Sheet, double>> regathered;  // the closed petal and its chord angle
      if (state < 1.0 && n >= 2 && in_wedges && bud_rk > climbable) {
        double tf = 0.12;
        std::vector<Vec2> prof2 = bud_profile(op.length, rk, close0, climbable, bud_pos, tf);
        std::vector<double> gather(out.x.size(), 1.0);
        for (size_t i = 0; i < out.x.size(); ++i) {
          const double room = 0.92 * (core::kPi / share) * profile_radius(prof2, out.x[i]);
          const double h = std::max(out.right[i], out.left[i]);
          if (h > room) gather[i] = room / h;
        }
        PoseParams pc2 = pc;
        pc2.curl = std::max(po.curl, 0.95 / climbable);
        for (int attempt = 0; attempt < 10; ++attempt) {
          const FlatSheet gathered = narrowed(flat, out.x, gather);
          double chord2 = 0.0;
          Sheet closed2 = pose_sheet(gathered, rig, bud_vein(prof2, chord2), pc2);
          const Wedges wd = wedges(open.mesh, closed2.mesh, chord2);
          if (wd.ok) {
            regathered.emplace(std::move(closed2), chord2);
            break;
          }
          if (wd.vein_crosses) {
            if (wd.open_crosses) break;
            tf = std::min(0.9, tf * 1.8);
            prof2 = bud_profile(op.length, rk, close0, climbable, bud_pos, tf);
            continue;
          }
          const std::vector<double> f = factors(wd.excess, attempt);
          for (size_t b = 0; b < f.size(); ++b) gather[b] *= f[b];
        }
      }
      PetalLayer layer;
      layer.open = open.mesh;
      layer.closed = closed.mesh;
      layer.open_vein = open.vein;
      layer.closed_vein = closed.vein;
      layer.texture = std::make_shared<const core::Image>(petal_texture(flat, tp, r));
      layers.push_back(std::move(layer));
      for (int j = 0; j < n; ++j) {
        const int index = static_cast<int>(petals.size());
        PetalPlacement pl;
        pl.layer = k;
        pl.azimuth = az[j];
        // Closed petals only open a little at random: turning inward would push the tips of a
        // closed bud across its axis into their neighbours.
        pl.close = chord_angle + std::abs(core::deg_to_rad(rl.jitter(P.num("petals.close_random"))));
        pl.open = std::max(0.0, openk + core::deg_to_rad(rl.jitter(P.num("petals.open_random"))));
        Organ o;
        o.kind = OrganKind::Petal;
        o.material = material(Vec3::Ones(), 0.5, true, layers[k].texture);
        o.parent = receptacle;
        const double size = 1.0 + rl.jitter(P.num("petals.size_random"));
        const double rad = golden ? rk + (r0 * 0.15) * (static_cast<double>(index) / std::max(1, total)) : rk;
        const double y = top_y + P.num("petals.center_height") * u + k * P.num("petals.delta_center") * u +
                         (golden ? index : j) * P.num("petals.delta_center_in") * u;
        o.local.translation = Vec3(rad * std::cos(pl.azimuth), y, rad * std::sin(pl.azimuth));
        o.local.scale = Vec3::Constant(size);
        o.attributes["layer"] = static_cast<double>(k);
        o.attributes["open_angle"] = core::rad_to_deg(pl.open);
        o.attributes["close_angle"] = core::rad_to_deg(pl.close);
        pl.organ = plant.add(std::move(o));
        petals.push_back(pl);
      }
      // Petals inside disjoint convex wedges about the axis cannot cross, so the exact test is
      // needed only where the wedge test gave up, or where the petals of a golden spiral sit
      // at radii other than the one the wedge test used.
      if (narrow < 0.3 || (in_wedges && !golden) || layer_is_clear(k, n, state)) {
        if (regathered) {
          std::vector<double> paper;  // the closed angles with the paper's bud
          for (size_t j = petals.size() - static_cast<size_t>(n); j < petals.size(); ++j) paper.push_back(petals[j].close);
          const double turn = regathered->second - chord_angle;
          if (!use_closed(k, n, regathered->first, [&](size_t j) { return paper[j] + turn; }, golden, state))
            use_closed(k, n, closed, [&](size_t j) { return paper[j]; }, false, state);
        }
        break;
      }
      plant.organs.resize(plant.organs.size() - n);
      petals.resize(petals.size() - n);
      layers.pop_back();
     }
    }
    if (petals.empty()) throw InputError("petals.layer_x_num: the petal layers hold no petals");
  }

  /// Gives the layer just added (layer k, its last n petals) another closed shape, the j-th of
  /// its petals the closed angle angle(j); true unless `check` asks for the exact test and it
  /// fails.
  template <class Angle>
  bool use_closed(int k, int n, const Sheet& closed, Angle angle, bool check, double state) {
    PetalLayer& L = layers[static_cast<size_t>(k)];
    L.closed = closed.mesh;
    L.closed_vein = closed.vein;
    const size_t first = petals.size() - static_cast<size_t>(n);
    for (size_t j = first; j < petals.size(); ++j) {
      petals[j].close = angle(j - first);
      plant.organs[static_cast<size_t>(petals[j].organ)].attributes["close_angle"] = core::rad_to_deg(petals[j].close);
    }
    return !check || layer_is_clear(k, n, state);
  }

  /// True when no two petals of the layer just added cross, closed, half open or open.
  bool layer_is_clear(int k, int n, double state) const {
    if (n < 2) return true;
    const PetalLayer& L = layers[k];
    const size_t first = petals.size() - n;
    for (double x : {0.0, 0.5, 1.0, state}) {
      core::TriangleMesh shape = L.open;
      for (size_t i = 0; i < shape.positions.size(); ++i) shape.positions[i] = (1.0 - x) * L.closed.positions[i] + x * L.open.positions[i];
      std::vector<core::TriangleMesh> world(n);
      for (int j = 0; j < n; ++j) {
        const PetalPlacement& pl = petals[first + j];
        core::Transform t = plant.organs[pl.organ].local;
        t.rotation = ring_rotation(pl, x);
        world[j] = shape;
        world[j].transform(t.matrix());
      }
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
          if (core::meshes_intersect(world[a], world[b])) return false;
    }
    return true;
  }

  /// Puts every petal in the state x (0 closed, 1 open): vertices by Eq. 2, direction by Eq. 3.
  void pose_petals(double x) {
    for (const PetalPlacement& pl : petals) {
      Organ& o = plant.organs[pl.organ];
      const PetalLayer& L = layers[pl.layer];
      o.mesh = L.open;
      for (size_t i = 0; i < o.mesh.positions.size(); ++i) o.mesh.positions[i] = (1.0 - x) * L.closed.positions[i] + x * L.open.positions[i];
      o.mesh.compute_normals();
      o.skeleton = x >= 0.5 ? L.open_vein : L.closed_vein;
      o.local.rotation = ring_rotation(pl, x);
    }
  }

  /// Opens the sepals' closed angle from sepals.close_angle until, in the bud and on the way
  /// to the open flower, no sepal crosses a petal: a sepal clasps the bud from outside, and
  /// the bud's outer petals bulge by an amount only their posed meshes know. To 4 degrees,
  /// up to the open angle; bloom states 0, 1/4, 1/2 and 3/4 are checked (a sample: states
  /// between them are not proved clear), where the petals' own angles and shapes are blended
  /// by Eq. 2-4 as the sepals' are.
  void fit_sepals(double x) {
    if (sepals.empty() || petals.empty() || x >= 1.0) return;
    const double open_angle = core::deg_to_rad(P.num("sepals.open_angle"));
    const double first = core::deg_to_rad(P.num("sepals.close_angle"));
    if (first >= open_angle) return;
    struct State {
      double x;
      core::TriangleMesh petals;
      std::vector<core::Bounds> boxes;  // a triangle's
    };
    std::vector<State> states;
    // The same states whatever x is, so a flower part open and the bloom's frame at its state
    // have the same sepals.
    for (double xs : {0.0, 0.25, 0.5, 0.75}) {
      pose_petals(xs);
      State st{xs, {}, {}};
      for (const PetalPlacement& pl : petals) st.petals.append(plant.world_mesh(pl.organ));
      for (const core::Triangle& t : st.petals.triangles) {
        core::Bounds b;
        for (int c : t) b.add(st.petals.positions[static_cast<size_t>(c)]);
        st.boxes.push_back(b);
      }
      states.push_back(std::move(st));
    }
    // Only the petal triangles whose boxes meet the sepal's go to the exact test.
    auto crosses = [](const State& st, const core::TriangleMesh& sepal) {
      const core::Bounds b = sepal.bounds();
      core::TriangleMesh near;
      for (size_t t = 0; t < st.boxes.size(); ++t) {
        const core::Bounds& q = st.boxes[t];
        if ((q.max.array() < b.min.array()).any() || (q.min.array() > b.max.array()).any()) continue;
        const int base = near.vertex_count();
        for (int c : st.petals.triangles[t]) near.positions.push_back(st.petals.positions[static_cast<size_t>(c)]);
        near.triangles.push_back({base, base + 1, base + 2});
      }
      return !near.triangles.empty() && core::meshes_intersect(sepal, near);
    };
    auto clear_at = [&](double lift) {
      for (const State& st : states)
        for (const PetalPlacement& pl : sepals) {
          PetalPlacement trial = pl;
          trial.close = std::min(pl.close + lift, pl.open);
          plant.organs[pl.organ].local.rotation = ring_rotation(trial, st.x);
          if (crosses(st, plant.world_mesh(pl.organ))) return false;
        }
      return true;
    };
    // The first clear lift in steps of 12 degrees, then the least clear one of 4 degree steps
    // below it. Where none is clear below the open angle, the sepals close no further than it.
    const double coarse = core::deg_to_rad(12.0), fine = core::deg_to_rad(4.0);
    double lift = 0.0;  // added to every sepal's closed angle
    while (first + lift < open_angle && !clear_at(lift)) lift += coarse;
    if (first + lift >= open_angle) lift = open_angle - first;
    for (double below = lift - 2.0 * fine; lift > 0.0 && below < lift; below += fine) {
      if (below > 0.0 && clear_at(below)) {
        lift = below;
        break;
      }
    }
    for (PetalPlacement& pl : sepals) {
      pl.close = std::min(pl.close + lift, pl.open);
      plant.organs[pl.organ].local.rotation = ring_rotation(pl, x);
      plant.organs[pl.organ].attributes["close_angle"] = core::rad_to_deg(pl.close);
    }
  }

  static Quat ring_rotation(const PetalPlacement& pl, double x) {
    // Eq. 3-4: slerp of the unit direction d from the closed to the open angle; the rotation
    // that turns +X onto d_t about the petal's azimuthal axis. Both directions lie in the
    // petal's axial plane, so the slerp is the linear blend of the two angles; written so, it
    // also keeps turning through "up" when the two are more than 180 degrees apart (a bud
    // whose chords point inward below the horizontal), where a quaternion slerp would take
    // the shorter way down through the receptacle.
    return ring_orientation(pl.azimuth, (1.0 - x) * pl.close + x * pl.open).normalized();
  }

  /// Stamens in the spiral cells of the receptacle top (Fig. 7, Eq. 1).
  void build_stamens() {
    if (P.flag("capitulum.enabled")) return;
    int n = P.integer("stamens.num");
    if (n == 0) return;
    core::Random r = root.fork(6).fork(static_cast<uint64_t>(P.integer("stamens.random_seed")));
    const double cw = P.num("stamen.cylinder_width") * u, ch = P.num("stamen.cylinder_height") * u;
    const int de = P.integer("stamen.divide_extent");
    // Cells of width twice the stamen radius, inside the top of the receptacle, indexed along a
    // spiral from the central cell.
    const double fil_r = std::max(1e-6, P.num("stamen.tube_radius") * cw * 0.5);
    const double cell = 2.0 * fil_r;  // the paper: cells twice the stamen's radius wide
    // The cells cover the receptacle's top, outside the pistil's base where there is room.
    const double top_r = 0.31 * P.num("receptacle.max_width") * u;
    const double disc = std::min(top_r, std::max(0.9 * rim_r, 4.0 * cell));
    const double pistil_r = P.num("pistil.length") > 0 ? std::min(P.num("pistil.radius") * u * 1.6, 0.7 * disc) : 0.0;
    std::vector<std::pair<double, Vec2>> cells;
    const int m = static_cast<int>(std::ceil(disc / cell));
    for (int i = -m; i <= m; ++i)
      for (int j = -m; j <= m; ++j) {
        const Vec2 c(i * cell, j * cell);
        const double rr = c.norm();
        if (rr + 0.5 * cell > disc) continue;
        const double key = rr / cell + (std::atan2(c.y(), c.x()) + core::kPi) / (2.0 * core::kPi);  // Archimedean spiral order
        cells.emplace_back(key, c);
      }
    std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Vec2> usable;
    for (const auto& c : cells)
      if (c.second.norm() >= pistil_r) usable.push_back(c.second);
    if (usable.empty()) return;
    const int max_index = static_cast<int>(usable.size()) - 1;
    n = std::min(n, std::max(1, max_index));  // the paper: if n > m, n = m
    // One stamen mesh: filament along a curve, anther at its tip.
    TubeParams tp;
    tp.length = std::max(1e-5, P.num("stamen.tube_length") * P.num("receptacle.height") * u);
    tp.base_radius = fil_r;
    tp.tip_radius = 0.7 * tp.base_radius;
    tp.bend = P.num("stamen.tube_curve") * 0.5 * core::kPi * 0.5;
    tp.rings = 2 * de;
    tp.segments = de + 2;
    const Tube t = build_tube(tp, r, "stamen");
    core::TriangleMesh mesh = t.mesh;
    for (core::Vec2& uv : mesh.uvs) uv = Vec2(0.25, 0.5);
    core::TriangleMesh anther = oriented_ellipsoid(Vec3(cw, ch, cw), t.tip + 0.4 * ch * t.tip_direction, t.tip_direction, 0.02, r,
                                                   de + 1, 2 * de + 2);
    anther.uvs.assign(anther.positions.size(), Vec2(0.75, 0.5));
    mesh.append(anther);
    const Vec3 fil = P.color("stamen_texture.filament_color"), an = P.color("stamen_texture.color");
    auto tex = std::make_shared<const core::Image>(disturbed_texture(fil, P.num("stamen_texture.weight_random"), r, 64, &an));
    for (int i = 0; i < n; ++i) {
      const int s = static_cast<int>(std::floor(static_cast<double>(i) * max_index / n));  // Eq. 1
      const Vec2 c = usable[std::min(s, max_index)];
      Organ o;
      o.kind = OrganKind::Stamen;
      o.mesh = mesh;
      o.skeleton = t.axis;
      o.material = material(Vec3::Ones(), 0.55, false, tex);
      o.parent = receptacle;
      o.local.translation = Vec3(c.x(), top_y * 0.98, c.y());
      const double out = std::atan2(c.y(), c.x());
      const double tilt = core::deg_to_rad(8.0 + 22.0 * c.norm() / disc);
      // The random rotation of the paper, about the stamen's own axis, then a tilt outward.
      o.local.rotation = about(Vec3::UnitY(), -out) * about(Vec3::UnitZ(), -tilt) * about(Vec3::UnitY(), r.uniform(-0.4, 0.4));
      o.attributes["cell"] = static_cast<double>(s);
      plant.add(std::move(o));
    }
  }

  void build_pistil() {
    const double len = P.num("pistil.length") * u;
    if (len <= 0.0) return;
    core::Random r = root.fork(7);
    const double rad = P.num("pistil.radius") * u;
    TubeParams tp;
    tp.length = len;
    tp.base_radius = rad;
    tp.tip_radius = 0.55 * rad;
    tp.bend = r.jitter(0.06);
    tp.rings = 10;
    tp.segments = 10;
    const Tube t = build_tube(tp, r, "pistil");
    Organ o;
    o.kind = OrganKind::Pistil;
    o.mesh = t.mesh;
    const int lobes = P.integer("pistil.stigma_lobes");
    for (int k = 0; k < lobes; ++k) {
      const double a = 2.0 * core::kPi * k / lobes;
      const Vec3 dir = (t.tip_direction + 0.9 * Vec3(std::cos(a), 0.0, std::sin(a))).normalized();
      o.mesh.append(oriented_ellipsoid(Vec3(1.1 * rad, 2.8 * rad, 1.1 * rad), t.tip + 1.1 * rad * dir, dir, 0.02, r, 6, 8));
    }
    o.mesh.append(oriented_ellipsoid(Vec3(4 * rad, 4.5 * rad, 4 * rad), Vec3(0, 1.2 * rad, 0), Vec3::UnitY(), 0.02, r, 8, 12));
    o.skeleton = t.axis;
    o.material = material(P.color("pistil.color"), 0.5, false);
    o.parent = receptacle;
    o.local.translation = Vec3(0, 0.8 * top_y, 0);
    plant.add(std::move(o));
  }

  /// Leaves in layers around the stem (Table 9, Fig. 5).
  void build_leaves() {
    const int nl = P.integer("leaves.layer_num");
    const auto& counts = P.list("leaves.layer_x_num");
    const auto& sizes = P.list("leaves.layer_x_size");
    const double len = stem >= 0 ? stem_axis.length() : 0.0;
    LeafTextureParams lt;
    lt.color = P.color("leaf_texture.color");
    lt.contour_width = P.num("leaf_texture.contour_width");
    lt.contour_weight = P.num("leaf_texture.contour_weight");
    lt.vein_width = P.num("leaf_texture.vein_width");
    lt.vein_num = P.integer("leaf_texture.vein_num");
    lt.vein_weight = P.num("leaf_texture.vein_weight");
    lt.curve_num = P.integer("leaf_texture.curve_num");
    lt.curve_weight = P.num("leaf_texture.curve_weight");
    lt.weight_random = P.num("leaf_texture.weight_random");
    core::Random rl = root.fork(8);
    for (int k = 0; k < nl; ++k) {
      const int n = static_cast<int>(counts[k]);
      if (n == 0) continue;
      core::Random r = root.fork(200 + k);
      const OutlineParams op = outline("leaf", sizes[k]);
      const SheetOutline out = sheet_outline(op, r);
      const FlatSheet flat = mesh_sheet(out, op, 0.08 * op.length);
      const double omega = P.num("leaves.weight");
      const Rigging rig = rigging_weights(flat, omega);
      PoseParams pp;
      pp.curl = curl_from_weight(omega, 0.5 * flat.width);
      const Sheet s = pose_sheet(flat, rig, open_vein(op.length, P.num("leaves.central_curve")), pp);
      auto tex = std::make_shared<const core::Image>(leaf_texture(out, lt, r));
      for (int j = 0; j < n; ++j) {
        const double h = P.num("leaves.start_height") * len + P.num("leaves.center_height") * u +
                         k * P.num("leaves.interval_height") * u + j * P.num("leaves.delta_height") * u;
        const double az = 2.0 * core::kPi * j / n + k * P.num("leaves.delta_angle") + core::deg_to_rad(rl.jitter(5.0));
        const double rot = core::deg_to_rad(P.num("leaves.rotate_angle") + rl.jitter(P.num("leaves.angle_random")));
        Organ o;
        o.kind = OrganKind::Leaf;
        o.mesh = s.mesh;
        o.skeleton = s.vein;
        o.material = material(Vec3::Ones(), 0.5, true, tex);
        const Vec3 radial(std::cos(az), 0.0, std::sin(az));
        if (stem >= 0) {
          o.parent = stem;
          // Base on the stem surface at height h (arc length along the axis).
          const Vec3 c = stem_axis.point_at(std::clamp(h, 0.0, 0.95 * len));
          const int ai = std::min(static_cast<int>(stem_radii.size()) - 1, static_cast<int>(std::clamp(h / len, 0.0, 1.0) * (stem_radii.size() - 1)));
          o.local.translation = c + (0.8 * stem_radii[ai] + P.num("leaves.radius") * u) * radial;
        } else {
          o.parent = receptacle;
          o.local.translation = P.num("leaves.radius") * u * radial;
        }
        o.local.rotation = ring_orientation(az, rot);
        o.local.scale = Vec3::Constant(1.0 + rl.jitter(P.num("leaves.size_random")));
        o.attributes["layer"] = static_cast<double>(k);
        plant.add(std::move(o));
      }
    }
  }

  void build(double x) {
    build_stem();
    build_receptacle();
    build_sepals(x);
    build_petals(x);
    build_stamens();
    build_pistil();
    build_leaves();
    fit_sepals(x);
    pose_petals(x);
    plant.name = "flower";
    plant.check();
  }
};

}  // namespace

flower::Plant generate_flower(const ParamSet& params, uint64_t seed, const FlowerOptions& opt) {
  const double x = opt.open < 0.0 ? params.num("flower.open") : opt.open;
  if (!(x >= 0.0 && x <= 1.0)) throw InputError("open = " + std::to_string(x) + " is outside [0, 1]");
  Builder b(params, seed);
  b.build(x);
  return std::move(b.plant);
}

std::vector<double> bloom_schedule(int frames, double speed_curve) {
  if (frames < 2) throw InputError("bloom: frames = " + std::to_string(frames) + " is below 2");
  // Speeds sampled on the curve: constant blended with a bell, so c = 1 starts and ends slowly.
  std::vector<double> v(frames, 0.0), x(frames, 0.0);
  for (int j = 1; j < frames; ++j) {
    const double t = (j - 0.5) / (frames - 1);
    v[j] = (1.0 - speed_curve) + speed_curve * 2.0 * std::sin(core::kPi * t) * std::sin(core::kPi * t);
  }
  double total = 0.0;
  for (int j = 1; j < frames; ++j) total += v[j];
  double acc = 0.0;
  for (int j = 1; j < frames; ++j) {
    acc += v[j];
    x[j] = acc / total;  // Eq. 5
  }
  x.back() = 1.0;
  return x;
}

flower::Plant generate_bloom(const ParamSet& params, uint64_t seed, const BloomOptions& opt) {
  const int frames = opt.frames > 0 ? opt.frames : params.integer("animation.frame_num");
  const int fps = opt.fps > 0 ? opt.fps : params.integer("animation.fps");
  if (frames < 2 || frames > 10000) throw InputError("bloom: frames = " + std::to_string(frames) + " is outside [2, 10000]");
  if (fps < 1 || fps > 1000) throw InputError("bloom: fps = " + std::to_string(fps) + " is outside [1, 1000]");
  Builder b(params, seed);
  b.build(0.0);
  const std::vector<double> xs = bloom_schedule(frames, params.num("animation.speed_curve"));
  flower::Animation anim;
  anim.name = "bloom";
  for (int f = 0; f < frames; ++f) anim.times.push_back(static_cast<double>(f) / fps);
  for (const PetalPlacement& pl : b.petals) {
    flower::Organ& o = b.plant.organs[pl.organ];
    const PetalLayer& L = b.layers[pl.layer];
    core::TriangleMesh open = L.open;
    flower::MorphTarget t;
    t.name = "open";
    for (size_t i = 0; i < open.positions.size(); ++i) t.positions.push_back(open.positions[i] - L.closed.positions[i]);
    for (size_t i = 0; i < open.normals.size(); ++i) t.normals.push_back(open.normals[i] - o.mesh.normals[i]);
    o.morph_targets = {t};
    o.morph_weights = {0.0};
    flower::AnimationChannel rot{pl.organ, flower::AnimationChannel::Path::Rotation, {}};
    flower::AnimationChannel w{pl.organ, flower::AnimationChannel::Path::Weights, {}};
    for (double x : xs) {
      const Quat q = Builder::ring_rotation(pl, x);
      rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
      w.values.push_back(x);
    }
    anim.channels.push_back(std::move(rot));
    anim.channels.push_back(std::move(w));
  }
  for (const PetalPlacement& pl : b.sepals) {
    flower::AnimationChannel rot{pl.organ, flower::AnimationChannel::Path::Rotation, {}};
    for (double x : xs) {
      const Quat q = Builder::ring_rotation(pl, x);
      rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
    }
    anim.channels.push_back(std::move(rot));
  }
  // Filaments lengthen as the flower opens: each stamen grows from stamen_growth of its size,
  // in step with the petals (a scale channel about its base).
  const double growth = params.num("animation.stamen_growth");
  for (int i = 0; i < static_cast<int>(b.plant.organs.size()); ++i) {
    const flower::Organ& o = b.plant.organs[static_cast<size_t>(i)];
    if (o.kind != OrganKind::Stamen) continue;
    flower::AnimationChannel sc{i, flower::AnimationChannel::Path::Scale, {}};
    for (double x : xs) {
      const core::Vec3 s = o.local.scale * (growth + (1.0 - growth) * x);
      sc.values.insert(sc.values.end(), {s.x(), s.y(), s.z()});
    }
    anim.channels.push_back(std::move(sc));
  }
  b.plant.animations.push_back(std::move(anim));
  b.plant.name = "bloom";
  b.plant.check();
  return std::move(b.plant);
}

}  // namespace anthesis::procedural
