#include <tiny_obj_loader.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "io/mesh_io.h"

namespace anthesis::io {

namespace {
std::string fmt_double(double d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", d);
  return buf;
}
}  // namespace

void write_obj(const flower::Plant& plant, const std::string& path) {
  plant.check();
  namespace fs = std::filesystem;
  const fs::path p(path);
  const std::string stem = p.stem().string();
  const fs::path dir = p.parent_path();
  const std::string mtl_name = stem + ".mtl";
  std::ostringstream obj, mtl;
  obj << "# Anthesis plant '" << plant.name << "'\nmtllib " << mtl_name << "\n";
  mtl << "# Anthesis materials\n";
  std::vector<flower::Material> mats;
  std::map<const core::Image*, std::string> tex_files;
  std::vector<std::pair<std::string, const core::Image*>> to_write;
  const std::vector<int> rank = plant.kind_indices();
  int v_offset = 1;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const flower::Organ& o = plant.organs[i];
    if (o.mesh.empty()) continue;
    size_t mi = 0;
    for (; mi < mats.size() && !(mats[mi] == o.material); ++mi) {
    }
    if (mi == mats.size()) {
      mats.push_back(o.material);
      const auto& c = o.material.base_color;
      mtl << "newmtl material." << mi << "\nKd " << fmt_double(c[0]) << ' ' << fmt_double(c[1]) << ' '
          << fmt_double(c[2]) << "\nKa 0 0 0\nKs 0.04 0.04 0.04\nNs 20\nd " << fmt_double(c[3]) << "\nillum 2\n";
      if (o.material.texture) {
        auto [it, inserted] = tex_files.try_emplace(o.material.texture.get(), stem + "_texture" + std::to_string(tex_files.size()) + ".png");
        if (inserted) to_write.emplace_back(it->second, o.material.texture.get());
        mtl << "map_Kd " << it->second << "\n";
      }
    }
    const core::TriangleMesh m = plant.world_mesh(i);
    obj << "o " << flower::organ_kind_name(o.kind) << '.' << rank[i] << "\nusemtl material." << mi << "\n";
    for (const auto& v : m.positions) obj << "v " << fmt_double(v.x()) << ' ' << fmt_double(v.y()) << ' ' << fmt_double(v.z()) << '\n';
    for (const auto& t : m.uvs) obj << "vt " << fmt_double(t.x()) << ' ' << fmt_double(1.0 - t.y()) << '\n';  // OBJ v is up
    for (const auto& n : m.normals) obj << "vn " << fmt_double(n.x()) << ' ' << fmt_double(n.y()) << ' ' << fmt_double(n.z()) << '\n';
    const bool hu = m.has_uvs(), hn = m.has_normals();
    for (const auto& t : m.triangles) {
      obj << 'f';
      for (int k = 0; k < 3; ++k) {
        const int v = t[k] + v_offset;
        obj << ' ' << v;
        if (hu || hn) obj << '/' << (hu ? std::to_string(v) : "") << (hn ? "/" + std::to_string(v) : "");
      }
      obj << '\n';
    }
    // OBJ indices are global and faces use the same number for v, vt and vn, so an organ
    // without UVs or normals pads those lists to keep the counters in step.
    if (!hu) for (int k = 0; k < m.vertex_count(); ++k) obj << "vt 0 0\n";
    if (!hn) for (int k = 0; k < m.vertex_count(); ++k) obj << "vn 0 1 0\n";
    v_offset += m.vertex_count();
  }
  for (const auto& [name, img] : to_write) core::write_png(*img, (dir / name).string());
  core::write_file_atomic((dir / mtl_name).string(), mtl.str());
  core::write_file_atomic(path, obj.str());
}

