// anthesis ct fit | auto | baseline: a flower from a CT volume and the session of clicks that
// guides paper 000's active curves and surfaces, or from the session the auto mode finds, or the
// conventional segmentations it is compared with, each optionally scored against a simulated
// scan's truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_reader.h"
#include "ct/auto_session.h"
#include "ct/baseline.h"
#include "ct/reconstruct.h"
#include "eval/segmentation.h"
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
  std::string score;    ///< an anthesis-ct-truth file: score the labels against its sheets
};

struct CtAutoArgs {
  std::string volume;
  std::vector<std::string> outputs;
  std::string write_session;  ///< the session found, for the studio to correct
  std::string labels;
  std::string report;
  std::string score;
};

struct CtBaselineArgs {
  std::string volume;
  std::string session;
  std::string method = "graph-cut";
  std::vector<std::string> outputs;
  std::string labels;
  std::string report;
  std::string score;
};

/// The session, and the volume it or the command line names.
struct CtInput {
  flower::CtSession session;
  std::string path;
  volume::AnyVolume volume;
};
CtInput read_ct_input(const std::string& volume_arg, const std::string& session_path) {
  CtInput in;
  in.session = flower::read_ct_session(session_path);
  in.path = volume_arg;
  if (in.path.empty()) {
    if (in.session.volume.empty()) throw InputError(session_path + ": the session names no volume; give the volume as the first argument");
    in.path = flower::session_file(session_path, in.session.volume);
  }
  in.volume = volume::read_volume(in.path);
  return in;
}

/// The truth of a simulated scan (`anthesis synth ct`'s truth.json): its label volume and the
/// sheets (petals, sepals, bracts, leaves) to score.
struct CtTruth {
  volume::Volume<uint16_t> labels;
  std::vector<eval::ScoredOrgan> sheets;
};
CtTruth read_ct_truth(const std::string& path) {
  const nlohmann::json j = core::parse_json(core::read_text_file(path), path);
  const core::JsonReader r(j, fs::path(path).filename().string());
  r.object();
  if (r.at("format").string() != "anthesis-ct-truth") throw InputError(path + ": not an anthesis-ct-truth file (anthesis synth ct writes one)");
  CtTruth t;
  const std::string labels = flower::session_file(path, r.at("labels").string());
  volume::AnyVolume v = volume::read_volume(labels);
  auto* u16 = std::get_if<volume::Volume<uint16_t>>(&v);
  if (!u16) throw InputError(labels + ": a label volume must hold 16-bit unsigned labels");
  t.labels = std::move(*u16);
  const core::JsonReader organs = r.at("organs");
  for (size_t i = 0; i < organs.array_size(0, 65535, "organs"); ++i) {
    const core::JsonReader o = organs.at(i);
    const auto kind = flower::organ_kind_from_name(o.at("kind").string());
    if (kind && flower::is_sheet(*kind)) t.sheets.push_back({static_cast<int>(o.at("label").integer(1, 65535)), o.at("name").string()});
  }
  return t;
}

/// A label volume with each label's organ name in its header ("label_N": name).
template <class NameOf>
void write_labels(const volume::Volume<uint16_t>& labels, const std::string& path, const NameOf& name_of, size_t count) {
  volume::VolumeWriteOptions lo;
  for (size_t i = 0; i < count; ++i) lo.keys.emplace_back("label_" + std::to_string(i + 1), name_of(i));
  volume::write_volume(labels, path, lo);
}

/// Scores a label volume against a truth file, prints the summary, returns the report's JSON.
nlohmann::json score_labels(const volume::Volume<uint16_t>& labels, const std::string& truth_path, const char* what) {
  const CtTruth truth = read_ct_truth(truth_path);
  const eval::SegmentationScore s = eval::score_segmentation(truth.labels, labels, truth.sheets);
  std::printf("%s: %zu sheets, %d found, %d merged, %d with wrong topology, %d separated, mean Dice %.3f\n", what, s.organs.size(),
              s.found, s.merged, s.topology_wrong, s.separated, s.mean_dice);
  nlohmann::json organs = nlohmann::json::array();
  for (const eval::OrganSegmentScore& o : s.organs)
    organs.push_back({{"name", o.name}, {"segment", o.segment}, {"dice", o.dice}, {"found", o.found}, {"merged_with", o.merged_with},
                      {"components", o.topology.components}, {"tunnels", o.topology.tunnels}, {"cavities", o.topology.cavities}});
  return {{"sheets", s.organs.size()}, {"found", s.found}, {"merged", s.merged}, {"topology_wrong", s.topology_wrong},
          {"separated", s.separated}, {"mean_dice", s.mean_dice}, {"organs", organs}};
}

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
  const CtInput in = read_ct_input(a.volume, a.session);
  const flower::CtSession& session = in.session;
  const std::string& path = in.path;
  const volume::AnyVolume& v = in.volume;
  ProgressBar bar("ct fit");
  ct::FitOptions opt;
  opt.progress = bar.callback();
  const auto t0 = std::chrono::steady_clock::now();
  ct::Reconstruction r = ct::reconstruct(v, session, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.plant.name == "ct") r.plant.name = fs::path(path).stem().string();
  for (const std::string& o : a.outputs) io::write_plant(r.plant, o);
  if (!a.labels.empty()) write_labels(r.labels, a.labels, [&](size_t i) { return r.organs[i].name; }, r.organs.size());
  nlohmann::json report = report_json(r, volume::grid_of(v));
  if (!a.score.empty()) report["segmentation"] = score_labels(r.labels, a.score, "ct fit");
  if (!a.report.empty()) core::write_file_atomic(a.report, report.dump(1) + "\n");
  std::printf("fitted %zu organs from %s (%.2f s, preprocessing %.2f s):", r.organs.size(), path.c_str(), seconds, r.preprocess_seconds);
  for (const ct::OrganFit& f : r.organs) std::printf(" %s", f.name.c_str());
  std::printf("\n");
  for (const std::string& n : r.notes) std::fprintf(stderr, "anthesis: note: %s\n", n.c_str());
  return 0;
}

