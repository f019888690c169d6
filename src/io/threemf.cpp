// 3MF (3D Manufacturing Format) through lib3mf 1.8: one mesh object, unit millimetre.
#include <Model/COM/NMR_DLLInterfaces.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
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

}  // namespace

std::vector<uint8_t> threemf_bytes(const core::TriangleMesh& mesh, const std::string& name) {
  mesh.check("3MF mesh");
  if (mesh.empty()) throw InputError("3MF: the mesh has no triangles");
  Handle model;
  ok(NMR::lib3mf_createmodel(&model.p), "creating a model");
  ok(NMR::lib3mf_model_setunit(model.p, NMR::MODELUNIT_MILLIMETER), "setting the unit");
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

void write_3mf(const core::TriangleMesh& mesh, const std::string& path, const std::string& name) {
  core::write_file_atomic(path, threemf_bytes(mesh, name));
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
  const char* names[] = {"micron", "millimeter", "centimeter", "inch", "foot", "meter"};
  out.unit = unit < 6 ? names[unit] : "unknown";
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
