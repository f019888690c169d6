#include "volume/volume_io.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "volume/io_detail.h"

namespace anthesis::volume {
namespace fs = std::filesystem;
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Natural order of slice names: "slice_2" before "slice_10".
bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<std::string> tiff_files_in(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string ext = core::lower_case(e.path().extension().string());
    if (e.is_regular_file() && (ext == ".tif" || ext == ".tiff")) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end(), natural_less);
  for (std::string& n : names) n = (fs::path(folder) / n).string();
  return names;
}

// --- raw voxels with a JSON sidecar -------------------------------------------------------

constexpr const char* kRawFormat = "anthesis-raw-volume";

size_t bytes_of(VoxelType t) { return t == VoxelType::u8 ? 1 : t == VoxelType::u16 ? 2 : 4; }

std::pair<fs::path, fs::path> raw_pair(const std::string& path) {
  fs::path p(path);
  if (core::lower_case(p.extension().string()) == ".json") return {fs::path(p).replace_extension(".raw"), p};
  return {p, fs::path(p).replace_extension(".json")};
}

Vec3 vec3_of(const nlohmann::json& j, const std::string& key, const std::string& what) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) throw FormatError(what + ": '" + key + "' must be an array of 3 numbers");
  Vec3 v;
  for (int a = 0; a < 3; ++a) {
    if (!j[key][static_cast<size_t>(a)].is_number()) throw FormatError(what + ": '" + key + "' must be an array of 3 numbers");
    v[a] = j[key][static_cast<size_t>(a)].get<double>();
  }
  return v;
}

AnyVolume read_raw(const std::string& path, VolumeFileInfo& info) {
  // Named variables, not a structured binding: the lambdas below capture them (Clang 14
  // cannot capture a binding).
  const auto paths = raw_pair(path);
  fs::path data_path = paths.first;
  const fs::path sidecar = paths.second;
  if (!fs::exists(sidecar)) {
    throw IoError(path + ": raw voxels need a JSON sidecar " + sidecar.filename().string() +
                  " giving type, dims, spacing_mm and origin_mm (see docs/FORMATS.md)");
  }
  const std::string what = sidecar.string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(core::read_text_file(sidecar.string()));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(what + ": " + e.what());
  }
  try {
    if (j.value("format", "") != kRawFormat) throw FormatError(what + ": 'format' must be \"" + std::string(kRawFormat) + "\"");
    if (j.contains("data")) data_path = sidecar.parent_path() / j["data"].get<std::string>();
    VoxelType type;
    try {
      type = voxel_type_from_string(j.at("type").get<std::string>());
    } catch (const InputError& e) {
      throw FormatError(what + ": " + e.what());
    }
    Grid g;
    const Vec3 dims = vec3_of(j, "dims", what);
    for (int a = 0; a < 3; ++a) {
      if (dims[a] != std::floor(dims[a]) || dims[a] < 1 || dims[a] > 1e9) throw FormatError(what + ": 'dims' must be positive whole numbers");
      g.dims[static_cast<size_t>(a)] = static_cast<int64_t>(dims[a]);
    }
    g.spacing = vec3_of(j, "spacing_mm", what);
    if (j.contains("origin_mm")) g.origin = vec3_of(j, "origin_mm", what);
    if (j.contains("direction")) {
      const auto& d = j["direction"];
      if (!d.is_array() || d.size() != 9) throw FormatError(what + ": 'direction' must be 9 numbers, row by row");
      for (int n = 0; n < 9; ++n) g.direction(n / 3, n % 3) = d[static_cast<size_t>(n)].get<double>();
    }
    const std::string endian = j.value("endian", "little");
    if (endian != "little" && endian != "big") throw FormatError(what + ": 'endian' must be \"little\" or \"big\"");
    const auto header = j.value("header_bytes", int64_t{0});
    if (header < 0) throw FormatError(what + ": 'header_bytes' must be >= 0");
    try {
      g.check(what);
    } catch (const InputError& e) {
      if (std::string(e.what()).find("2^31") != std::string::npos) throw;
      throw FormatError(e.what());
    }
    const uint64_t need = static_cast<uint64_t>(g.voxel_count()) * bytes_of(type);
    std::ifstream in(data_path, std::ios::binary);
    if (!in) throw IoError(data_path.string() + ": cannot open the raw voxels");
    std::error_code ec;
    const uint64_t have = fs::file_size(data_path, ec);
    if (ec || have < need + static_cast<uint64_t>(header)) {
      throw FormatError(data_path.string() + " holds " + std::to_string(have) + " bytes; " + std::to_string(g.dims[0]) + " x " +
                        std::to_string(g.dims[1]) + " x " + std::to_string(g.dims[2]) + " " + to_string(type) + " after " +
                        std::to_string(header) + " header bytes needs " + std::to_string(need + static_cast<uint64_t>(header)));
    }
    in.seekg(header);
    info.format = VolumeFormat::raw;
    info.stored_type = to_string(type);
    info.files = 2;
    auto load = [&](auto& vol) {
      in.read(reinterpret_cast<char*>(vol.data.data()), static_cast<std::streamsize>(need));
      if (!in) throw IoError(data_path.string() + ": read failed");
      if (endian == "big" && bytes_of(type) > 1) {
        auto* b = reinterpret_cast<uint8_t*>(vol.data.data());
        for (uint64_t n = 0; n < need; n += bytes_of(type)) std::reverse(b + n, b + n + bytes_of(type));
      }
    };
    switch (type) {
      case VoxelType::u8: { Volume<uint8_t> v(g); load(v); return v; }
      case VoxelType::u16: { Volume<uint16_t> v(g); load(v); return v; }
      case VoxelType::f32: { Volume<float> v(g); load(v); return v; }
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(what + ": " + e.what());
  }
  throw FormatError(what + ": unreadable");
}

