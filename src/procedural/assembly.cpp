#include "procedural/assembly.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "core/bspline.h"
#include "core/error.h"
#include "core/self_intersection.h"
#include "core/shapes.h"
#include "procedural/builder.h"
#include "procedural/petal_layers.h"
#include "procedural/shaft.h"
#include "procedural/sheet.h"
#include "procedural/texture.h"

namespace anthesis::procedural {

using core::smoothstep;

using core::Vec2;
using core::Vec3;
using core::Vec4;
using flower::Organ;
using flower::OrganKind;

namespace detail {
namespace {

/// The stem: the receptacle's branch.
struct Stem {
  int organ = -1;  ///< -1 where there is none (receptacle.branch_length 0)
  core::Polyline axis;
  std::vector<double> radii;  ///< m, at the axis points
};

/// The receptacle organ, and where on it the petals, stamens and pistil stand.
struct Receptacle {
  int organ = -1;
  double top_y = 0;  ///< receptacle top, receptacle frame
};

Stem build_stem(const BuildInputs& in, flower::Plant& plant) {
  const ParamSet& P = in.P;
  const double u = in.u;
  Stem stem;
  const double len = P.num("receptacle.branch_length") * u;
  const double rmax = 0.5 * P.num("receptacle.max_width") * u;
  const int de = P.integer("receptacle.divide_extent");
  core::Random r = in.root.fork(1);
  if (len <= 0.0) return stem;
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
    stem.axis.points.push_back(pos);
    stem.radii.push_back(P.num("receptacle.branch_radius") * rmax * (1.0 - 0.3 * s));
  }
  Organ o;
  o.kind = OrganKind::Stem;
  o.mesh = core::sweep_tube(stem.axis, stem.radii, {.segments = 2 * de + 4});
  o.skeleton = stem.axis;
  o.material = material(Vec3(0.16, 0.34, 0.08), 0.55, false,
                        std::make_shared<const core::Image>(disturbed_texture(Vec3(0.16, 0.34, 0.08), 0.06, r, 32)));
  o.attributes["length"] = len;
  stem.organ = plant.add(std::move(o));
  return stem;
}

/// Disc florets by Vogel's model: floret i at radius R sqrt(i / N), angle i * 137.5 degrees,
/// on the dome; the youngest (inner) ones greener. One mesh with the receptacle.
void add_florets(const BuildInputs& in, Organ& o, double h, double R) {
  const ParamSet& P = in.P;
  const int N = P.integer("capitulum.florets");
  if (N <= 0) return;
  const double dome = P.num("capitulum.dome") * R;
  const double golden = core::kPi * (3.0 - std::sqrt(5.0));
  const double spacing = R * std::sqrt(core::kPi / N);
  const Vec3 outer = P.color("capitulum.floret_color"), inner = P.color("capitulum.center_color");
  core::TriangleMesh unit = core::icosphere(1.0, N > 300 ? 0 : 1);
  core::TriangleMesh florets;
  core::Random r = in.root.fork(3);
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

/// Receptacle: a surface of revolution from MinWidth at the base through MaxWidth to a domed
/// top of the given height (Table 2), or the disc of a capitulum covered in florets.
Receptacle build_receptacle(const BuildInputs& in, const Stem& stem, flower::Plant& plant) {
  const ParamSet& P = in.P;
  const double u = in.u;
  Receptacle rec;
  const double wmin = 0.5 * P.num("receptacle.min_width") * u, wmax = 0.5 * P.num("receptacle.max_width") * u;
  const double h = P.num("receptacle.height") * u;
  const int de = P.integer("receptacle.divide_extent");
  core::Random r = in.root.fork(2);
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
  rec.top_y = cap ? h : 0.9 * h;
  if (cap) add_florets(in, o, h, R);
  if (stem.organ >= 0) {
    o.parent = stem.organ;
    o.local.translation = stem.axis.points.back();
    o.local.rotation = core::rotation_between(Vec3::UnitY(), stem.axis.tangents().back());
  }
  rec.organ = plant.add(std::move(o));
  plant.inflorescence.flowers.push_back({"flower.0", rec.organ});
  return rec;
}

/// Sepals on a ring under the petals. Like the petals they turn from their closed angle,
/// clasping the bud, to their open angle as the flower opens (same x_t, same Eq. 3-4).
std::vector<PetalPlacement> build_sepals(const BuildInputs& in, int receptacle, double x, flower::Plant& plant) {
  const ParamSet& P = in.P;
  const double u = in.u;
  std::vector<PetalPlacement> sepals;
  const int n = P.integer("sepals.num");
  if (n == 0) return sepals;
  core::Random r = in.root.fork(4);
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
  return sepals;
}

/// The petals of the flower in one bloom state, for fit_sepals.
struct PetalsAt {
  double x;
  core::TriangleMesh petals;
  std::vector<core::Bounds> boxes;  // a triangle's
};

/// Whether `sepal` crosses the petals: only the petal triangles whose boxes meet the sepal's
/// go to the exact test.
bool crosses(const PetalsAt& st, const core::TriangleMesh& sepal) {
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
}

/// Whether every sepal, its closed angle lifted by `lift`, is clear of the petals in every
/// state; leaves the sepals' rotations at the trial.
bool sepals_clear_at(const std::vector<PetalsAt>& states, const std::vector<PetalPlacement>& sepals, double lift, flower::Plant& plant) {
  for (const PetalsAt& st : states)
    for (const PetalPlacement& pl : sepals) {
      PetalPlacement trial = pl;
      trial.close = std::min(pl.close + lift, pl.open);
      plant.organs[pl.organ].local.rotation = ring_rotation(trial, st.x);
      if (crosses(st, plant.world_mesh(pl.organ))) return false;
    }
  return true;
}

/// Opens the sepals' closed angle from sepals.close_angle until, in the bud and on the way
/// to the open flower, no sepal crosses a petal: a sepal clasps the bud from outside, and
/// the bud's outer petals bulge by an amount only their posed meshes know. To 4 degrees,
/// up to the open angle; bloom states 0, 1/4, 1/2 and 3/4 are checked (a sample: states
/// between them are not proved clear), where the petals' own angles and shapes are blended
/// by Eq. 2-4 as the sepals' are.
void fit_sepals(const BuildInputs& in, const PetalSet& set, double x, std::vector<PetalPlacement>& sepals, flower::Plant& plant) {
  const ParamSet& P = in.P;
  if (sepals.empty() || set.petals.empty() || x >= 1.0) return;
  const double open_angle = core::deg_to_rad(P.num("sepals.open_angle"));
  const double first = core::deg_to_rad(P.num("sepals.close_angle"));
  if (first >= open_angle) return;
  std::vector<PetalsAt> states;
  // The same states whatever x is, so a flower part open and the bloom's frame at its state
  // have the same sepals.
  for (double xs : {0.0, 0.25, 0.5, 0.75}) {
    pose_petals(set, xs, plant);
    PetalsAt st{xs, {}, {}};
    for (const PetalPlacement& pl : set.petals) st.petals.append(plant.world_mesh(pl.organ));
    for (const core::Triangle& t : st.petals.triangles) {
      core::Bounds b;
      for (int c : t) b.add(st.petals.positions[static_cast<size_t>(c)]);
      st.boxes.push_back(b);
    }
    states.push_back(std::move(st));
  }
  // The first clear lift in steps of 12 degrees, then the least clear one of 4 degree steps
  // below it. Where none is clear below the open angle, the sepals close no further than it.
  const double coarse = core::deg_to_rad(12.0), fine = core::deg_to_rad(4.0);
  double lift = 0.0;  // added to every sepal's closed angle
  while (first + lift < open_angle && !sepals_clear_at(states, sepals, lift, plant)) lift += coarse;
  if (first + lift >= open_angle) lift = open_angle - first;
  for (double below = lift - 2.0 * fine; lift > 0.0 && below < lift; below += fine) {
    if (below > 0.0 && sepals_clear_at(states, sepals, below, plant)) {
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

/// The cells of width `cell` inside the receptacle's top (radius `disc`), indexed along a
/// spiral from the central cell (Fig. 7), outside the pistil's base (radius `pistil_r`).
std::vector<Vec2> stamen_cells(double disc, double cell, double pistil_r) {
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
  return usable;
}

/// Stamens in the spiral cells of the receptacle top (Fig. 7, Eq. 1), on a disc about as wide
/// as the petal ring of radius `rim_r`.
void build_stamens(const BuildInputs& in, const Receptacle& rec, double rim_r, flower::Plant& plant) {
  const ParamSet& P = in.P;
  const double u = in.u;
  if (P.flag("capitulum.enabled")) return;
  int n = P.integer("stamens.num");
  if (n == 0) return;
  core::Random r = in.root.fork(6).fork(static_cast<uint64_t>(P.integer("stamens.random_seed")));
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
  const std::vector<Vec2> usable = stamen_cells(disc, cell, pistil_r);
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
    o.parent = rec.organ;
    o.local.translation = Vec3(c.x(), rec.top_y * 0.98, c.y());
    const double out = std::atan2(c.y(), c.x());
    const double tilt = core::deg_to_rad(8.0 + 22.0 * c.norm() / disc);
    // The random rotation of the paper, about the stamen's own axis, then a tilt outward.
    o.local.rotation = about(Vec3::UnitY(), -out) * about(Vec3::UnitZ(), -tilt) * about(Vec3::UnitY(), r.uniform(-0.4, 0.4));
    o.attributes["cell"] = static_cast<double>(s);
    plant.add(std::move(o));
  }
}

void build_pistil(const BuildInputs& in, const Receptacle& rec, flower::Plant& plant) {
  const ParamSet& P = in.P;
  const double u = in.u;
  const double len = P.num("pistil.length") * u;
  if (len <= 0.0) return;
  core::Random r = in.root.fork(7);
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
  o.parent = rec.organ;
  o.local.translation = Vec3(0, 0.8 * rec.top_y, 0);
  plant.add(std::move(o));
}

LeafTextureParams leaf_texture_params(const ParamSet& P) {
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
  return lt;
}

/// Leaves in layers around the stem (Table 9, Fig. 5), or round the receptacle without one.
void build_leaves(const BuildInputs& in, const Stem& stem, int receptacle, flower::Plant& plant) {
  const ParamSet& P = in.P;
  const double u = in.u;
  const int nl = P.integer("leaves.layer_num");
  const auto& counts = P.list("leaves.layer_x_num");
  const auto& sizes = P.list("leaves.layer_x_size");
  const double len = stem.organ >= 0 ? stem.axis.length() : 0.0;
  const LeafTextureParams lt = leaf_texture_params(P);
  core::Random rl = in.root.fork(8);
  for (int k = 0; k < nl; ++k) {
    const int n = static_cast<int>(counts[k]);
    if (n == 0) continue;
    core::Random r = in.root.fork(200 + k);
    const OutlineParams op = outline(in, "leaf", sizes[k]);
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
      if (stem.organ >= 0) {
        o.parent = stem.organ;
        // Base on the stem surface at height h (arc length along the axis).
        const Vec3 c = stem.axis.point_at(std::clamp(h, 0.0, 0.95 * len));
        const int ai = std::min(static_cast<int>(stem.radii.size()) - 1, static_cast<int>(std::clamp(h / len, 0.0, 1.0) * (stem.radii.size() - 1)));
        o.local.translation = c + (0.8 * stem.radii[ai] + P.num("leaves.radius") * u) * radial;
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

}  // namespace

BuiltFlower build_flower(const ParamSet& P, uint64_t seed, double x) {
  const BuildInputs in{P, core::Random(seed), P.num("flower.scale")};
  BuiltFlower f;
  const Stem stem = build_stem(in, f.plant);
  const Receptacle rec = build_receptacle(in, stem, f.plant);
  f.sepals = build_sepals(in, rec.organ, x, f.plant);
  f.petals = build_petals(in, rec.organ, rec.top_y, x, f.plant);
  build_stamens(in, rec, f.petals.rim_r, f.plant);
  build_pistil(in, rec, f.plant);
  build_leaves(in, stem, rec.organ, f.plant);
  fit_sepals(in, f.petals, x, f.sepals, f.plant);
  pose_petals(f.petals, x, f.plant);
  f.plant.name = "flower";
  f.plant.check();
  return f;
}

}  // namespace detail

flower::Plant generate_flower(const ParamSet& params, uint64_t seed, const FlowerOptions& opt) {
  const double x = opt.open < 0.0 ? params.num("flower.open") : opt.open;
  if (!(x >= 0.0 && x <= 1.0)) throw InputError("open = " + std::to_string(x) + " is outside [0, 1]");
  return std::move(detail::build_flower(params, seed, x).plant);
}

}  // namespace anthesis::procedural
