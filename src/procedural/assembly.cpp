#include "procedural/assembly.h"

#include <cmath>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/shapes.h"

namespace anthesis::procedural {

using core::Quat;
using core::Vec3;
using core::Vec4;
using flower::Organ;
using flower::OrganKind;

namespace {

void range(const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InputError(std::string("flower.") + name + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
}

Quat about(const Vec3& axis, double deg) { return Quat(Eigen::AngleAxisd(core::deg_to_rad(deg), axis)); }

/// Orientation of a sheet whose base sits on a ring: rotate by `azimuth` about the axis (+Y)
/// and open by `open` degrees from it. The sheet's vein (+X) then points outward and up, its
/// upper face (+Y) toward the axis.
Quat ring_orientation(double azimuth, double open) {
  return about(Vec3::UnitY(), -azimuth) * about(Vec3::UnitZ(), 90.0 - open);
}

flower::Material plain(const Vec3& c, double roughness, bool sheet) {
  flower::Material m;
  m.base_color = Vec4(c.x(), c.y(), c.z(), 1.0);
  m.roughness = roughness;
  m.double_sided = sheet;
  return m;
}

SheetParams scaled(SheetParams p, double s) {
  p.length *= s;
  p.width *= s;
  return p;
}

}  // namespace

void check_flower_params(const FlowerParams& p) {
  range("petal_count", p.petal_count, 5, 12);
  check_sheet_params(p.petal, "flower.petal");
  range("petal_open", p.petal_open, 0, 150);
  range("inner_open", p.inner_open, 0, 150);
  range("petal_size_random", p.petal_size_random, 0, 0.5);
  range("petal_angle_random", p.petal_angle_random, 0, 30);
  range("sepal_count", p.sepal_count, 0, 12);
  check_sheet_params(p.sepal, "flower.sepal");
  range("sepal_open", p.sepal_open, 0, 170);
  range("stamen_count", p.stamen_count, 0, 60);
  range("stamen_length", p.stamen_length, 1e-4, 1);
  range("stamen_tilt", p.stamen_tilt, 0, 80);
  range("pistil_length", p.pistil_length, 1e-4, 1);
  range("receptacle_diameters.x", p.receptacle_diameters.x(), 1e-4, 1);
  range("receptacle_diameters.y", p.receptacle_diameters.y(), 1e-4, 1);
  range("receptacle_diameters.z", p.receptacle_diameters.z(), 1e-4, 1);
  range("stem_height", p.stem_height, 0.005, 10);
  range("stem_radius", p.stem_radius, 1e-4, 0.5);
  range("stem_sway", p.stem_sway, 0, 1);
  range("leaf_count", p.leaf_count, 0, 8);
  check_sheet_params(p.leaf, "flower.leaf");
  range("leaf_rise", p.leaf_rise, -60, 89);
}

flower::Plant generate_flower(const FlowerParams& p, uint64_t seed) {
  check_flower_params(p);
  const core::Random root(seed);
  flower::Plant plant;
  plant.name = "flower";

  // Stem: a swept tube that leans gently and turns upright again near the top.
  core::Random rs = root.fork(1);
  const double lean = rs.uniform(0.0, 2.0 * core::kPi);
  const Vec3 side(std::cos(lean), 0.0, std::sin(lean));
  core::Polyline axis;
  const int stem_rings = 28;
  for (int i = 0; i < stem_rings; ++i) {
    const double s = static_cast<double>(i) / (stem_rings - 1);
    axis.points.push_back(Vec3(0, p.stem_height * s, 0) + side * p.stem_sway * std::sin(0.5 * core::kPi * s) * s);
  }
  std::vector<double> radii;
  for (int i = 0; i < stem_rings; ++i) radii.push_back(p.stem_radius * (1.0 - 0.25 * i / (stem_rings - 1)));
  Organ stem;
  stem.kind = OrganKind::Stem;
  stem.mesh = core::sweep_tube(axis, radii, {.segments = 14});
  stem.skeleton = axis;
  stem.material = plain(p.stem_color, 0.55, false);
  stem.attributes["height"] = p.stem_height;
  const int stem_index = plant.add(std::move(stem));
  const Vec3 top = axis.points.back();
  const Vec3 top_dir = axis.tangents().back();

  // Receptacle at the stem's top, its +Y along the stem's end.
  Organ rec;
  rec.kind = OrganKind::Receptacle;
  const Vec3 rd = p.receptacle_diameters;
  core::Random rr = root.fork(2);
  rec.mesh = oriented_ellipsoid(rd, Vec3(0, 0.25 * rd.y(), 0), Vec3::UnitY(), 0.02, rr);
  rec.material = plain(p.receptacle_color, 0.6, false);
  rec.parent = stem_index;
  rec.local.translation = top;
  rec.local.rotation = core::rotation_between(Vec3::UnitY(), top_dir);
  const int rec_index = plant.add(std::move(rec));
  plant.inflorescence.flowers.push_back({"flower.0", rec_index});
  const double rim_y = 0.5 * rd.y();      // height of the petal ring in the receptacle frame
  const double rim_r = 0.32 * rd.x();     // its radius

  // Sepals below the petals.
  for (int i = 0; i < p.sepal_count; ++i) {
    core::Random r = root.fork(100 + i);
    const double az = 360.0 * (i + 0.5) / p.sepal_count + r.jitter(p.petal_angle_random);
    Organ o;
    o.kind = OrganKind::Sepal;
    const Sheet s = build_sheet(sheet_outline(p.sepal, r), p.sepal, r);
    o.mesh = s.mesh;
    o.skeleton = s.vein;
    o.material = plain(p.sepal_color, 0.6, true);
    o.parent = rec_index;
    const double a = core::deg_to_rad(az);
    o.local.translation = Vec3(0.42 * rd.x() * std::cos(a), 0.2 * rd.y(), 0.42 * rd.x() * std::sin(a));
    o.local.rotation = ring_orientation(az, p.sepal_open + r.jitter(p.petal_angle_random));
    plant.add(std::move(o));
  }

  // Petals: one textured material shared by all.
  core::Random rt = root.fork(3);
  auto texture = std::make_shared<const core::Image>(petal_texture(p.texture, rt));
  flower::Material petal_mat;
  petal_mat.base_color = Vec4(1, 1, 1, 1);
  petal_mat.roughness = 0.5;
  petal_mat.double_sided = true;
  petal_mat.texture = texture;
  const bool two_whorls = p.petal_count % 2 == 0;
  for (int i = 0; i < p.petal_count; ++i) {
    core::Random r = root.fork(200 + i);
    const bool inner = two_whorls && i % 2 == 1;
    const double az = 360.0 * i / p.petal_count + r.jitter(p.petal_angle_random);
    const double open = (inner ? p.inner_open : p.petal_open) + r.jitter(p.petal_angle_random);
    const double size = (inner ? 0.94 : 1.0) * (1.0 + r.jitter(p.petal_size_random));
    const SheetParams sp = scaled(p.petal, size);
    const Sheet s = build_sheet(sheet_outline(sp, r), sp, r);
    Organ o;
    o.kind = OrganKind::Petal;
    o.mesh = s.mesh;
    o.skeleton = s.vein;
    o.material = petal_mat;
    o.parent = rec_index;
    const double a = core::deg_to_rad(az);
    // Inner petals sit a little higher and closer in, so the whorls do not cut each other.
    const double rad = inner ? 0.8 * rim_r : rim_r;
    o.local.translation = Vec3(rad * std::cos(a), rim_y + (inner ? 0.12 * rd.y() : 0.0), rad * std::sin(a));
    o.local.rotation = ring_orientation(az, open);
    o.attributes["whorl"] = inner ? 1.0 : 0.0;
    o.attributes["open_angle"] = open;
    plant.add(std::move(o));
  }

  // Stamens: filament and anther in one closed mesh each, in a ring inside the petals.
  for (int i = 0; i < p.stamen_count; ++i) {
    core::Random r = root.fork(300 + i);
    const double az = 360.0 * i / p.stamen_count + r.jitter(360.0 / p.stamen_count * 0.25);
    TubeParams tp;
    tp.length = p.stamen_length * (1.0 + r.jitter(0.12));
    tp.base_radius = 0.00032;
    tp.tip_radius = 0.00022;
    tp.bend = core::deg_to_rad(15.0 + r.jitter(8.0));
    tp.rings = 8;
    tp.segments = 7;
    const Tube t = build_tube(tp, r, "flower.stamen");
    Organ o;
    o.kind = OrganKind::Stamen;
    o.mesh = t.mesh;
    o.mesh.colors.assign(o.mesh.positions.size(), Vec4(p.filament_color.x(), p.filament_color.y(), p.filament_color.z(), 1));
    core::TriangleMesh anther =
        oriented_ellipsoid(Vec3(0.0011, 0.0024, 0.0011), t.tip + 0.0008 * t.tip_direction, t.tip_direction, 0.03, r, 6, 10);
    anther.colors.assign(anther.positions.size(), Vec4(p.anther_color.x(), p.anther_color.y(), p.anther_color.z(), 1));
    o.mesh.append(anther);
    o.skeleton = t.axis;
    o.material = plain(Vec3(1, 1, 1), 0.55, false);
    o.parent = rec_index;
    const double a = core::deg_to_rad(az);
    o.local.translation = Vec3(0.2 * rd.x() * std::cos(a), 0.45 * rd.y(), 0.2 * rd.x() * std::sin(a));
    o.local.rotation = about(Vec3::UnitY(), -az) * about(Vec3::UnitZ(), -p.stamen_tilt);
    plant.add(std::move(o));
  }

  // Pistil: ovary, style and a three-lobed stigma.
  {
    core::Random r = root.fork(400);
    TubeParams tp;
    tp.length = p.pistil_length;
    tp.base_radius = 0.0009;
    tp.tip_radius = 0.0005;
    tp.bend = r.jitter(0.08);
    tp.rings = 10;
    tp.segments = 10;
    const Tube t = build_tube(tp, r, "flower.pistil");
    Organ o;
    o.kind = OrganKind::Pistil;
    o.mesh = t.mesh;
    for (int k = 0; k < 3; ++k) {
      const double a = 2.0 * core::kPi * k / 3.0;
      const Vec3 dir = (t.tip_direction + 0.9 * Vec3(std::cos(a), 0.0, std::sin(a))).normalized();
      o.mesh.append(oriented_ellipsoid(Vec3(0.0009, 0.0026, 0.0009), t.tip + 0.0009 * dir, dir, 0.02, r, 6, 8));
    }
    o.mesh.append(oriented_ellipsoid(Vec3(0.0034, 0.004, 0.0034), Vec3(0, 0.0012, 0), Vec3::UnitY(), 0.02, r, 8, 12));
    o.skeleton = t.axis;
    o.material = plain(p.pistil_color, 0.5, false);
    o.parent = rec_index;
    o.local.translation = Vec3(0, 0.35 * rd.y(), 0);
    plant.add(std::move(o));
  }

  // Leaves on the stem, alternating sides, drooping from a rising base.
  for (int i = 0; i < p.leaf_count; ++i) {
    core::Random r = root.fork(500 + i);
    const double s = 0.3 + 0.25 * i / std::max(1, p.leaf_count - 1) + r.jitter(0.03);
    const int ai = std::min(stem_rings - 1, static_cast<int>(s * (stem_rings - 1)));
    const double az = core::rad_to_deg(lean) + 90.0 + 180.0 * i + r.jitter(20.0);
    const double a = core::deg_to_rad(az);
    const SheetParams lp = scaled(p.leaf, 1.0 + r.jitter(0.1));
    const Sheet sh = build_sheet(sheet_outline(lp, r), lp, r);
    Organ o;
    o.kind = OrganKind::Leaf;
    o.mesh = sh.mesh;
    o.skeleton = sh.vein;
    o.material = plain(p.leaf_color, 0.5, true);
    o.parent = stem_index;
    o.local.translation = axis.points[ai] + 0.8 * radii[ai] * Vec3(std::cos(a), 0.0, std::sin(a));
    o.local.rotation = ring_orientation(az, 90.0 - p.leaf_rise);
    plant.add(std::move(o));
  }
  plant.check();
  return plant;
}

}  // namespace anthesis::procedural
