// 3MF (3D Manufacturing Format) through lib3mf 1.8: one mesh object in its unit, its triangles
// coloured by a base material group.
#include <Model/COM/NMR_DLLInterfaces.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "io/threemf.h"

namespace anthesis::io {

namespace {
/// Releases a lib3mf object when it goes out of scope.
struct Handle {
  NMR::PLib3MFBase* p = nullptr;
  Handle() = default;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (p) NMR::lib3mf_release(p);
  }
};

void ok(LIB3MFRESULT r, const std::string& what) {
  if (r != LIB3MF_OK) throw IoError("3MF: " + what + " failed (lib3mf error " + std::to_string(static_cast<long>(r)) + ")");
}
/// A UUID (version 4 layout) made from the package's contents and `salt`, so the same solid gives
/// the same bytes; lib3mf would otherwise draw random ones.
std::string content_uuid(const std::vector<NMR::MODELMESHVERTEX>& v, const std::vector<NMR::MODELMESHTRIANGLE>& t,
                         const std::string& name, uint64_t salt) {
  uint64_t h[2] = {0xcbf29ce484222325ull ^ salt, 0x84222325cbf29ce4ull ^ (salt * 0x9e3779b97f4a7c15ull)};
  auto mix = [&](const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i)
      for (uint64_t& x : h) x = (x ^ b[i]) * 0x100000001b3ull;
  };
  mix(v.data(), v.size() * sizeof(NMR::MODELMESHVERTEX));
  mix(t.data(), t.size() * sizeof(NMR::MODELMESHTRIANGLE));
  mix(name.data(), name.size());
  h[0] = (h[0] & ~0xf000ull) | 0x4000ull;                        // version 4
  h[1] = (h[1] & ~(0xc0ull << 56)) | (0x80ull << 56);            // RFC 4122 variant
  char buf[40];
  std::snprintf(buf, sizeof buf, "%08x-%04x-%04x-%04x-%012llx", static_cast<unsigned>(h[0] >> 32), static_cast<unsigned>((h[0] >> 16) & 0xffff),
                static_cast<unsigned>(h[0] & 0xffff), static_cast<unsigned>(h[1] >> 48),
                static_cast<unsigned long long>(h[1] & 0xffffffffffffull));
  return buf;
}

constexpr std::array<const char*, 6> kUnitNames = {"micron", "millimeter", "centimeter", "inch", "foot", "meter"};
constexpr std::array<double, 6> kUnitMetres = {1e-6, 1e-3, 1e-2, 0.0254, 0.3048, 1.0};

uint8_t byte_of(double c) { return static_cast<uint8_t>(std::clamp(c, 0.0, 1.0) * 255.0 + 0.5); }

/// The base material group of `materials` in `model`, and each triangle's material set.
void add_materials(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object, const ThreeMfMaterials& materials, size_t triangles) {
  if (materials.names.size() != materials.colours.size())
    throw InputError("3MF: " + std::to_string(materials.names.size()) + " material names for " +
                     std::to_string(materials.colours.size()) + " colours");
  if (materials.triangle_material.size() != triangles)
    throw InputError("3MF: " + std::to_string(materials.triangle_material.size()) + " triangle materials for " +
                     std::to_string(triangles) + " triangles");
  Handle group;
  ok(NMR::lib3mf_model_addbasematerialgroup(model, &group.p), "adding the materials");
  DWORD group_id = 0;
  ok(NMR::lib3mf_basematerial_getresourceid(group.p, &group_id), "naming the materials");
  std::vector<DWORD> index(materials.names.size());
  for (size_t i = 0; i < index.size(); ++i) {
    const core::Vec3& c = materials.colours[i];
    ok(NMR::lib3mf_basematerial_addmaterialutf8(group.p, materials.names[i].c_str(), byte_of(c.x()), byte_of(c.y()), byte_of(c.z()), &index[i]),
       "adding a material");
  }
  std::vector<DWORD> groups(triangles, group_id), indices(triangles);
  for (size_t t = 0; t < triangles; ++t) {
    const int m = materials.triangle_material[t];
    if (m < 0 || m >= static_cast<int>(index.size()))
      throw InputError("3MF: triangle " + std::to_string(t) + " names material " + std::to_string(m) + " of " + std::to_string(index.size()));
    indices[t] = index[static_cast<size_t>(m)];
  }
  Handle handler;
  ok(NMR::lib3mf_meshobject_createpropertyhandler(object, &handler.p), "colouring the triangles");
  ok(NMR::lib3mf_propertyhandler_setbasematerialarray(handler.p, groups.data(), indices.data()), "colouring the triangles");
  Handle fallback;  // the object's own material: the most common one
  ok(NMR::lib3mf_object_createdefaultpropertyhandler(object, &fallback.p), "colouring the object");
  std::vector<int> count(index.size(), 0);
  for (const int m : materials.triangle_material) ++count[static_cast<size_t>(m)];
  const size_t most = static_cast<size_t>(std::max_element(count.begin(), count.end()) - count.begin());
  ok(NMR::lib3mf_defaultpropertyhandler_setbasematerial(fallback.p, group_id, index[most]), "colouring the object");
}