void write_raw(const AnyVolume& v, const std::string& path) {
  // Named variables, not a structured binding: the lambdas below capture them (Clang 14
  // cannot capture a binding).
  const auto paths = raw_pair(path);
  fs::path data_path = paths.first;
  const fs::path sidecar = paths.second;
  const Grid& g = grid_of(v);
  nlohmann::json j;
  j["format"] = kRawFormat;
  j["data"] = data_path.filename().string();
  j["type"] = to_string(type_of(v));
  j["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
  j["spacing_mm"] = {g.spacing[0], g.spacing[1], g.spacing[2]};
  j["origin_mm"] = {g.origin[0], g.origin[1], g.origin[2]};
  j["direction"] = nlohmann::json::array();
  for (int n = 0; n < 9; ++n) j["direction"].push_back(g.direction(n / 3, n % 3));
  j["endian"] = "little";
  std::visit([&](const auto& vol) { core::write_file_atomic(data_path.string(), vol.data.data(), vol.data.size() * sizeof(vol.data[0])); }, v);
  core::write_file_atomic(sidecar.string(), j.dump(2) + "\n");
}

// --- staging: write into a hidden folder beside the target, then rename into place --------

fs::path staging_folder(const fs::path& target) {
  static std::atomic<int> counter{0};
  fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(parent)) throw IoError(target.string() + ": the folder " + parent.string() + " does not exist");
  fs::path dir = parent / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::error_code ec;
  if (!fs::create_directory(dir, ec)) throw IoError(target.string() + ": cannot write in " + parent.string());
  return dir;
}

template <typename F>
void staged_files(const fs::path& target, F&& write) {
  const fs::path dir = staging_folder(target);
  try {
    write((dir / target.filename()).string());
    // Data files first, the file the user named (a header for .mhd and .nhdr) last, so a reader
    // never finds a header whose data is missing.
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
    std::stable_partition(files.begin(), files.end(), [&](const fs::path& p) { return p.filename() != target.filename(); });
    try {
      for (const fs::path& f : files) fs::rename(f, target.parent_path() / f.filename());
    } catch (const fs::filesystem_error& e) {
      throw IoError(target.string() + ": cannot move the written file into place (" + e.code().message() + ")");
    }
    fs::remove(dir);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    throw;
  }
}

}  // namespace

std::string to_string(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::nrrd: return "nrrd";
    case VolumeFormat::nifti: return "nifti";
    case VolumeFormat::metaimage: return "metaimage";
    case VolumeFormat::tiff: return "tiff";
    case VolumeFormat::tiff_slices: return "tiff-slices";
    case VolumeFormat::dicom_series: return "dicom";
    case VolumeFormat::raw: return "raw";
    case VolumeFormat::vtk: return "vtk";
  }
  return "?";
}

VolumeFormat volume_format_from_string(const std::string& s) {
  for (VolumeFormat f : {VolumeFormat::nrrd, VolumeFormat::nifti, VolumeFormat::metaimage, VolumeFormat::vtk, VolumeFormat::tiff,
                         VolumeFormat::tiff_slices, VolumeFormat::dicom_series, VolumeFormat::raw}) {
    if (s == to_string(f)) return f;
  }
  throw InputError("volume format '" + s + "' is not one of nrrd, nifti, metaimage, vtk, tiff, tiff-slices, dicom, raw");
}

