#include "structure/mapping.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/shapes.h"
#include "core/simplify.h"

namespace anthesis::structure {

using core::Mat3;
using core::Mat4;
using core::Transform;
using core::TriangleMesh;
using core::Vec3;
using flower::OrganKind;

namespace {

Transform frame(const Vec3& origin, const Vec3& x, const Vec3& y, double scale) {
  Mat3 r;
  r.col(0) = x.normalized();
  r.col(1) = y.normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  Transform t;
  t.translation = origin;
  t.rotation = core::Quat(r).normalized();
  t.scale = Vec3::Constant(scale);
  return t;
}

Vec3 perpendicular_to(const Vec3& dir, const Vec3& hint) {
  Vec3 p = hint - hint.dot(dir) * dir;
  return p.norm() > 1e-9 ? Vec3(p.normalized()) : core::any_perpendicular(dir);
}

/// Meshes of components simplified to a ratio, shared between the organs that use them.
class LodCache {
 public:
  explicit LodCache(const MappingOptions& opt) : opt_(opt) {}
  /// Ratios are rounded to tenths so that flowers of similar sizes share their meshes.
  const TriangleMesh& get(const Component& c, double ratio) {
    ratio = opt_.lod ? std::clamp(std::ceil(ratio * 10.0) / 10.0, opt_.lod_min_ratio, 1.0) : 1.0;
    const auto key = std::make_pair(&c, static_cast<int>(std::lround(ratio * 100)));
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    TriangleMesh m = c.mesh;
    if (ratio < 1.0) {
      core::SimplifyOptions so;
      so.ratio = ratio;
      so.max_error = 0.01;
      m = core::simplify(c.mesh, so).mesh;
      m.compute_normals();
    }
    return cache_.emplace(key, std::move(m)).first->second;
  }