/// The materials of `object` (its first base material group), with each triangle's.
ThreeMfMaterials read_materials(NMR::PLib3MFBase* model, NMR::PLib3MFBase* object, DWORD triangles, size_t first_triangle) {
  ThreeMfMaterials out;
  if (triangles == 0) return out;
  Handle handler;
  if (NMR::lib3mf_meshobject_createpropertyhandler(object, &handler.p) != LIB3MF_OK) return out;
  std::vector<DWORD> groups(triangles), indices(triangles);
  if (NMR::lib3mf_propertyhandler_getbasematerialarray(handler.p, groups.data(), indices.data()) != LIB3MF_OK) return out;
  const DWORD group_id = *std::max_element(groups.begin(), groups.end());
  if (group_id == 0) return out;
  Handle group;
  if (NMR::lib3mf_model_getbasematerialbyid(model, group_id, &group.p) != LIB3MF_OK) return out;
  DWORD count = 0;
  ok(NMR::lib3mf_basematerial_getcount(group.p, &count), "counting materials");
  for (DWORD i = 0; i < count; ++i) {
    char name[256] = {0};
    ULONG needed = 0;
    ok(NMR::lib3mf_basematerial_getnameutf8(group.p, i, name, sizeof name, &needed), "reading a material's name");
    BYTE r = 0, g = 0, b = 0, a = 0;
    ok(NMR::lib3mf_basematerial_getdisplaycolor(group.p, i, &r, &g, &b, &a), "reading a material's colour");
    out.names.emplace_back(name);
    out.colours.emplace_back(r / 255.0, g / 255.0, b / 255.0);
  }
  out.triangle_material.assign(first_triangle, -1);
  for (DWORD t = 0; t < triangles; ++t)
    out.triangle_material.push_back(groups[t] == group_id && indices[t] < count ? static_cast<int>(indices[t]) : -1);
  return out;
}

}  // namespace

std::string unit_name_3mf(double metres_per_unit) {
  for (size_t i = 0; i < kUnitMetres.size(); ++i)
    if (std::abs(metres_per_unit / kUnitMetres[i] - 1.0) < 1e-9) return kUnitNames[i];
  return "millimeter";
}

std::vector<int> organ_of_merged_triangles(const flower::Plant& plant) {
  std::vector<int> out;
  for (size_t i = 0; i < plant.organs.size(); ++i) out.insert(out.end(), plant.organs[i].mesh.triangles.size(), static_cast<int>(i));
  return out;
}

