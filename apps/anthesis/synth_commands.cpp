// synth ct, photo, scan: a flower as a simulated instrument sees it, with everything a test of
// the matching reconstruction pipeline needs beside it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "flower/session.h"
#include "io/mesh_io.h"
#include "synth/ct.h"
#include "synth/photo.h"
#include "synth/scan.h"
#include "volume/slice.h"
#include "volume/volume_io.h"

namespace anthesis::cli {
namespace fs = std::filesystem;

namespace {
void check_output_dir(const std::string& out) {
  if (fs::exists(out) && !fs::is_directory(out)) throw IoError(out + ": exists and is not a folder");
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) throw IoError(out + ": folder '" + parent.string() + "' does not exist");
}

// The output folder is written whole or not at all; an earlier run's is replaced.
template <typename F>
void staged_output(const std::string& out, F&& write) {
  check_output_dir(out);
  core::write_folder_atomic(out, [&](const std::string& dir) { write(fs::path(dir)); }, true);
}

struct SynthCtArgs {
  PlantSource source;
  std::string output;       ///< folder
  synth::CtOptions options;
  bool whole = false;       ///< scan stems and leaves too, not only the flower head
  std::string extension = "nrrd";  ///< volume file type: nrrd, nii.gz, mha, tif
};

/// Whether organ `i` lies "whole" in the scanned grid, is "cropped" by it, or is "outside".
std::string in_scan(const flower::Plant& plant, int i, const volume::Grid& g) {
  const core::TriangleMesh m = plant.world_mesh(i);
  if (m.empty()) return "outside";
  core::Bounds grid;
  for (int c = 0; c < 8; ++c)
    grid.add(g.point_of(core::Vec3(c & 1 ? g.dims[0] - 1 : 0, c & 2 ? g.dims[1] - 1 : 0, c & 4 ? g.dims[2] - 1 : 0)));
  int inside = 0;
  for (const core::Vec3& p : m.positions) {
    const core::Vec3 mm = synth::ct_point(p);
    inside += (mm.array() >= grid.min.array()).all() && (mm.array() <= grid.max.array()).all();
  }
  return inside == m.vertex_count() ? "whole" : inside == 0 ? "outside" : "cropped";
}

int run_synth_ct(SynthCtArgs a) {
  const std::string ext = a.extension;
  if (ext != "nrrd" && ext != "nii.gz" && ext != "nii" && ext != "mha" && ext != "tif") {
    throw InputError("--volume-format = '" + ext + "' is not one of nrrd, nii.gz, nii, mha, tif");
  }
  check_output_dir(a.output);
  const flower::Plant plant = plant_from(a.source);
  synth::CtOptions& o = a.options;
  o.head_only = !a.whole;
  o.seed = a.source.seed;
  ProgressBar bar("synth ct");
  o.progress = bar.callback();
  const auto t0 = std::chrono::steady_clock::now();
  const synth::CtScan scan = synth::simulate_ct(plant, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  staged_output(a.output, [&](const fs::path& dir) {
    volume::write_volume(scan.ct, (dir / ("ct." + ext)).string());
    // Each label's name in the header (NRRD key/values, MetaImage fields) and a colour table
    // beside it (3D Slicer's .ctbl: "value name r g b a"), so a viewer names what it shows.
    volume::VolumeWriteOptions label_options;
    std::string table = "# Anthesis label colours: value name r g b a\n0 background 0 0 0 0\n";
    for (const auto& t : scan.organs) {
      label_options.keys.emplace_back("label_" + std::to_string(t.label), t.name);
      const core::Vec4 c = t.label - 1 < static_cast<int>(scan.truth.organs.size())
                               ? scan.truth.organs[static_cast<size_t>(t.label - 1)].material.base_color
                               : core::Vec4(0.8, 0.8, 0.8, 1.0);
      char line[160];
      std::snprintf(line, sizeof line, "%d %s %d %d %d 255\n", t.label, t.name.c_str(),
                    static_cast<int>(std::lround(255.0 * core::linear_to_srgb(c[0]))), static_cast<int>(std::lround(255.0 * core::linear_to_srgb(c[1]))),
                    static_cast<int>(std::lround(255.0 * core::linear_to_srgb(c[2]))));
      table += line;
    }
    volume::write_volume(scan.labels, (dir / ("labels." + ext)).string(), label_options);
    core::write_file_atomic((dir / "labels.ctbl").string(), table);
    io::write_plant(scan.truth, (dir / "truth.glb").string());
    flower::CtSession session = scan.session;
    session.volume = "ct." + ext;
    flower::write_ct_session(session, (dir / "session.json").string());

    const volume::Grid& g = scan.ct.grid;
    nlohmann::json organs = nlohmann::json::array();
    const double voxel_mm3 = o.voxel * o.voxel * o.voxel;
    for (const auto& t : scan.organs) {
      // volume_mm3 is the whole organ's; labelled_volume_mm3 what the scan holds of it, which is
      // less for an organ the scanned region crops (a stem below a head-only scan).
      organs.push_back({{"label", t.label}, {"name", t.name}, {"kind", std::string(flower::organ_kind_name(t.kind))},
                        {"volume_mm3", t.volume_mm3}, {"labelled_voxels", t.voxels},
                        {"labelled_volume_mm3", static_cast<double>(t.voxels) * voxel_mm3}, {"filled_voxels", t.filled},
                        {"in_scan", in_scan(scan.truth, t.label - 1, g)}, {"thickness_mm", t.thickness_mm}});
    }
    const nlohmann::json truth{{"format", "anthesis-ct-truth"},
                               {"ct", "ct." + ext},
                               {"labels", "labels." + ext},
                               {"label_colors", "labels.ctbl"},
                               {"model", "truth.glb"},
                               {"session", "session.json"},
                               {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
                               {"voxel_mm", o.voxel},
                               {"origin_mm", {g.origin[0], g.origin[1], g.origin[2]}},
                               {"contact", o.contact},
                               {"pressed_vertices", scan.pressed_vertices},
                               {"noise", o.noise},
                               {"psf_sigma_voxels", o.psf_sigma},
                               {"seed", o.seed},
                               {"organs", organs}};
    core::write_file_atomic((dir / "truth.json").string(), truth.dump(1) + "\n");

    // Previews of the two cross sections of the CT paper (Fig. 4f, g) at the receptacle.
    const core::Vec3 top = session.frame.receptacle_top, b1 = session.frame.b1, b2 = session.frame.b2;
    const volume::AnyVolume ct = scan.ct;
    const double lo = o.air * o.full_scale, hi = o.stem * o.full_scale;
    volume::PlaneSection plane;
    plane.center = top + 2.0 * b1;
    plane.right = b2;
    plane.down = b1.cross(b2);
    plane.pitch = o.voxel;
    plane.width = static_cast<int>(std::max(g.dims[0], g.dims[2]));
    plane.height = plane.width;
    core::write_png(volume::to_image(volume::plane_section(ct, plane), lo, hi), (dir / "section_plane.png").string());
    volume::EllipsoidSection ell;
    ell.center = top;
    ell.b1 = b1;
    ell.b2 = b2;
    const double r = 0.3 * std::max({g.dims[0], g.dims[1], g.dims[2]}) * o.voxel;
    ell.radii = core::Vec3(r, r, r);
    ell.width = 720;
    ell.height = 240;
    core::write_png(volume::to_image(volume::ellipsoid_section(ct, ell), lo, hi), (dir / "section_ellipsoid.png").string());
    volume::PlaneSection side;
    side.center = g.point_of(0.5 * core::Vec3(static_cast<double>(g.dims[0] - 1), static_cast<double>(g.dims[1] - 1),
                                              static_cast<double>(g.dims[2] - 1)));
    side.center = top + (side.center - top).dot(b1) * b1;  // through the axis
    side.right = b1.cross(b2);  // b3: across the flower, whatever way its axis points
    side.down = -b1;
    side.pitch = o.voxel;
    side.width = static_cast<int>(std::max({g.dims[0], g.dims[1], g.dims[2]}));
    side.height = side.width;
    core::write_png(volume::to_image(volume::plane_section(ct, side), lo, hi), (dir / "section_side.png").string());
  });
  const volume::Grid& g = scan.ct.grid;
  std::string missing;
  int labelled = 0;
  for (const auto& t : scan.organs) {
    if (t.voxels > 0)
      ++labelled;
    else
      missing += (missing.empty() ? "" : ", ") + t.name;
  }
  std::printf("wrote %s: CT %lld x %lld x %lld at %.3g mm, %d of %zu organs labelled, session and truth (%.2f s)\n", a.output.c_str(),
              static_cast<long long>(g.dims[0]), static_cast<long long>(g.dims[1]), static_cast<long long>(g.dims[2]), o.voxel,
              labelled, scan.organs.size(), seconds);
  if (!missing.empty())
    std::printf("  no voxels (outside the scanned region, or thinner than half a voxel): %s%s\n", missing.c_str(),
                o.head_only ? "; --whole scans the whole plant" : "");
  if (o.contact) std::printf("  %d petal vertices pressed into contact\n", scan.pressed_vertices);
  return 0;
}

struct SynthPhotoArgs {
  PlantSource source;
  std::string output;        ///< folder
  synth::PhotoOptions options;
  bool perspective = false;  ///< default: parallel projection (paper 001)
};

int run_synth_photo(SynthPhotoArgs a) {
  check_output_dir(a.output);
  const flower::Plant plant = plant_from(a.source);
  synth::PhotoOptions& o = a.options;
  o.orthographic = !a.perspective;
  o.seed = a.source.seed;
  ProgressBar bar("synth photo");
  o.progress = bar.callback();
  const synth::Photo photo = synth::simulate_photo(plant, o);
  if (photo.petals.empty())
    std::fprintf(stderr, "anthesis: warning: the plant has no petal or sepal, so no petal masks are written\n");
  staged_output(a.output, [&](const fs::path& dir) {
    core::write_png(photo.image, (dir / "photo.png").string());
    for (size_t n = 0; n < photo.petals.size(); ++n) {
      core::write_png(photo.mask(n), (dir / ("mask_" + std::to_string(n) + ".png")).string());
    }
    io::write_plant(plant, (dir / "truth.glb").string());
    core::write_file_atomic((dir / "truth.json").string(), photo.truth_json() + "\n");
    flower::write_photo_session(photo.session, (dir / "session.json").string());
  });
  int hidden = 0;
  for (const auto& t : photo.petals) hidden += t.layer > 0 ? 1 : 0;
  std::printf("wrote %s: photo %d x %d (%s), %zu petal masks (%d partly hidden), centre at pixel (%.1f, %.1f)\n",
              a.output.c_str(), o.width, o.height, o.orthographic ? "parallel projection" : "perspective", photo.petals.size(),
              hidden, photo.centre_pixel.x(), photo.centre_pixel.y());
  return 0;
}

struct SynthScanArgs {
  PlantSource source;
  std::string output;  ///< folder
  synth::ScanOptions options;
};

int run_synth_scan(SynthScanArgs a) {
  check_output_dir(a.output);
  const flower::Plant plant = plant_from(a.source);
  synth::ScanOptions& o = a.options;
  o.seed = a.source.seed;
  ProgressBar bar("synth scan");
  o.progress = bar.callback();
  const synth::PlantScan scan = synth::simulate_scan(plant, o);
  staged_output(a.output, [&](const fs::path& dir) {
    io::write_ply(scan.reference, (dir / "reference.ply").string());
    for (const auto& part : scan.parts) {
      io::write_ply(part.points, (dir / ("part_" + part.name + ".ply")).string());
      io::write_ply(part.deformed, (dir / ("part_" + part.name + "_deformed.ply")).string());
    }
    io::write_plant(plant, (dir / "truth.glb").string());
    core::write_file_atomic((dir / "truth.json").string(), scan.truth_json() + "\n");
    flower::write_scan_session(scan.session(), (dir / "session.json").string());
  });
  std::printf("wrote %s: reference scan of %zu points from %d views, %zu parts scanned from one side\n", a.output.c_str(),
              scan.reference.positions.size(), o.views + 1, scan.parts.size());
  // A part with few points cannot be reconstructed from them: say which, and what helps.
  int sparse = 0;
  const synth::PartScan* fewest = nullptr;
  for (const auto& part : scan.parts) {
    if (part.points.positions.size() >= 100) continue;
    ++sparse;
    if (!fewest || part.points.positions.size() < fewest->points.positions.size()) fewest = &part;
  }
  if (fewest)
    std::fprintf(stderr, "anthesis: warning: %d of %zu parts have under 100 points at --spacing %s mm (fewest: %s, %zu); a "
                 "smaller --spacing samples them densely enough to reconstruct\n", sparse, scan.parts.size(),
                 core::format_rounded(o.spacing, 3).c_str(), fewest->name.c_str(), fewest->points.positions.size());
  return 0;
}

}  // namespace

void add_synth_commands(CLI::App& app, Commands& out) {
  auto* syn = app.add_subcommand("synth", "Simulate an instrument on a flower, with ground truth (ct, photo, scan)");
  syn->require_subcommand(1);
  auto sct = std::make_shared<SynthCtArgs>();
  auto* sc = syn->add_subcommand("ct", "Simulated X-ray CT: volume, label volume, organ volumes, the CT method's session");
  add_source(sc, sct->source, "Random seed of a generated flower and of the noise");
  sc->add_option("-o,--output", sct->output, "Output folder")->required();
  add_fields(sc, sct->options, synth::ct_option_table(), {"voxel", "noise", "psf_sigma:psf", "contact", "max_dim"});
  sc->add_flag("--whole", sct->whole, "Scan stems and leaves too, not only the flower head");
  sc->add_option("--volume-format", sct->extension, "Volume files: nrrd (default), nii.gz, nii, mha, tif");
  out.push_back({sc, [sct] { return run_synth_ct(*sct); }});

  auto sph = std::make_shared<SynthPhotoArgs>();
  auto* sp = syn->add_subcommand("photo", "Simulated photo: image, a mask a petal, occlusion order, visibility, camera, centre pixel");
  add_source(sp, sph->source, "Random seed of a generated flower, the sampling and the clutter");
  sp->add_option("-o,--output", sph->output, "Output folder")->required();
  add_fields(sp, sph->options, synth::photo_option_table(), {"width", "height", "azimuth", "elevation"});
  sp->add_flag("--perspective", sph->perspective, "Perspective instead of the parallel projection paper 001 assumes");
  add_fields(sp, sph->options, synth::photo_option_table(), {"fov", "clutter"});
  out.push_back({sp, [sph] { return run_synth_photo(*sph); }});

  auto ssc = std::make_shared<SynthScanArgs>();
  auto* ss = syn->add_subcommand("scan", "Simulated part scans (paper 003): reference scan, parts cut, bent, scanned one-sided, placed");
  add_source(ss, ssc->source, "Random seed of a generated flower, the noise and the placements");
  ss->add_option("-o,--output", ssc->output, "Output folder")->required();
  add_fields(ss, ssc->options, synth::scan_option_table(), {"spacing", "noise", "views", "bend", "max_rays"});
  out.push_back({ss, [ssc] { return run_synth_scan(*ssc); }});
}

}  // namespace anthesis::cli
