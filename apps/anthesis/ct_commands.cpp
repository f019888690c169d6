// anthesis ct fit: a flower from a CT volume and the session of clicks that guides paper 000's
// active curves and surfaces.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "core/error.h"
#include "core/file_io.h"
#include "ct/reconstruct.h"
#include "io/mesh_io.h"
#include "volume/volume_io.h"

namespace anthesis::cli {
namespace {

namespace fs = std::filesystem;

struct CtFitArgs {
  std::string volume;   ///< empty: the session's
  std::string session;
  std::vector<std::string> outputs;
  std::string labels;   ///< a label volume of the fitted organs
  std::string report;   ///< JSON: per organ
};

nlohmann::json report_json(const ct::Reconstruction& r, const volume::Grid& g) {
  const double voxel = g.spacing.mean();
  nlohmann::json organs = nlohmann::json::array();
  for (size_t i = 0; i < r.organs.size(); ++i) {
    const ct::OrganFit& f = r.organs[i];
    nlohmann::json o{{"label", i + 1},
                     {"name", f.name},
                     {"kind", std::string(flower::organ_kind_name(f.kind))},
                     {"voxels", f.voxels},
                     {"triangles", f.mesh.triangle_count()},
                     {"seconds", f.seconds}};
    if (f.mean_radius > 0) o["mean_radius_mm"] = f.mean_radius * voxel;
    if (!f.axis.empty()) {
      double length = 0;
      for (size_t k = 1; k < f.axis.size(); ++k) length += (g.point_of(f.axis[k]) - g.point_of(f.axis[k - 1])).norm();
      o["axis_length_mm"] = length;
    }
    if (f.head_voxels > 0) o["head_voxels"] = f.head_voxels, o["head_capped"] = f.head_capped;
    if (f.surface_vertices > 0) {
      o["surface_vertices"] = f.surface_vertices;
      o["descent_iterations"] = f.iterations;
      o["mean_thickness_mm"] = f.mean_thickness * voxel;
    }
    organs.push_back(o);
  }
  return {{"format", "anthesis-ct-fit"}, {"version", 1}, {"threshold_8bit", r.threshold_8bit},
          {"preprocess_seconds", r.preprocess_seconds}, {"organs", organs}, {"notes", r.notes}};
}

int run_ct_fit(const CtFitArgs& a) {
  for (const std::string& o : a.outputs) check_output_folder(o);
  if (!a.labels.empty()) check_output_folder(a.labels);
  if (!a.report.empty()) check_output_folder(a.report);
  const flower::CtSession session = flower::read_ct_session(a.session);
  std::string path = a.volume;
  if (path.empty()) {
    if (session.volume.empty()) throw InputError(a.session + ": the session names no volume; give the volume as the first argument");
    path = flower::session_file(a.session, session.volume);
  }
  const volume::AnyVolume v = volume::read_volume(path);
  ProgressBar bar("ct fit");
  ct::FitOptions opt;
  opt.progress = bar.callback();
  const auto t0 = std::chrono::steady_clock::now();
  ct::Reconstruction r = ct::reconstruct(v, session, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.plant.name == "ct") r.plant.name = fs::path(path).stem().string();
  for (const std::string& o : a.outputs) io::write_plant(r.plant, o);
  if (!a.labels.empty()) {
    volume::VolumeWriteOptions lo;
    for (size_t i = 0; i < r.organs.size(); ++i) lo.keys.emplace_back("label_" + std::to_string(i + 1), r.organs[i].name);
    volume::write_volume(r.labels, a.labels, lo);
  }
  if (!a.report.empty()) core::write_file_atomic(a.report, report_json(r, volume::grid_of(v)).dump(1) + "\n");
  std::printf("fitted %zu organs from %s (%.2f s, preprocessing %.2f s):", r.organs.size(), path.c_str(), seconds, r.preprocess_seconds);
  for (const ct::OrganFit& f : r.organs) std::printf(" %s", f.name.c_str());
  std::printf("\n");
  for (const std::string& n : r.notes) std::fprintf(stderr, "anthesis: note: %s\n", n.c_str());
  return 0;
}

}  // namespace

void add_ct_commands(CLI::App& app, Commands& out) {
  auto* ct = app.add_subcommand("ct", "Reconstruct a flower from an X-ray CT volume (paper 000's active curves and surfaces)");
  ct->require_subcommand(1);
  auto fit = std::make_shared<CtFitArgs>();
  auto* f = ct->add_subcommand("fit", "Fit the organs a CT session's clicks guide (stem, receptacle, pistils, stamens, petals, sepals) into a flower");
  f->add_option("volume", fit->volume, "CT volume (NRRD, NIfTI, MetaImage, TIFF, DICOM folder, raw); default: the session's");
  f->add_option("--session", fit->session, "The session JSON (anthesis-ct-session): threshold, control points, seeds")->required();
  f->add_option("-o,--output", fit->outputs, "Output model (.glb .gltf .obj .ply .stl .json); repeatable")->required();
  f->add_option("--labels", fit->labels, "Also write the fitted organs as a label volume (organ index + 1 a voxel)");
  f->add_option("--report", fit->report, "Also write a JSON report: each organ's voxels, radius, axis length, thickness and time");
  out.push_back({f, [fit] { return run_ct_fit(*fit); }});
}

}  // namespace anthesis::cli