VolumeFormat format_of_path(const std::string& path, bool for_reading) {
  const std::string p = core::lower_case(path);
  if (ends_with(p, ".nii.gz") || ends_with(p, ".nii")) return VolumeFormat::nifti;
  if (ends_with(p, ".nrrd") || ends_with(p, ".nhdr")) return VolumeFormat::nrrd;
  if (ends_with(p, ".mha") || ends_with(p, ".mhd")) return VolumeFormat::metaimage;
  if (ends_with(p, ".vtk")) return VolumeFormat::vtk;
  if (ends_with(p, ".tif") || ends_with(p, ".tiff")) return VolumeFormat::tiff;
  if (ends_with(p, ".raw") || ends_with(p, ".json")) return VolumeFormat::raw;
  if (ends_with(p, ".dcm")) return VolumeFormat::dicom_series;
  // A folder: one that exists, a path ending in '/', or (for writing) a name without extension.
  const bool folder = ends_with(p, "/") || fs::is_directory(path) ||
                      (!for_reading && !fs::path(path).filename().empty() && !fs::path(path).has_extension());
  if (folder) {
    if (!for_reading) return VolumeFormat::tiff_slices;
    if (!tiff_files_in(path).empty()) return VolumeFormat::tiff_slices;
    if (detail::folder_has_dicom(path)) return VolumeFormat::dicom_series;
    throw FormatError(path + ": the folder holds neither TIFF slices nor DICOM files");
  }
  throw InputError(path + ": unknown volume extension; use .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .vtk, .tif, .raw (with a "
                          ".json sidecar), a .dcm file or a folder of TIFF or DICOM slices");
}

AnyVolume read_volume(const std::string& path, VolumeFileInfo* info) {
  VolumeFileInfo local;
  VolumeFileInfo& out = info ? *info : local;
  if (!fs::exists(path)) throw IoError(path + ": no such file or folder");
  const VolumeFormat f = format_of_path(path, true);
  out.format = f;
  switch (f) {
    case VolumeFormat::nrrd:
    case VolumeFormat::nifti:
    case VolumeFormat::metaimage:
    case VolumeFormat::vtk:
      return detail::read_itk(path, out);
    case VolumeFormat::tiff: return detail::read_tiff(path, out);
    case VolumeFormat::tiff_slices: return detail::read_tiff_slices(tiff_files_in(path), out);
    case VolumeFormat::dicom_series:
      // One .dcm file names its series: the folder it is in.
      return fs::is_directory(path) ? detail::read_dicom_series(path, out)
                                    : detail::read_dicom_series(fs::absolute(path).parent_path().string(), out);
    case VolumeFormat::raw: return read_raw(path, out);
  }
  throw FormatError(path + ": unreadable");
}

void write_volume(const AnyVolume& v, const std::string& path, const VolumeWriteOptions& opt) {
  write_volume(v, path, format_of_path(path, false), opt);
}

void write_volume(const AnyVolume& v, const std::string& path, VolumeFormat format, const VolumeWriteOptions& opt) {
  const Grid& g = grid_of(v);
  g.check(path);
  const fs::path target(path);
  switch (format) {
    case VolumeFormat::nrrd:
    case VolumeFormat::nifti:
    case VolumeFormat::metaimage:
    case VolumeFormat::vtk:
      if (format == VolumeFormat::vtk && !g.direction.isIdentity(1e-9))
        throw InputError("legacy VTK cannot hold a volume's direction; write NRRD, NIfTI or MetaImage for a rotated volume");
      staged_files(target, [&](const std::string& p) { detail::write_itk(v, p, opt.compress, opt.keys); });
      return;
    case VolumeFormat::tiff:
      staged_files(target, [&](const std::string& p) { detail::write_tiff(v, p, opt.compress); });
      return;
    case VolumeFormat::tiff_slices:
      core::write_folder_atomic(path, [&](const std::string& dir) { detail::write_tiff_slices(v, dir, opt.compress); }, false);
      return;
    case VolumeFormat::dicom_series:
      if (type_of(v) == VoxelType::f32) {
        throw InputError("DICOM holds integer voxels; convert the float volume to uint8 or uint16 first");
      }
      core::write_folder_atomic(path, [&](const std::string& dir) { detail::write_dicom_series(v, dir); }, false);
      return;
    case VolumeFormat::raw: {
      // Both files are staged together, and a JSON file that is not a raw sidecar is not
      // overwritten (`volume convert x.nrrd plant.json` must not destroy a plant).
      const fs::path sidecar = raw_pair(path).second;
      if (fs::exists(sidecar)) {
        const auto j = nlohmann::json::parse(core::read_text_file(sidecar.string()), nullptr, false);
        if (!j.is_object() || j.value("format", "") != kRawFormat) {
          throw IoError(sidecar.string() + ": exists and is not a raw-volume sidecar; it is not overwritten");
        }
      }
      staged_files(sidecar, [&](const std::string& p) { write_raw(v, p); });
      return;
    }
  }
}

}  // namespace anthesis::volume
