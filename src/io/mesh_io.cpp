#include "io/mesh_io.h"

#include <filesystem>

#include "core/error.h"
#include "core/file_io.h"
#include "flower/plant_json.h"
#include "io/gltf.h"
#include "io/threemf.h"

namespace anthesis::io {

namespace {
flower::Plant single_organ(core::TriangleMesh mesh, const std::string& path) {
  flower::Plant p;
  p.name = std::filesystem::path(path).stem().string();
  flower::Organ o;
  if (!mesh.has_normals() && !mesh.empty()) mesh.compute_normals();
  o.mesh = std::move(mesh);
  p.add(std::move(o));
  return p;
}
}  // namespace

flower::Plant read_plant(const std::string& path) {
  const std::string ext = core::file_extension(path);
  if (ext == "glb" || ext == "gltf") return read_gltf(path);
  if (ext == "obj") return read_obj(path);
  if (ext == "ply") return single_organ(read_ply(path), path);
  if (ext == "stl") return single_organ(read_stl(path), path);
  if (ext == "json") return flower::read_plant_json(path);
  if (ext == "3mf") {  // a printable solid, in its unit: to metres
    ThreeMf t = read_3mf(path);
    const double to_m = t.unit == "micron" ? 1e-6 : t.unit == "centimeter" ? 1e-2 : t.unit == "inch" ? 0.0254
                      : t.unit == "foot" ? 0.3048 : t.unit == "meter" ? 1.0 : 1e-3;
    for (core::Vec3& v : t.mesh.positions) v *= to_m;
    return single_organ(std::move(t.mesh), path);
  }
  throw InputError(path + ": unknown file type '." + ext + "' (expected .glb, .gltf, .obj, .ply, .stl, .3mf or .json)");
}

core::TriangleMesh read_mesh(const std::string& path, bool require_triangles) {
  const flower::Plant p = read_plant(path);
  core::TriangleMesh m = p.merged_mesh();
  if (require_triangles && m.empty()) throw FormatError(path + ": holds no triangles");
  return m;
}

void write_plant(const flower::Plant& plant, const std::string& path) {
  const std::string ext = core::file_extension(path);
  if (ext == "glb" || ext == "gltf") return write_gltf(plant, path);
  if (ext == "obj") return write_obj(plant, path);
  if (ext == "json") return flower::write_plant_json(plant, path);
  if (ext == "ply" || ext == "stl") {
    plant.check();
    const core::TriangleMesh m = plant.merged_mesh(ext == "ply");
    if (m.empty()) throw InputError(path + ": the plant has no triangles to write");
    return ext == "ply" ? write_ply(m, path) : write_stl(m, path);
  }
  throw InputError(path + ": unknown output type '." + ext + "' (expected .glb, .gltf, .obj, .ply, .stl or .json)");
}

}  // namespace anthesis::io