ThreeMfMaterials organ_materials(const flower::Plant& plant, const std::vector<int>& triangle_organ) {
  // Each organ's colour as printed: its base colour (linear) in sRGB, times its texture's mean.
  std::map<const core::Image*, core::Vec3> texture_mean;
  auto organ_colour = [&](const flower::Organ& o) {
    core::Vec3 c;
    for (int k = 0; k < 3; ++k) c[k] = core::linear_to_srgb(o.material.base_color[k]);
    if (const core::Image* t = o.material.texture.get(); t && !t->empty()) {
      auto [it, fresh] = texture_mean.try_emplace(t, core::Vec3::Zero());
      if (fresh) it->second = core::mean_color(*t);
      c = c.cwiseProduct(it->second);
    }
    return c;
  };
  std::map<flower::OrganKind, std::pair<core::Vec3, int>> kinds;  // colour sum, organs
  std::vector<char> used(plant.organs.size(), 0);
  for (const int o : triangle_organ)
    if (o >= 0 && o < static_cast<int>(used.size())) used[static_cast<size_t>(o)] = 1;
  for (size_t i = 0; i < plant.organs.size(); ++i) {
    if (!used[i]) continue;
    auto& [sum, n] = kinds.try_emplace(plant.organs[i].kind, core::Vec3::Zero(), 0).first->second;
    sum += organ_colour(plant.organs[i]);
    ++n;
  }
  ThreeMfMaterials m;
  std::map<flower::OrganKind, int> index;
  for (const auto& [kind, sum_n] : kinds) {
    index[kind] = static_cast<int>(m.names.size());
    m.names.emplace_back(flower::organ_kind_name(kind));
    m.colours.push_back(sum_n.first / sum_n.second);
  }
  m.triangle_material.reserve(triangle_organ.size());
  for (const int o : triangle_organ) {
    if (o < 0 || o >= static_cast<int>(plant.organs.size())) throw InputError("3MF: a triangle names organ " + std::to_string(o));
    m.triangle_material.push_back(index.at(plant.organs[static_cast<size_t>(o)].kind));
  }
  return m;
}

std::vector<uint8_t> threemf_bytes(const core::TriangleMesh& mesh, const std::string& name, const ThreeMfMaterials& materials,
                                   const std::string& unit) {
  mesh.check("3MF mesh");
  if (mesh.empty()) throw InputError("3MF: the mesh has no triangles");
  const auto unit_it = std::find(kUnitNames.begin(), kUnitNames.end(), unit);
  if (unit_it == kUnitNames.end()) throw InputError("3MF: unit '" + unit + "' is not one of micron, millimeter, centimeter, inch, foot, meter");
  Handle model;
  ok(NMR::lib3mf_createmodel(&model.p), "creating a model");
  ok(NMR::lib3mf_model_setunit(model.p, static_cast<DWORD>(unit_it - kUnitNames.begin())), "setting the unit");
  Handle object;
  ok(NMR::lib3mf_model_addmeshobject(model.p, &object.p), "adding a mesh");
  ok(NMR::lib3mf_object_setnameutf8(object.p, name.c_str()), "naming the mesh");
  std::vector<NMR::MODELMESHVERTEX> v(mesh.positions.size());
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) v[i].m_fPosition[k] = static_cast<float>(mesh.positions[i][k]);
  std::vector<NMR::MODELMESHTRIANGLE> t(mesh.triangles.size());
  for (size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) t[i].m_nIndices[k] = static_cast<DWORD>(mesh.triangles[i][k]);
  ok(NMR::lib3mf_meshobject_setgeometry(object.p, v.data(), static_cast<DWORD>(v.size()), t.data(), static_cast<DWORD>(t.size())),
     "setting the geometry");
  ok(NMR::lib3mf_object_setuuidutf8(object.p, content_uuid(v, t, name, 1).c_str()), "naming the mesh's UUID");
  if (!materials.empty()) add_materials(model.p, object.p, materials, t.size());
  Handle item;
  ok(NMR::lib3mf_model_addbuilditem(model.p, object.p, nullptr, &item.p), "adding a build item");
  ok(NMR::lib3mf_builditem_setuuidutf8(item.p, content_uuid(v, t, name, 2).c_str()), "naming the build item's UUID");
  ok(NMR::lib3mf_model_setbuilduuidutf8(model.p, content_uuid(v, t, name, 3).c_str()), "naming the build's UUID");
  Handle writer;
  ok(NMR::lib3mf_model_querywriter(model.p, "3mf", &writer.p), "opening a writer");
  ULONG64 size = 0;
  ok(NMR::lib3mf_writer_getstreamsize(writer.p, &size), "sizing the package");
  std::vector<uint8_t> bytes(size);
  ok(NMR::lib3mf_writer_writetobuffer(writer.p, bytes.data(), size), "writing the package");
  return bytes;
}

void write_3mf(const core::TriangleMesh& mesh, const std::string& path, const std::string& name, const ThreeMfMaterials& materials,
               const std::string& unit) {
  core::write_file_atomic(path, threemf_bytes(mesh, name, materials, unit));
}