int run_ct_auto(const CtAutoArgs& a) {
  for (const std::string& o : a.outputs) check_output_folder(o);
  for (const std::string* o : {&a.write_session, &a.labels, &a.report})
    if (!o->empty()) check_output_folder(*o);
  if (a.outputs.empty() && a.write_session.empty() && a.report.empty() && a.labels.empty())
    throw InputError("ct auto: give -o for the flower, --write-session for the session, --report or --labels");
  const volume::AnyVolume v = volume::read_volume(a.volume);
  ProgressBar bar("ct auto");
  const core::Progress progress(bar.callback());
  const auto t0 = std::chrono::steady_clock::now();
  ct::PreprocessOptions po;
  po.background_sigmas = ct::AutoOptions{}.background_sigmas;
  po.progress = progress.sub(0.0, 0.4).callback();
  const ct::Preprocessed pre = ct::preprocess(v, po);
  const double preprocess_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ct::AutoSession found = ct::auto_session(pre);
  progress.report(0.5);
  if (!a.write_session.empty()) {
    // The volume as a path from the session's folder, so the studio opens both.
    const fs::path folder = fs::absolute(a.write_session).parent_path();
    found.session.volume = fs::relative(fs::absolute(a.volume), folder).generic_string();
    flower::write_ct_session(found.session, a.write_session);
  }
  nlohmann::json organs = nlohmann::json::array();
  for (const ct::AutoOrgan& o : found.organs)
    organs.push_back({{"name", o.name}, {"kind", std::string(flower::organ_kind_name(o.kind))}, {"confidence", o.confidence}, {"basis", o.basis}});
  nlohmann::json report{{"format", "anthesis-ct-auto"}, {"version", 1}, {"preprocess_seconds", preprocess_seconds},
                        {"session_seconds", found.seconds}, {"sections", found.upright ? "planes across b1" : "spheres about the receptacle top"},
                        {"found", organs}, {"notes", found.notes}};
  const auto count = [](size_t n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); };
  std::printf("found %s, %s, %s and %s in %s (%.2f s, preprocessing %.2f s)\n",
              found.session.stem.control_points.empty() ? "no stem" : "the stem", count(found.session.pistils.size(), "pistil", "pistils").c_str(),
              count(found.session.stamens.size(), "stamen", "stamens").c_str(), count(found.session.petals.size(), "sheet", "sheets").c_str(),
              a.volume.c_str(), found.seconds, preprocess_seconds);
  for (const ct::AutoOrgan& o : found.organs)
    if (o.confidence < 0.5) std::printf("  check %s: confidence %.2f (%s)\n", o.name.c_str(), o.confidence, o.basis.c_str());
  for (const std::string& n : found.notes) std::fprintf(stderr, "anthesis: note: %s\n", n.c_str());
  if (!a.outputs.empty() || !a.labels.empty() || !a.score.empty()) {
    ct::FitOptions opt;
    opt.progress = progress.sub(0.5, 1.0).callback();
    opt.skip_failed = true;  // an organ found wrongly is left off with a note, not fatal
    ct::Reconstruction r;
    try {
      r = ct::reconstruct(pre, found.session, opt);
    } catch (const InputError& e) {
      // What was found is still reported; the flower is not written.
      if (!a.report.empty()) core::write_file_atomic(a.report, report.dump(1) + "\n");
      throw InputError(std::string("ct auto: nothing found can be fitted (") + e.what() + ")" +
                       (a.write_session.empty() ? "" : "; the session found is in " + a.write_session + " for correction"));
    }
    r.preprocess_seconds = preprocess_seconds;
    r.plant.name = fs::path(a.volume).stem().string();
    for (const std::string& o : a.outputs) io::write_plant(r.plant, o);
    if (!a.labels.empty()) write_labels(r.labels, a.labels, [&](size_t i) { return r.organs[i].name; }, r.organs.size());
    report["fit"] = report_json(r, volume::grid_of(v));
    if (!a.score.empty()) report["segmentation"] = score_labels(r.labels, a.score, "ct auto");
    std::printf("fitted %zu organs (%.2f s in all)\n", r.organs.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (const std::string& n : r.notes) std::fprintf(stderr, "anthesis: note: %s\n", n.c_str());
  }
  if (!a.report.empty()) core::write_file_atomic(a.report, report.dump(1) + "\n");
  return 0;
}

