// Seed inputs for the fuzz targets, written by Anthesis's own writers: a fuzzer starts from
// files the readers accept and mutates them from there.
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/image.h"
#include "flower/plant_json.h"
#include "flower/session.h"
#include "fuzz/targets.h"
#include "flower/scene.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "procedural/assembly.h"
#include "procedural/levels.h"
#include "procedural/presets.h"
#include "procedural/wind.h"
#include "structure/document.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"
#include "volume/volume_io.h"

namespace anthesis::fuzz {
namespace {

namespace fs = std::filesystem;
using Seeds = std::vector<std::pair<std::string, std::vector<uint8_t>>>;

std::vector<uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A small plant: one layer of five petals and few stamens keeps seeds (and so each fuzz step)
// small.
const flower::Plant& plant() {
  static const flower::Plant p = [] {
    procedural::ParamSet params;
    params.set_assignment("petals.layer_num=1");
    params.set_assignment("petals.layer_x_num=[5]");
    params.set_assignment("stamens.num=3");
    return procedural::generate_flower(params, 3);
  }();
  return p;
}

// The plant's organ of fewest triangles.
core::TriangleMesh small_mesh() {
  core::TriangleMesh best;
  for (const core::TriangleMesh& m : plant().world_meshes())
    if (!m.triangles.empty() && (best.triangles.empty() || m.triangles.size() < best.triangles.size())) best = m;
  return best;
}

// Writes with a path-taking writer into the scratch folder and returns the file's bytes.
template <typename Write>
std::vector<uint8_t> written(const std::string& name, Write&& write) {
  const std::string path = scratch_folder() + "/seed-" + name;
  write(path);
  std::vector<uint8_t> b = file_bytes(path);
  fs::remove(path);
  return b;
}

volume::AnyVolume small_volume(bool floats) {
  volume::Grid g;
  g.dims = {6, 5, 4};
  g.spacing = core::Vec3(0.5, 0.5, 0.75);
  g.origin = core::Vec3(1, -2, 3);
  if (floats) {
    volume::Volume<float> v(g);
    for (size_t n = 0; n < v.data.size(); ++n) v.data[n] = static_cast<float>(n) * 0.25f;
    return v;
  }
  volume::Volume<uint16_t> v(g);
  for (size_t n = 0; n < v.data.size(); ++n) v.data[n] = static_cast<uint16_t>(n * 97);
  return v;
}

flower::CtSession ct_session() {
  flower::CtSession s;
  s.volume = "ct.nrrd";
  s.threshold = 90;
  s.stem.control_points = {{0, -10, 0}, {0, -5, 0.5}, {0, 0, 0}};
  s.pistils.push_back({"pistil", {{0, 0, 0}, {0, 4, 0}}, {{0, 4.2, 0}}, std::nullopt});
  flower::CtSheet petal;
  petal.organ = "petal.0";
  petal.beam_curves.push_back({{}, {{0, 0, 0}, {3, 2, 0}, {6, 3, 0}}});
  flower::CtBeamCurve ellipsoid;
  ellipsoid.section.type = flower::CtSection::Type::Ellipsoid;
  ellipsoid.section.radii = {4, 5, 6};
  ellipsoid.points = {{1, 1, 1}, {2, 2, 2}};
  petal.beam_curves.push_back(ellipsoid);
  s.petals.push_back(petal);
  return s;
}

flower::PhotoSession photo_session() {
  flower::PhotoSession s;
  s.image = "photo.png";
  s.width = 64;
  s.height = 48;
  s.centre = {32, 24};
  s.rectangle = flower::PixelRect{{4, 4}, {60, 44}};
  s.foreground = {{{30, 20}, {34, 26}}};
  s.background = {{{1, 1}, {63, 1}}};
  s.petal_template = {{32, 24}, {40, 10}, {44, 24}};
  s.layers = {{{{40, 12}, {41, 13}}}};
  return s;
}

flower::ScanSession scan_session() {
  flower::ScanSession s;
  s.reference = "reference.ply";
  s.parts.push_back({"petal.0", "part_0.ply", -1, core::Mat4::Identity()});
  s.templates = {"leaf.ply"};
  s.parts.push_back({"leaf.1", "", 0, core::Mat4::Identity()});
  return s;
}

const char* kAsciiPly =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const char* kAsciiStl =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

Seeds volume_seeds(const std::string& extension) {
  Seeds out;
  for (bool floats : {false, true}) {
    const std::string name = std::string(floats ? "f32" : "u16") + extension;
    out.emplace_back(name, written(name, [&](const std::string& p) { volume::write_volume(small_volume(floats), p); }));
  }
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::vector<uint8_t>>> seeds(const Target& t) {
  const std::string name = t.name;
  Seeds out;
  if (name == "plant_json") {
    out.emplace_back("daisy.json", bytes(flower::plant_to_json(plant())));
  } else if (name == "sketch_json") {
    out.emplace_back("lily.json", bytes(structure::sketch_to_json(structure::example_sketch("lily"))));
  } else if (name == "floral_json") {
    out.emplace_back("lily.json", bytes(structure::floral_to_json(structure::example_sketch("lily").floral)));
  } else if (name == "inflorescence_json") {
    for (const std::string n : {"raceme", "panicle"})
      out.emplace_back(n + ".json", bytes(structure::inflorescence_to_json(structure::named_inflorescence(n))));
  } else if (name == "params_json") {
    out.emplace_back("rose.json", bytes(procedural::preset_params("rose").to_json(true)));
  } else if (name == "ct_session") {
    out.emplace_back("ct.json", bytes(flower::ct_session_to_json(ct_session())));
  } else if (name == "photo_session") {
    out.emplace_back("photo.json", bytes(flower::photo_session_to_json(photo_session())));
  } else if (name == "scan_session") {
    out.emplace_back("scan.json", bytes(flower::scan_session_to_json(scan_session())));
  } else if (name == "gltf") {
    out.emplace_back("daisy.glb", io::gltf_bytes(plant()));
    out.emplace_back("daisy.gltf", written("daisy.gltf", [](const std::string& p) { io::write_gltf(plant(), p); }));
    // Three instances of it (EXT_mesh_gpu_instancing), and its levels ending in an impostor
    // (MSFT_lod, an alpha-masked material with a normal texture) with wind.
    flower::Scene garden;
    garden.prototypes = {plant()};
    for (int i = 0; i < 3; ++i) {
      flower::Scene::Instance inst;
      inst.transform.translation = core::Vec3(0.1 * i, 0, 0);
      inst.transform.scale = core::Vec3::Constant(1.0 + 0.1 * i);
      garden.instances.push_back(inst);
    }
    out.emplace_back("instanced.glb", io::scene_gltf_bytes(garden));
    procedural::LevelOptions lo;
    lo.ratios = {0.25};
    lo.coverage = {0.2, 0.05};
    lo.impostor_options.resolution = 16;
    std::vector<flower::Plant> levels = procedural::level_chain(plant(), lo);
    for (flower::Plant& l : levels) procedural::add_wind(l);
    out.emplace_back("levels.glb", io::lod_gltf_bytes(levels, {0.2, 0.05, 0.0}));
  } else if (name == "obj") {
    out.emplace_back("daisy.obj", written("daisy.obj", [](const std::string& p) { io::write_obj(plant(), p); }));
  } else if (name == "ply") {
    out.emplace_back("binary.ply", written("binary.ply", [](const std::string& p) { io::write_ply(small_mesh(), p); }));
    out.emplace_back("ascii.ply", bytes(kAsciiPly));
  } else if (name == "stl") {
    out.emplace_back("binary.stl", written("binary.stl", [](const std::string& p) { io::write_stl(small_mesh(), p); }));
    out.emplace_back("ascii.stl", bytes(kAsciiStl));
  } else if (name == "threemf") {
    out.emplace_back("petal.3mf", io::threemf_bytes(small_mesh()));
  } else if (name == "nrrd" || name == "nifti" || name == "metaimage" || name == "vtk" || name == "tiff") {
    out = volume_seeds(t.extension);
  } else if (name == "raw_sidecar") {
    out.emplace_back("u8.json", bytes(R"({"format": "anthesis-raw-volume", "type": "u8", "dims": [16, 16, 16],)"
                                      R"( "spacing_mm": [0.2, 0.2, 0.2], "origin_mm": [0, 0, 0], "data": "input.raw"})"));
    out.emplace_back("u16.json", bytes(R"({"format": "anthesis-raw-volume", "type": "u16", "dims": [8, 8, 4],)"
                                       R"( "spacing_mm": [1, 1, 2], "endian": "big", "header_bytes": 16, "data": "input.raw"})"));
  } else if (name == "image") {
    core::Image img(7, 5, core::Vec4(0.2, 0.6, 0.3, 1));
    out.emplace_back("green.png", core::encode_png(img));
  }
  return out;
}

}  // namespace anthesis::fuzz
