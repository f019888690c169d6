// anthesis volume info | convert | slice: what a CT user does first with a volume file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "volume/slice.h"
#include "volume/volume_io.h"

namespace anthesis::cli {
namespace {

using volume::Vec3;

Vec3 parse_vec3(const std::string& text, const std::string& what) {
  Vec3 v;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  in >> v[0] >> c1 >> v[1] >> c2 >> v[2];
  std::string rest;
  if (in.fail() || c1 != ',' || c2 != ',' || (in >> rest) || !v.allFinite()) {
    throw InputError(what + " = '" + text + "' is not three numbers x,y,z");
  }
  return v;
}

std::pair<int, int> parse_size(const std::string& text, const std::string& what) {
  int w = 0, h = 0;
  char c = 0;
  std::istringstream in(text);
  in >> w >> c >> h;
  std::string rest;
  if (in.fail() || (c != ',' && c != 'x') || (in >> rest) || w <= 0 || h <= 0 || w > 8192 || h > 8192) {
    throw InputError(what + " = '" + text + "' is not a size W,H of 1 to 8192 pixels");
  }
  return {w, h};
}

nlohmann::json vec_json(const Vec3& v) { return {v[0], v[1], v[2]}; }


struct VolumeInfoArgs {
  std::string input;
  bool json = false;
};

struct VolumeConvertArgs {
  std::string input;
  std::string output;
  std::string type;    ///< uint8, uint16 or float; empty keeps the type
  std::vector<double> window;  ///< LO,HI mapped onto the type's range
  bool clamp = false;  ///< values cast and clamped instead of rescaled
  std::string format;  ///< a format name for folder outputs (dicom); empty: by the output's extension
  bool no_compress = false;
};

struct VolumeSliceArgs {
  std::string input;
  std::string output;  ///< .png
  std::string axis = "z";
  int64_t index = -1;  ///< -1: the middle slice
  std::string plane_center, right, down;        ///< a plane through a point (mm)
  std::string ellipsoid_center, b1, b2, radii;  ///< the CT paper's ellipsoidal section
  double max_polar = 120;
  std::string size;    ///< W,H pixels of a plane or ellipsoid section
  double pitch = 0;    ///< mm a pixel of a plane section; 0: the finest voxel pitch
  std::string window;  ///< LO,HI grey window; empty: the volume's range
};

int run_volume_info(const VolumeInfoArgs& a) {
  volume::VolumeFileInfo info;
  const volume::AnyVolume v = volume::read_volume(a.input, &info);
  const volume::Grid& g = volume::grid_of(v);
  const volume::Stats s = volume::stats(v);
  nlohmann::json j;
  j["file"] = a.input;
  j["format"] = volume::to_string(info.format);
  j["stored_type"] = info.stored_type;
  j["type"] = volume::to_string(volume::type_of(v));
  j["files"] = info.files;
  j["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
  j["spacing_mm"] = vec_json(g.spacing);
  j["origin_mm"] = vec_json(g.origin);
  j["direction"] = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) j["direction"].push_back(vec_json(g.direction.row(r).transpose()));
  j["extent_mm"] = vec_json(Vec3(g.dims[0] * g.spacing[0], g.dims[1] * g.spacing[1], g.dims[2] * g.spacing[2]));
  j["min"] = s.min;
  j["max"] = s.max;
  j["mean"] = s.mean;
  j["nonzero_voxels"] = s.nonzero;
  if (!info.note.empty()) j["note"] = info.note;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  char line[512];
  std::cout << a.input << ": " << j["format"].get<std::string>() << ", " << info.stored_type << " read as "
            << j["type"].get<std::string>() << (info.files > 1 ? ", " + std::to_string(info.files) + " files" : "") << "\n";
  std::snprintf(line, sizeof line, "  dims     %lld x %lld x %lld voxels\n  spacing  %g x %g x %g mm\n  extent   %g x %g x %g mm\n"
                "  origin   %g, %g, %g mm\n", static_cast<long long>(g.dims[0]), static_cast<long long>(g.dims[1]),
                static_cast<long long>(g.dims[2]), g.spacing[0], g.spacing[1], g.spacing[2], g.dims[0] * g.spacing[0],
                g.dims[1] * g.spacing[1], g.dims[2] * g.spacing[2], g.origin[0], g.origin[1], g.origin[2]);
  std::cout << line;
  if (!g.direction.isIdentity(1e-9)) {
    std::cout << "  direction (rows) ";
    for (int r = 0; r < 3; ++r) std::cout << (r ? " | " : "") << g.direction.row(r);
    std::cout << "\n";
  }
  std::snprintf(line, sizeof line, "  range    %g to %g, mean %g, %lld non-zero voxels (%.1f%%)\n", s.min, s.max, s.mean,
                static_cast<long long>(s.nonzero), 100.0 * static_cast<double>(s.nonzero) / static_cast<double>(g.voxel_count()));
  std::cout << line;
  if (!info.note.empty()) std::cout << "  note     " << info.note << "\n";
  return 0;
}

int run_volume_convert(const VolumeConvertArgs& a) {
  if (!a.format.empty()) volume::volume_format_from_string(a.format);  // refuse a bad name before reading
  volume::AnyVolume v = volume::read_volume(a.input);
  if (!a.window.empty() && a.window.size() != 2) throw InputError("--window takes LO,HI");
  if (!a.window.empty() && a.clamp) throw InputError("--window and --clamp: give one");
  if (!a.window.empty() && a.type.empty()) throw InputError("--window needs --type (the type whose range it fills)");
  if (!a.type.empty()) {
    const volume::VoxelType to = volume::voxel_type_from_string(a.type);
    const volume::Stats st = volume::stats(v);
    const double top = to == volume::VoxelType::u8 ? 255.0 : to == volume::VoxelType::u16 ? 65535.0 : 0.0;
    if (!a.window.empty()) {
      v = volume::window(v, to, a.window[0], a.window[1]);
      std::cout << "mapped [" << a.window[0] << ", " << a.window[1] << "] onto the range of " << a.type << "\n";
    } else if (!a.clamp && top > 0.0 && (st.min < 0.0 || st.max > top) && st.max > st.min) {
      // Values that do not fit the narrower type are rescaled, not clipped.
      v = volume::window(v, to, std::min(0.0, st.min), st.max);
      std::cout << "rescaled [" << std::min(0.0, st.min) << ", " << st.max << "] onto 0-" << top << " (--clamp to clip instead, "
                << "--window LO,HI to choose)\n";
    } else {
      v = volume::convert(v, to);
    }
  }
  const volume::VolumeWriteOptions opt{!a.no_compress};
  if (a.format.empty()) {
    volume::write_volume(v, a.output, opt);
  } else {
    volume::write_volume(v, a.output, volume::volume_format_from_string(a.format), opt);
  }
  const volume::Grid& g = volume::grid_of(v);
  std::cout << "wrote " << a.output << ": " << g.dims[0] << " x " << g.dims[1] << " x " << g.dims[2] << " "
            << volume::to_string(volume::type_of(v)) << "\n";
  return 0;
}

int run_volume_slice(const VolumeSliceArgs& a) {
  check_output_folder(a.output);
  if (core::file_extension(a.output) != "png") throw InputError(a.output + ": a slice is written as .png");
  const int modes = (a.plane_center.empty() ? 0 : 1) + (a.ellipsoid_center.empty() ? 0 : 1);
  if (modes > 1) throw InputError("give --plane or --ellipsoid, not both");
  const volume::AnyVolume v = volume::read_volume(a.input);
  const volume::Grid& g = volume::grid_of(v);
  volume::Section s;
  if (!a.plane_center.empty()) {
    volume::PlaneSection p;
    p.center = parse_vec3(a.plane_center, "--plane");
    if (!a.right.empty()) p.right = parse_vec3(a.right, "--right");
    if (!a.down.empty()) p.down = parse_vec3(a.down, "--down");
    p.pitch = a.pitch > 0 ? a.pitch : g.spacing.minCoeff();
    const double extent = (g.dims[0] * g.spacing[0] + g.dims[1] * g.spacing[1] + g.dims[2] * g.spacing[2]) / 3;
    const int side = static_cast<int>(std::min(4096.0, std::ceil(extent / p.pitch)));
    std::tie(p.width, p.height) = a.size.empty() ? std::pair{side, side} : parse_size(a.size, "--size");
    s = volume::plane_section(v, p);
  } else if (!a.ellipsoid_center.empty()) {
    volume::EllipsoidSection e;
    e.center = parse_vec3(a.ellipsoid_center, "--ellipsoid");
    if (!a.b1.empty()) e.b1 = parse_vec3(a.b1, "--b1");
    if (!a.b2.empty()) e.b2 = parse_vec3(a.b2, "--b2");
    if (!a.radii.empty()) e.radii = parse_vec3(a.radii, "--radii");
    e.max_polar = a.max_polar;
    if (!a.size.empty()) std::tie(e.width, e.height) = parse_size(a.size, "--size");
    s = volume::ellipsoid_section(v, e);
  } else {
    const int axis = a.axis == "x" ? 0 : a.axis == "y" ? 1 : a.axis == "z" ? 2 : -1;
    if (axis < 0) throw InputError("--axis = '" + a.axis + "' is not x, y or z");
    const int64_t index = a.index >= 0 ? a.index : g.dims[axis] / 2;
    s = volume::axis_slice(v, axis, index);
  }
  double lo = 0, hi = 0;
  if (a.window.empty()) {
    const volume::Stats st = volume::stats(v);
    lo = st.min;
    hi = st.max > st.min ? st.max : st.min + 1;
  } else {
    char c = 0;
    std::istringstream in(a.window);
    in >> lo >> c >> hi;
    if (in.fail() || c != ',' || !(hi > lo)) throw InputError("--window = '" + a.window + "' is not LO,HI with HI > LO");
  }
  core::write_png(volume::to_image(s, lo, hi), a.output);
  std::cout << "wrote " << a.output << ": " << s.width << " x " << s.height << " pixels\n";
  return 0;
}

}  // namespace

void add_volume_commands(CLI::App& app, Commands& out) {
  auto* vol = app.add_subcommand("volume", "Volume files (CT): info, convert between formats, slice to PNG");
  vol->require_subcommand(1);
  const std::string formats = "NRRD (.nrrd .nhdr), NIfTI (.nii .nii.gz), MetaImage (.mha .mhd), TIFF stack (.tif), "
                              "a folder of TIFF or DICOM slices, raw with a JSON sidecar (.raw/.json)";
  auto vinfo = std::make_shared<VolumeInfoArgs>();
  auto* vi = vol->add_subcommand("info", "Dimensions, spacing, origin, direction and value range of a volume");
  vi->add_option("input", vinfo->input, "Volume: " + formats)->required();
  vi->add_flag("--json", vinfo->json, "Print JSON");
  out.push_back({vi, [vinfo] { return run_volume_info(*vinfo); }});
  auto vconv = std::make_shared<VolumeConvertArgs>();
  auto* vc = vol->add_subcommand("convert", "Convert a volume to another format (by the output's extension) or type");
  vc->add_option("input", vconv->input, "Volume: " + formats)->required();
  vc->add_option("output", vconv->output, "Output volume; a folder name writes TIFF slices (or DICOM with --format dicom)")
      ->required();
  vc->add_option("--type", vconv->type, "Voxel type of the output: uint8, uint16, float (values that do not fit are rescaled from "
                                        "0-max onto the type's range)");
  vc->add_option("--window", vconv->window, "LO,HI: map this range of values onto the type's whole range, clamping outside")
      ->delimiter(',');
  vc->add_flag("--clamp", vconv->clamp, "Cast and clamp values to the type instead of rescaling");
  vc->add_option("--format", vconv->format, "Output format: nrrd nifti metaimage tiff tiff-slices dicom raw");
  vc->add_flag("--no-compress", vconv->no_compress, "Write uncompressed data");
  out.push_back({vc, [vconv] { return run_volume_convert(*vconv); }});
  auto vsl = std::make_shared<VolumeSliceArgs>();
  auto* vs = vol->add_subcommand("slice", "Write a cross section as a grey PNG: axis slice, plane, or ellipsoidal section");
  vs->add_option("input", vsl->input, "Volume: " + formats)->required();
  vs->add_option("-o,--output", vsl->output, "Output .png")->required();
  vs->add_option("--axis", vsl->axis, "Axis slice across x, y or z (default z)");
  vs->add_option("--index", vsl->index, "Slice index (default: the middle)");
  vs->add_option("--plane", vsl->plane_center, "Plane section through X,Y,Z (mm)");
  vs->add_option("--right", vsl->right, "Plane: the image's right direction X,Y,Z (default 1,0,0)");
  vs->add_option("--down", vsl->down, "Plane: the image's down direction X,Y,Z (default 0,1,0)");
  vs->add_option("--pitch", vsl->pitch, "Plane: mm a pixel (default: the finest voxel pitch)")->check(CLI::Range(0.0, 1e4));
  vs->add_option("--ellipsoid", vsl->ellipsoid_center, "Ellipsoidal section (CT paper Fig. 4g) centred on X,Y,Z (mm)");
  vs->add_option("--b1", vsl->b1, "Ellipsoid: receptacle axis X,Y,Z (default 0,0,1)");
  vs->add_option("--b2", vsl->b2, "Ellipsoid: second axis X,Y,Z (default 1,0,0)");
  vs->add_option("--radii", vsl->radii, "Ellipsoid: semi-axes along b1,b2,b3, mm (default 10,10,10)");
  vs->add_option("--max-polar", vsl->max_polar, "Ellipsoid: rows run from the pole to this angle, degrees")
      ->check(CLI::Range(1.0, 180.0));
  vs->add_option("--size", vsl->size, "Plane or ellipsoid: W,H pixels");
  vs->add_option("--window", vsl->window, "Grey window LO,HI (default: the volume's range)");
  out.push_back({vs, [vsl] { return run_volume_slice(*vsl); }});
}

}  // namespace anthesis::cli