int run_ct_baseline(const CtBaselineArgs& a) {
  const auto method = ct::baseline_method_from(a.method);
  if (!method) throw InputError("--method " + a.method + ": expected iso, region-growing or graph-cut");
  for (const std::string& o : a.outputs) check_output_folder(o);
  if (!a.labels.empty()) check_output_folder(a.labels);
  if (!a.report.empty()) check_output_folder(a.report);
  const CtInput in = read_ct_input(a.volume, a.session);
  ProgressBar bar("ct baseline");
  ct::BaselineOptions opt;
  opt.progress = bar.callback();
  ct::BaselineResult r = ct::run_baseline(*method, in.volume, in.session, opt);
  r.plant.name = fs::path(in.path).stem().string() + "-" + a.method;
  for (const std::string& o : a.outputs) io::write_plant(r.plant, o);
  if (!a.labels.empty()) write_labels(r.labels, a.labels, [&](size_t i) { return r.segments[i].name; }, r.segments.size());
  nlohmann::json segments = nlohmann::json::array();
  for (size_t i = 0; i < r.segments.size(); ++i)
    segments.push_back({{"label", i + 1}, {"name", r.segments[i].name}, {"voxels", r.segments[i].voxels},
                        {"triangles", r.segments[i].mesh.triangle_count()}});
  nlohmann::json report{{"format", "anthesis-ct-baseline"}, {"version", 1}, {"method", a.method}, {"threshold_8bit", r.threshold_8bit},
                        {"constraints", r.constraints}, {"seconds", r.seconds}, {"segments", segments}};
  if (r.sigma > 0) report["sigma_8bit"] = r.sigma;
  std::printf("%s: %zu segments from %s (%lld constraint voxels, %.2f s)\n", a.method.c_str(), r.segments.size(), in.path.c_str(),
              static_cast<long long>(r.constraints), r.seconds);
  if (!a.score.empty()) report["segmentation"] = score_labels(r.labels, a.score, a.method.c_str());
  if (!a.report.empty()) core::write_file_atomic(a.report, report.dump(1) + "\n");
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
  f->add_option("--score", fit->score, "Score the fitted organs' labels against a simulated scan's truth.json (anthesis synth ct): sheets found, merged, topology");
  out.push_back({f, [fit] { return run_ct_fit(*fit); }});

  auto au = std::make_shared<CtAutoArgs>();
  auto* u = ct->add_subcommand("auto", "Find the session without clicks (stem from the volume's border, shafts from the level sets, sheets traced across sections) and fit it");
  u->add_option("volume", au->volume, "CT volume (NRRD, NIfTI, MetaImage, TIFF, DICOM folder, raw)")->required();
  u->add_option("-o,--output", au->outputs, "Output model (.glb .gltf .obj .ply .stl .json); repeatable");
  u->add_option("--write-session", au->write_session, "Also write the session found (anthesis-ct-session), for the studio to correct and `ct fit` to refit");
  u->add_option("--labels", au->labels, "Also write the fitted organs as a label volume (organ index + 1 a voxel)");
  u->add_option("--report", au->report, "Also write a JSON report: each organ found with its confidence, and the fit's report");
  u->add_option("--score", au->score, "Score the fitted organs' labels against a simulated scan's truth.json (anthesis synth ct)");
  out.push_back({u, [au] { return run_ct_auto(*au); }});

  auto base = std::make_shared<CtBaselineArgs>();
  auto* b = ct->add_subcommand("baseline", "Segment the volume as paper 000's baselines do (iso-surface, seeded region growing, graph cut), seeded by the session's strokes");
  b->add_option("volume", base->volume, "CT volume; default: the session's");
  b->add_option("--session", base->session, "The session JSON whose strokes seed the segmentation")->required();
  b->add_option("--method", base->method, "iso, region-growing or graph-cut (default graph-cut)");
  b->add_option("-o,--output", base->outputs, "Output model, one organ a segment (.glb .gltf .obj .ply .stl .json); repeatable");
  b->add_option("--labels", base->labels, "Also write the segments as a label volume (segment index + 1 a voxel)");
  b->add_option("--report", base->report, "Also write a JSON report: segments, constraints, time, and the score when --score is given");
  b->add_option("--score", base->score, "Score the segments against a simulated scan's truth.json (anthesis synth ct)");
  out.push_back({b, [base] { return run_ct_baseline(*base); }});
}

}  // namespace anthesis::cli