ThreeMf threemf_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what) {
  Handle model;
  ok(NMR::lib3mf_createmodel(&model.p), "creating a model");
  Handle reader;
  ok(NMR::lib3mf_model_queryreader(model.p, "3mf", &reader.p), "opening a reader");
  std::vector<uint8_t> copy = bytes;  // lib3mf wants a mutable buffer
  if (NMR::lib3mf_reader_readfrombuffer(reader.p, copy.data(), copy.size()) != LIB3MF_OK)
    throw FormatError(what + ": not a readable 3MF package");
  ThreeMf out;
  DWORD unit = 0;
  ok(NMR::lib3mf_model_getunit(model.p, &unit), "reading the unit");
  out.unit = unit < kUnitNames.size() ? kUnitNames[unit] : "unknown";
  // What the package builds: every build item's object, placed by the item's transform.
  Handle it;
  ok(NMR::lib3mf_model_getbuilditems(model.p, &it.p), "listing the build items");
  BOOL more = false;
  while (NMR::lib3mf_builditemiterator_movenext(it.p, &more) == LIB3MF_OK && more) {
    Handle item, object;
    ok(NMR::lib3mf_builditemiterator_getcurrent(it.p, &item.p), "reading a build item");
    ok(NMR::lib3mf_builditem_getobjectresource(item.p, &object.p), "reading a build item's object");
    BOOL is_mesh = false;
    ok(NMR::lib3mf_object_ismeshobject(object.p, &is_mesh), "reading an object's type");
    if (!is_mesh) throw FormatError(what + ": a build item is a components object, which Anthesis does not read");
    core::Mat4 m = core::Mat4::Identity();
    BOOL has_transform = false;
    ok(NMR::lib3mf_builditem_hasobjecttransform(item.p, &has_transform), "reading a transform");
    if (has_transform) {
      NMR::MODELTRANSFORM tf;
      ok(NMR::lib3mf_builditem_getobjecttransform(item.p, &tf), "reading a transform");
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = tf.m_fFields[r][c];
    }
    DWORD nv = 0, nt = 0;
    ok(NMR::lib3mf_meshobject_getvertexcount(object.p, &nv), "counting vertices");
    ok(NMR::lib3mf_meshobject_gettrianglecount(object.p, &nt), "counting triangles");
    std::vector<NMR::MODELMESHVERTEX> v(nv);
    std::vector<NMR::MODELMESHTRIANGLE> t(nt);
    if (nv) ok(NMR::lib3mf_meshobject_getvertices(object.p, v.data(), nv, nullptr), "reading vertices");
    if (nt) ok(NMR::lib3mf_meshobject_gettriangleindices(object.p, t.data(), nt, nullptr), "reading triangles");
    if (out.materials.empty()) {
      out.materials = read_materials(model.p, object.p, nt, out.mesh.triangles.size());
    } else {
      const ThreeMfMaterials next = read_materials(model.p, object.p, nt, 0);  // same group: its indices; else none
      for (DWORD k = 0; k < nt; ++k)
        out.materials.triangle_material.push_back(next.names == out.materials.names && k < next.triangle_material.size() ? next.triangle_material[k] : -1);
    }
    const int base = out.mesh.vertex_count();
    for (const auto& p : v) out.mesh.positions.push_back((m * core::Vec4(p.m_fPosition[0], p.m_fPosition[1], p.m_fPosition[2], 1.0)).head<3>());
    for (const auto& tri : t) {
      for (int k = 0; k < 3; ++k)
        if (tri.m_nIndices[k] >= nv) throw FormatError(what + ": a triangle names vertex " + std::to_string(tri.m_nIndices[k]) + " of " + std::to_string(nv));
      out.mesh.add_triangle(base + static_cast<int>(tri.m_nIndices[0]), base + static_cast<int>(tri.m_nIndices[1]),
                            base + static_cast<int>(tri.m_nIndices[2]));
    }
    ++out.objects;
  }
  return out;
}

ThreeMf read_3mf(const std::string& path) { return threemf_from_bytes(core::read_file(path), path); }

}  // namespace anthesis::io