 private:
  MappingOptions opt_;
  std::map<std::pair<const Component*, int>, TriangleMesh> cache_;
};

flower::Organ organ_from(const Component& c, const TriangleMesh& mesh) {
  flower::Organ o;
  o.kind = c.kind;
  o.mesh = mesh;
  o.material = c.material;
  if (c.skeleton.size() >= 2) o.skeleton = c.skeleton;
  if (!c.name.empty()) o.attributes["component"] = c.name;
  return o;
}

Component default_receptacle() {
  Component c;
  c.kind = OrganKind::Receptacle;
  c.mesh = core::surface_of_revolution({{0.0, 0.0}, {0.6, 0.15}, {1.0, 0.5}, {0.8, 0.85}, {0.0, 1.0}}, {24});
  for (int i = 0; i <= 4; ++i) c.skeleton.points.push_back(Vec3(0, i / 4.0, 0));
  c.length = 1.0;
  c.material = default_material(OrganKind::Receptacle);
  c.name = "default receptacle";
  return c;
}

Component default_stem() {
  Component c;
  c.kind = OrganKind::Stem;
  for (int i = 0; i <= 8; ++i) c.skeleton.points.push_back(Vec3(0, i / 8.0, 0));
  std::vector<double> radii;
  for (int i = 0; i <= 8; ++i) radii.push_back(0.02 - 0.008 * i / 8.0);
  c.mesh = core::sweep_tube(c.skeleton, radii);
  c.length = 1.0;
  c.material = default_material(OrganKind::Stem);
  c.name = "default stem";
  return c;
}

const Component* component_for(const ComponentSet& set, OrganKind kind) {
  if (const Component* c = set.find(kind)) return c;
  if (kind == OrganKind::Sepal) return set.find(OrganKind::Petal);
  if (kind == OrganKind::Petal) return set.find(OrganKind::Sepal);
  return nullptr;
}

/// `scale`: how much the whole flower is scaled where it goes (1 solitary); each component is
/// simplified by its own final scale (drawn length to mapped length) squared, since a mesh
/// drawn with a given number of triangles needs that many fewer at a smaller size.
flower::Plant map_flower_lod(const ComponentSet& set, const FloralDiagram& floral, const MappingOptions& opt, double scale,
                             LodCache& cache, const Component& fallback_receptacle) {
  const std::vector<FloralSite> sites = layout(floral);
  const Component* rec = set.find(OrganKind::Receptacle);
  if (!rec) rec = &fallback_receptacle;
  double dmax = 0;
  for (const FloralSite& s : sites)
    if (s.kind != OrganKind::Pistil) dmax = std::max(dmax, Vec3(s.base.x(), 0, s.base.z()).norm());
  const double target = std::max({dmax * 1.3, 0.15 * floral.pistil_size, 1e-4});
  double native = 0;
  for (const Vec3& p : rec->mesh.positions) native = std::max(native, std::hypot(p.x(), p.z()));
  if (!(native > 0)) throw InputError("receptacle component has no width");
  const double sr = target / native;
  const double height = sr * rec->length;
  auto top_at = [&](double d) {
    double best = -1, top = 0;
    for (const Vec3& p : rec->mesh.positions) {
      top = std::max(top, p.y() * sr);
      if (std::hypot(p.x(), p.z()) * sr >= 0.9 * std::min(d, target)) best = std::max(best, p.y() * sr);
    }
    return best < 0 ? top : best;
  };

  flower::Plant plant;
  flower::Organ ro = organ_from(*rec, cache.get(*rec, std::pow(scale * sr, 2.0)));
  ro.local.scale = Vec3::Constant(sr);
  plant.add(std::move(ro));
  const Mat4 rec_inv = plant.world_matrix(0).inverse();
  std::string left_out;  // rings of the diagram no drawn component fills: a flower may lack organs
  for (const FloralSite& site0 : sites) {
    const Component* c = component_for(set, site0.kind);
    if (!c) {
      const std::string kind(flower::organ_kind_name(site0.kind));
      if (left_out.find(kind) == std::string::npos) left_out += (left_out.empty() ? "" : ", ") + kind;
      continue;
    }
    FloralSite site = site0;
    site.base.y() = top_at(Vec3(site.base.x(), 0, site.base.z()).norm()) - opt.sink * height;
    flower::Organ o = organ_from(*c, cache.get(*c, std::pow(scale * site.size / c->length, 2.0)));
    o.kind = site0.kind;  // a petal drawn once may stand in for the calyx
    if (c->kind != site0.kind && site0.kind == OrganKind::Sepal) o.material.base_color = default_material(OrganKind::Sepal).base_color;
    o.parent = 0;
    o.local = Transform::from_matrix(rec_inv * map_onto_site(*c, site).matrix());
    if (site.whorl >= 0) {
      o.attributes["whorl"] = static_cast<double>(site.whorl);
      o.attributes["index"] = static_cast<double>(site.index);
    }
    plant.add(std::move(o));
  }
  // Said on the receptacle, for the tool to tell: "the diagram's stamen ring was left out".
  if (!left_out.empty()) plant.organs[0].attributes["rings_left_out"] = left_out;
  return plant;
}

}  // namespace

bool can_map(OrganKind component, OrganKind destination) {
  switch (destination) {
    case OrganKind::Petal:
    case OrganKind::Sepal: return component == OrganKind::Petal || component == OrganKind::Sepal;
    case OrganKind::Stamen: return component == OrganKind::Stamen;
    case OrganKind::Pistil: return component == OrganKind::Pistil;
    case OrganKind::Stem: return component == OrganKind::Stem;
    case OrganKind::Receptacle: return component == OrganKind::Receptacle;
    default: return false;
  }
}

Transform map_onto_site(const Component& c, const FloralSite& site) {
  if (!can_map(c.kind, site.kind))
    throw InputError("a " + std::string(flower::organ_kind_name(c.kind)) + " component cannot go onto a " +
                     std::string(flower::organ_kind_name(site.kind)) + " site");
  if (!(c.length > 0)) throw InputError("component '" + c.name + "' has zero length");
  const double s = site.size / c.length;
  if (flower::is_sheet(c.kind)) return frame(site.base, site.direction, site.normal, s);
  return frame(site.base, perpendicular_to(site.direction, site.normal), site.direction, s);
}

Transform map_onto_axis(const Component& c, const DiagramAxis& axis) {
  if (c.kind != OrganKind::Stem)
    throw InputError("a " + std::string(flower::organ_kind_name(c.kind)) + " component cannot go onto a stem or branch");
  if (!(c.length > 0)) throw InputError("stem component '" + c.name + "' has zero length");
  const Vec3 dir = axis.direction();
  return frame(axis.start, perpendicular_to(dir, axis.side), dir, axis.length() / c.length);
}

const Component* ComponentSet::find(OrganKind kind) const {
  for (const Component& c : components)
    if (c.kind == kind) return &c;
  return nullptr;
}

flower::Plant map_flower(const ComponentSet& set, const FloralDiagram& floral, const MappingOptions& opt) {
  LodCache cache(opt);
  const Component rec = default_receptacle();
  return map_flower_lod(set, floral, opt, 1.0, cache, rec);
}

flower::Plant map_plant(const ComponentSet& set, const FloralDiagram& floral, const InflorescenceDiagram* inflorescence,
                        const MappingOptions& opt) {
  if (!(opt.lod_min_ratio > 0 && opt.lod_min_ratio <= 1))
    throw InputError("lod_min_ratio = " + std::to_string(opt.lod_min_ratio) + " is outside (0, 1]");
  LodCache cache(opt);
  const Component fallback_rec = default_receptacle();
  const Component fallback_stem = default_stem();
  const Component* stem = set.find(OrganKind::Stem);
  if (!stem) stem = &fallback_stem;
  flower::Plant plant;
  plant.name = "sketched plant";

  auto add_flower = [&](const flower::Plant& f, const Mat4& world, int parent, const std::string& name) {
    const int offset = static_cast<int>(plant.organs.size());
    const Mat4 parent_inv = parent >= 0 ? Mat4(plant.world_matrix(parent).inverse()) : Mat4(Mat4::Identity());
    for (size_t i = 0; i < f.organs.size(); ++i) {
      flower::Organ o = f.organs[i];
      if (o.parent < 0) {
        o.parent = parent;
        o.local = Transform::from_matrix(parent_inv * world * o.local.matrix());
      } else {
        o.parent += offset;
      }
      o.attributes["flower"] = name;
      plant.add(std::move(o));
    }
    plant.inflorescence.flowers.push_back({name, offset});
  };
  auto flower_radius = [](const flower::Plant& f) {
    double r = 0;
    for (size_t i = 0; i < f.organs.size(); ++i)
      for (const Vec3& p : f.world_mesh(static_cast<int>(i)).positions) r = std::max(r, std::hypot(p.x(), p.z()));
    return r;
  };

  if (!inflorescence) {
    plant.inflorescence.type = "solitary";
    flower::Organ so = organ_from(*stem, stem->mesh);
    const int s = plant.add(std::move(so));
    const core::Polyline& sk = stem->skeleton;
    const Vec3 tip = sk.points.back();
    const Vec3 dir = sk.tangents().back();
    const flower::Plant f = map_flower_lod(set, floral, opt, 1.0, cache, fallback_rec);
    const double sink = 0.3 * stem->mesh.bounds().extent().x();
    add_flower(f, frame(tip - std::min(sink, 0.02 * stem->length) * dir, perpendicular_to(dir, Vec3::UnitX()), dir, 1.0).matrix(), s,
               "flower.0");
    plant.check();
    return plant;
  }

  const InflorescenceLayout lay = layout(*inflorescence);
  plant.inflorescence.type = std::string(inflorescence_type_name(inflorescence->type)) + (inflorescence->grafts.empty() ? "" : " (compound)");
  double max_len = 0;
  for (const DiagramAxis& a : lay.axes) max_len = std::max(max_len, a.length());
  std::vector<int> organ_of(lay.axes.size(), -1);
  for (size_t i = 0; i < lay.axes.size(); ++i) {
    const DiagramAxis& a = lay.axes[i];
    const int parent = a.parent < 0 ? -1 : organ_of[static_cast<size_t>(a.parent)];
    if (!(a.length() > 1e-9 * max_len)) {  // a sessile flower: nothing to draw
      organ_of[i] = parent;
      continue;
    }
    flower::Organ o = organ_from(*stem, cache.get(*stem, std::pow(a.length() / stem->length, 2.0)));
    o.parent = parent;
    const Mat4 world = map_onto_axis(*stem, a).matrix();
    o.local = Transform::from_matrix((parent >= 0 ? Mat4(plant.world_matrix(parent).inverse()) : Mat4(Mat4::Identity())) * world);
    o.attributes["axis"] = a.id;
    organ_of[i] = plant.add(std::move(o));
  }
  // Flowers of similar size share one template (the scale rounded to a tenth of an octave).
  std::map<int, flower::Plant> templates;
  const flower::Plant native = map_flower_lod(set, floral, opt, 1.0, cache, fallback_rec);
  const double native_radius = flower_radius(native);
  for (size_t k = 0; k < lay.flowers.size(); ++k) {
    const DiagramFlower& df = lay.flowers[k];
    const double scale = df.size / native_radius;
    const int bucket = static_cast<int>(std::floor(std::log2(std::max(scale, 1e-9)) * 10.0));
    auto it = templates.find(bucket);
    if (it == templates.end())
      it = templates.emplace(bucket, map_flower_lod(set, floral, opt, std::exp2((bucket + 1) / 10.0), cache, fallback_rec)).first;
    const Vec3 base = df.base - 0.05 * df.size * df.direction;
    add_flower(it->second, frame(base, perpendicular_to(df.direction, df.side), df.direction, scale).matrix(),
               organ_of[static_cast<size_t>(df.axis)], "flower." + df.id);
  }
  plant.check();
  return plant;
}

flower::Plant diagram_model(const InflorescenceLayout& lay) {
  flower::Plant plant;
  plant.name = "inflorescence diagram";
  double max_len = 0;
  for (const DiagramAxis& a : lay.axes) max_len = std::max(max_len, a.length());
  const double r = std::max(max_len, 1e-3) * 0.006;
  for (const DiagramAxis& a : lay.axes) {
    if (!(a.length() > 0)) continue;
    flower::Organ o;
    o.kind = OrganKind::Stem;
    o.mesh = core::sweep_tube(core::Polyline{{a.start, a.end}, false}, {a.is_stem ? 1.5 * r : r}, {10});
    o.material.base_color = {0.1, 0.35, 0.08, 1.0};
    o.attributes["axis"] = a.id;
    plant.add(std::move(o));
  }
  for (const DiagramFlower& f : lay.flowers) {
    flower::Organ o;
    o.kind = OrganKind::Other;
    o.mesh = core::icosphere(f.size, 2, f.base + f.direction * f.size);
    o.material.base_color = {0.85, 0.2, 0.25, 1.0};
    o.attributes["flower"] = f.id;
    plant.add(std::move(o));
  }
  return plant;
}

}  // namespace anthesis::structure
