// A CT session's clicks in index space, organ names, and index-space meshes as plant organs.
#include "ct/session_index.h"

#include <cstdio>

#include "core/error.h"

namespace anthesis::ct {

namespace {
std::string describe(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f) mm", p.x(), p.y(), p.z());
  return buf;
}
}  // namespace

std::vector<Vec3> session_points_to_index(const Preprocessed& pre, const std::vector<Vec3>& mm, const std::string& field) {
  std::vector<Vec3> out;
  out.reserve(mm.size());
  for (size_t i = 0; i < mm.size(); ++i) {
    const Vec3 q = pre.grid.index_of(mm[i]);
    if (!mm[i].allFinite() || !pre.inside(q))
      throw InputError("session." + field + "[" + std::to_string(i) + "] " + describe(mm[i]) + " is outside the volume");
    out.push_back(q);
  }
  return out;
}

std::string shaft_name(const flower::CtShaft& s, bool pistil, size_t index) {
  return s.organ.empty() ? std::string(pistil ? "pistil." : "stamen.") + std::to_string(index) : s.organ;
}

std::string sheet_name(const flower::CtSheet& s, size_t index) {
  return s.organ.empty() ? std::string(flower::organ_kind_name(s.kind)) + "." + std::to_string(index) : s.organ;
}

flower::Material ct_material(flower::OrganKind kind) {
  using flower::OrganKind;
  flower::Material m;
  switch (kind) {
    case OrganKind::Stem: m.base_color = core::Vec4(0.30, 0.55, 0.25, 1); break;
    case OrganKind::Receptacle: m.base_color = core::Vec4(0.45, 0.65, 0.30, 1); break;
    case OrganKind::Pistil: m.base_color = core::Vec4(0.80, 0.75, 0.35, 1); break;
    case OrganKind::Stamen: m.base_color = core::Vec4(0.90, 0.70, 0.20, 1); break;
    default: m.base_color = core::Vec4(0.85, 0.55, 0.65, 1); break;
  }
  return m;
}

flower::Organ ct_organ(const volume::Grid& grid, const core::TriangleMesh& index_mesh, flower::OrganKind kind, const std::string& name) {
  flower::Organ o;
  o.kind = kind;
  o.mesh = index_mesh;
  for (Vec3& p : o.mesh.positions) p = flower::plant_point_from_ct(grid.point_of(p));
  // The turn from CT to the plant frame is a rotation: faces keep facing out.
  o.mesh.compute_normals();
  o.material = ct_material(kind);
  o.attributes["source"] = std::string("ct");
  o.attributes["label"] = name;
  return o;
}

}  // namespace anthesis::ct