flower::Plant read_obj(const std::string& path) {
  // Read through our own file reader so a missing file is an IoError, then parse from memory.
  const std::string text = core::read_text_file(path);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = true;
  cfg.mtl_search_path = std::filesystem::path(path).parent_path().string();
  tinyobj::ObjReader r;
  std::string mtl_text;
  const std::string mtl_dir = cfg.mtl_search_path.empty() ? "." : cfg.mtl_search_path;
  // Find an mtllib line and read the MTL beside the OBJ when it exists.
  {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("mtllib ", 0) == 0) {
        std::string name = line.substr(7);
        while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
        std::ifstream m(mtl_dir + "/" + name);
        if (m) mtl_text.assign(std::istreambuf_iterator<char>(m), std::istreambuf_iterator<char>());
        break;
      }
  }
  if (!r.ParseFromString(text, mtl_text, cfg)) throw FormatError(path + ": not a valid OBJ file (" + r.Error() + ")");
  const auto& attrib = r.GetAttrib();
  const auto& shapes = r.GetShapes();
  const auto& materials = r.GetMaterials();
  flower::Plant plant;
  plant.name = std::filesystem::path(path).stem().string();
  const size_t nv = attrib.vertices.size() / 3;
  for (const auto& shape : shapes) {
    flower::Organ o;
    std::map<std::tuple<int, int, int>, int> remap;
    const auto& idx = shape.mesh.indices;
    if (idx.size() % 3) throw FormatError(path + ": shape '" + shape.name + "' is not triangulated");
    for (size_t i = 0; i < idx.size(); i += 3) {
      core::Triangle t;
      for (int k = 0; k < 3; ++k) {
        const auto& ix = idx[i + k];
        if (ix.vertex_index < 0 || static_cast<size_t>(ix.vertex_index) >= nv)
          throw FormatError(path + ": shape '" + shape.name + "' has vertex index " + std::to_string(ix.vertex_index + 1) +
                            " outside [1, " + std::to_string(nv) + "]");
        const auto key = std::make_tuple(ix.vertex_index, ix.normal_index, ix.texcoord_index);
        auto [it, inserted] = remap.try_emplace(key, o.mesh.vertex_count());
        if (inserted) {
          const int v = ix.vertex_index;
          o.mesh.positions.emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1], attrib.vertices[3 * v + 2]);
          if (attrib.colors.size() == attrib.vertices.size())
            o.mesh.colors.emplace_back(attrib.colors[3 * v], attrib.colors[3 * v + 1], attrib.colors[3 * v + 2], 1.0);
          if (ix.normal_index >= 0 && static_cast<size_t>(ix.normal_index) * 3 + 2 < attrib.normals.size())
            o.mesh.normals.emplace_back(attrib.normals[3 * ix.normal_index], attrib.normals[3 * ix.normal_index + 1],
                                        attrib.normals[3 * ix.normal_index + 2]);
          if (ix.texcoord_index >= 0 && static_cast<size_t>(ix.texcoord_index) * 2 + 1 < attrib.texcoords.size())
            o.mesh.uvs.emplace_back(attrib.texcoords[2 * ix.texcoord_index], 1.0 - attrib.texcoords[2 * ix.texcoord_index + 1]);
        }
        t[k] = it->second;
      }
      o.mesh.triangles.push_back(t);
    }
    const size_t n = o.mesh.positions.size();
    if (o.mesh.normals.size() != n) o.mesh.compute_normals();
    if (o.mesh.uvs.size() != n) o.mesh.uvs.clear();
    if (o.mesh.colors.size() != n) o.mesh.colors.clear();
    if (!shape.mesh.material_ids.empty()) {
      const int mid = shape.mesh.material_ids[0];
      if (mid >= 0 && mid < static_cast<int>(materials.size())) {
        const auto& m = materials[mid];
        o.material.base_color = core::Vec4(m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve);
        if (!m.diffuse_texname.empty()) {
          try {
            o.material.texture = std::make_shared<const core::Image>(core::read_image(mtl_dir + "/" + m.diffuse_texname));
          } catch (const std::exception&) {  // a missing texture leaves the base colour
          }
        }
      }
    }
    // `kind.index` as Anthesis writes it, else a kind a foreign name suggests ("Leaf.003").
    const auto exact = flower::organ_kind_from_name(shape.name.substr(0, shape.name.find('.')));
    const auto kind = exact ? exact : flower::organ_kind_guess(shape.name);
    o.kind = kind.value_or(flower::OrganKind::Other);
    if (!exact && !shape.name.empty()) o.attributes["source_name"] = shape.name;
    o.material.double_sided = flower::is_sheet(o.kind);
    if (!o.mesh.positions.empty()) plant.add(std::move(o));
  }
  plant.check();
  return plant;
}

}  // namespace anthesis::io
