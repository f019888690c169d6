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

flower::Plant read_plant(const std::string& path, const FileFrame& frame) {
  const std::string ext = core::file_extension(path);
  ResolvedFrame f = frame_of(path, frame);
  flower::Plant p;
  if (ext == "glb" || ext == "gltf") {
    p = read_gltf(path);
  } else if (ext == "obj") {
    p = read_obj(path);
  } else if (ext == "ply") {
    p = single_organ(read_ply(path), path);
  } else if (ext == "stl") {
    p = single_organ(read_stl(path), path);
  } else if (ext == "json") {
    p = flower::read_plant_json(path);
  } else if (ext == "3mf") {  // a printable solid in its declared unit, unless the user says otherwise
    ThreeMf t = read_3mf(path);
    if (!f.unit_given) f.metres_per_unit = metres_per_unit(t.unit, path + ": 3MF unit");
    p = single_organ(std::move(t.mesh), path);
  } else {
    throw InputError(path + ": unknown file type '." + ext + "' (expected .glb, .gltf, .obj, .ply, .stl, .3mf or .json)");
  }
  from_file_frame(p, f);
  return p;
}

core::TriangleMesh read_mesh(const std::string& path, bool require_triangles, const FileFrame& frame) {
  const flower::Plant p = read_plant(path, frame);
  core::TriangleMesh m = p.merged_mesh();
  if (require_triangles && m.empty()) throw FormatError(path + ": holds no triangles");
  return m;
}

void write_plant(const flower::Plant& plant, const std::string& path, const FileFrame& frame) {
  const std::string ext = core::file_extension(path);
  const ResolvedFrame f = frame_of(path, frame);
  if (ext == "glb" || ext == "gltf" || ext == "json") {
    if (f.metres_per_unit != 1.0 || f.up != Up::Y)
      throw InputError(path + ": glTF and plant JSON are metres with +Y up by definition (drop --unit and --up)");
    return ext == "json" ? flower::write_plant_json(plant, path) : write_gltf(plant, path);
  }
  if (ext == "obj") {
    if (f.metres_per_unit == 1.0 && f.up == Up::Y) return write_obj(plant, path);
    flower::Plant turned = plant;
    to_file_frame(turned, f);
    return write_obj(turned, path);
  }
  if (ext == "ply" || ext == "stl" || ext == "3mf") {
    plant.check();
    const core::TriangleMesh m = plant.merged_mesh(ext == "ply");
    if (m.empty()) throw InputError(path + ": the plant has no triangles to write");
    const core::TriangleMesh out = to_file_frame(m, f, ext != "ply");
    if (ext == "ply") return write_ply(out, path);
    if (ext == "stl") return write_stl(out, path);
    return write_3mf(out, path, plant.name, organ_materials(plant, organ_of_merged_triangles(plant)), unit_name_3mf(f.metres_per_unit));
  }
  throw InputError(path + ": unknown output type '." + ext + "' (expected .glb, .gltf, .obj, .ply, .stl, .3mf or .json)");
}

}  // namespace anthesis::io
