// The readers as fuzz targets: bytes in, the reader's own result or error out.
#include "fuzz/targets.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/image.h"
#include "flower/plant_json.h"
#include "flower/session.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "procedural/params.h"
#include "structure/document.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"
#include "volume/volume_io.h"

namespace anthesis::fuzz {
namespace {

namespace fs = std::filesystem;

std::string text(std::span<const uint8_t> b) { return {reinterpret_cast<const char*>(b.data()), b.size()}; }
std::vector<uint8_t> vec(std::span<const uint8_t> b) { return {b.begin(), b.end()}; }

// Writes the bytes as the one input file of a reader that takes a path.
std::string input_file(std::span<const uint8_t> b, const std::string& extension) {
  const std::string path = scratch_folder() + "/input" + extension;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path);
  return path;
}

void read_volume_as(std::span<const uint8_t> b, const std::string& extension) {
  (void)volume::read_volume(input_file(b, extension));
}

// The raw format's sidecar: the bytes are the JSON; beside it lie 4 KiB of voxels.
void read_raw_sidecar(std::span<const uint8_t> b) {
  const std::string raw = scratch_folder() + "/input.raw";
  if (!fs::exists(raw)) {
    std::vector<char> voxels(4096);
    for (size_t n = 0; n < voxels.size(); ++n) voxels[n] = static_cast<char>(n * 37);
    std::ofstream(raw, std::ios::binary).write(voxels.data(), static_cast<std::streamsize>(voxels.size()));
  }
  (void)volume::read_volume(input_file(b, ".json"));
}

const std::vector<Target> kTargets = {
    {"plant_json", ".json", [](std::span<const uint8_t> b) { (void)flower::plant_from_json(text(b)); }},
    {"sketch_json", ".json", [](std::span<const uint8_t> b) { (void)structure::sketch_from_json(text(b)); }},
    {"floral_json", ".json", [](std::span<const uint8_t> b) { (void)structure::floral_from_json(text(b)); }},
    {"inflorescence_json", ".json", [](std::span<const uint8_t> b) { (void)structure::inflorescence_from_json(text(b)); }},
    {"params_json", ".json", [](std::span<const uint8_t> b) { procedural::ParamSet().merge_json(text(b)); }},
    {"ct_session", ".json", [](std::span<const uint8_t> b) { (void)flower::ct_session_from_json(text(b)); }},
    {"photo_session", ".json", [](std::span<const uint8_t> b) { (void)flower::photo_session_from_json(text(b)); }},
    {"scan_session", ".json", [](std::span<const uint8_t> b) { (void)flower::scan_session_from_json(text(b)); }},
    {"gltf", ".glb", [](std::span<const uint8_t> b) { (void)io::gltf_from_bytes(vec(b)); }},
    {"obj", ".obj", [](std::span<const uint8_t> b) { (void)io::read_obj(input_file(b, ".obj")); }},
    {"ply", ".ply", [](std::span<const uint8_t> b) { (void)io::ply_from_bytes(vec(b), "input.ply"); }},
    {"stl", ".stl", [](std::span<const uint8_t> b) { (void)io::stl_from_bytes(vec(b), "input.stl"); }},
    {"threemf", ".3mf", [](std::span<const uint8_t> b) { (void)io::threemf_from_bytes(vec(b)); }},
    {"nrrd", ".nrrd", [](std::span<const uint8_t> b) { read_volume_as(b, ".nrrd"); }},
    {"nifti", ".nii", [](std::span<const uint8_t> b) { read_volume_as(b, ".nii"); }},
    {"metaimage", ".mha", [](std::span<const uint8_t> b) { read_volume_as(b, ".mha"); }},
    {"vtk", ".vtk", [](std::span<const uint8_t> b) { read_volume_as(b, ".vtk"); }},
    {"raw_sidecar", ".json", read_raw_sidecar},
    {"tiff", ".tif", [](std::span<const uint8_t> b) { read_volume_as(b, ".tif"); }},
    {"image", ".png", [](std::span<const uint8_t> b) { (void)core::decode_image(vec(b)); }},
};

struct Scratch {
  std::string path;
  Scratch() {
    path = (fs::temp_directory_path() / ("anthesis-fuzz-" + std::to_string(::getpid()))).string();
    fs::create_directories(path);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

std::string scratch_folder() {
  static Scratch scratch;
  return scratch.path;
}

const std::vector<Target>& targets() { return kTargets; }

const Target* find_target(std::string_view name) {
  auto it = std::find_if(kTargets.begin(), kTargets.end(), [&](const Target& t) { return name == t.name; });
  return it == kTargets.end() ? nullptr : &*it;
}

bool accepts(const Target& t, std::span<const uint8_t> bytes, std::string* message) {
  try {
    t.run(bytes);
    return true;
  } catch (const InputError& e) {
    if (message) *message = e.what();
  } catch (const FormatError& e) {
    if (message) *message = e.what();
  } catch (const IoError& e) {
    if (message) *message = e.what();
  }
  return false;
}

}  // namespace anthesis::fuzz
