// eval, traits: how far one model is from another, and what a model's organs measure.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli.h"
#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "eval/distance.h"
#include "eval/organs.h"
#include "eval/traits.h"
#include "io/mesh_io.h"

namespace anthesis::cli {

namespace {

struct EvalArgs {
  std::string truth;
  std::string other;
  io::FileFrame truth_frame, other_frame;
  std::string unit;  ///< of both, unless one's own is given
  bool align = false;
  bool any_scale = false;
  eval::DistanceOptions options;
  std::string report;       ///< organ-by-organ Markdown report
  std::string report_json;  ///< the same as JSON
};

/// A unit ratio between two sizes that a plant and its reconstruction would not differ by.
std::string unit_mismatch(double truth_size, double other_size) {
  if (!(truth_size > 0.0) || !(other_size > 0.0)) return "";
  const double r = other_size / truth_size;
  if (r < 20.0 && r > 1.0 / 20.0) return "";
  const double f = std::max(r, 1.0 / r);
  const char* between = std::abs(std::log10(f) - 3.0) < 0.5 ? ", as between metres and millimetres"
                        : std::abs(std::log10(f) - 2.0) < 0.5 ? ", as between metres and centimetres"
                                                              : "";
  return "the other model is " + core::format_rounded(r, 3) + " times the truth's size" + between;
}

int run_eval(EvalArgs a) {
  if (!a.report.empty()) check_output_folder(a.report);
  if (!a.report_json.empty()) check_output_folder(a.report_json);
  if (a.truth_frame.unit.empty()) a.truth_frame.unit = a.unit;
  if (a.other_frame.unit.empty()) a.other_frame.unit = a.unit;
  const core::TriangleMesh truth = io::read_mesh(a.truth, false, a.truth_frame);
  core::TriangleMesh other = io::read_mesh(a.other, false, a.other_frame);
  if (const std::string why = unit_mismatch(truth.bounds().max_extent(), other.bounds().max_extent()); !why.empty() && !a.any_scale)
    throw InputError("eval: " + why + " as read (" + a.truth + " in " +
                     (a.truth_frame.unit.empty() ? io::default_unit(core::file_extension(a.truth)) : a.truth_frame.unit) + ", " + a.other +
                     " in " + (a.other_frame.unit.empty() ? io::default_unit(core::file_extension(a.other)) : a.other_frame.unit) +
                     "): give each file's unit with --truth-unit and --other-unit (a synthetic scan's PLY is mm), or --any-scale to "
                     "compare them as they are");
  core::Mat4 moved = core::Mat4::Identity();
  if (a.align) {
    const eval::Alignment al = eval::align_rigid(truth, other, {.seed = a.options.seed});
    moved = al.transform;
    other = eval::transformed(other, moved);
    std::fprintf(stderr, "aligned %s onto %s: %d ICP iterations, RMS %s m\n", a.other.c_str(), a.truth.c_str(), al.iterations,
                 core::format_rounded(al.rms, 3).c_str());
  }
  std::cout << eval::distance_report_json(eval::compare_geometry(truth, other, a.options));
  if (!a.report.empty() || !a.report_json.empty()) {
    eval::OrganEvalOptions eo;
    eo.whole_samples = a.options.samples;
    eo.samples = std::max(1000, a.options.samples / 5);
    eo.seed = a.options.seed;
    flower::Plant other_plant = io::read_plant(a.other, a.other_frame);
    if (a.align) {
      const core::Transform t = core::Transform::from_matrix(moved);
      other_plant.rotate(t.rotation);
      for (flower::Organ& o : other_plant.organs)
        if (o.parent < 0) o.local.translation += t.translation;
    }
    const eval::OrganEvaluation e = eval::evaluate_organs(io::read_plant(a.truth, a.truth_frame), other_plant, eo);
    const std::string title = std::filesystem::path(a.other).filename().string() + " against " +
                              std::filesystem::path(a.truth).filename().string();
    if (!a.report.empty()) core::write_file_atomic(a.report, e.to_markdown(title));
    if (!a.report_json.empty()) core::write_file_atomic(a.report_json, e.to_json() + "\n");
  }
  return 0;
}

struct TraitsArgs {
  std::string input;
  io::FileFrame frame;
  std::string output;  ///< .csv or .json; empty: the CSV on standard output
};

int run_traits(const TraitsArgs& a) {
  if (!a.output.empty()) {
    check_output_folder(a.output);
    const std::string ext = core::file_extension(a.output);
    if (ext != "csv" && ext != "json") throw InputError(a.output + ": traits are written as .csv or .json");
  }
  const flower::Plant plant = plant_from(a.input, {}, 1, a.frame);
  const std::vector<eval::OrganTraits> t = eval::organ_traits(plant);
  if (t.empty()) throw InputError(a.input + ": no organ has triangles to measure");
  if (a.output.empty()) {
    std::cout << eval::traits_csv(t);
  } else {
    core::write_file_atomic(a.output, core::file_extension(a.output) == "csv" ? eval::traits_csv(t) : eval::traits_json(t));
    std::cerr << "wrote " << a.output << " (" << t.size() << " organs)\n";
  }
  return 0;
}

}  // namespace

void add_measure_commands(CLI::App& app, Commands& out) {
  auto ev = std::make_shared<EvalArgs>();
  auto* e = app.add_subcommand("eval", "Chamfer and Hausdorff distances between two models or scans (JSON), organ by organ with "
                                       "--report");
  e->add_option("truth", ev->truth, "Reference model or point cloud")->required();
  e->add_option("other", ev->other, "Model or point cloud to measure (a PLY without faces is a point cloud)")->required();
  add_fields(e, ev->options, eval::distance_option_table(), {"samples", "seed"});
  e->add_option("--unit", ev->unit, "Length unit of both inputs, unless --truth-unit or --other-unit says otherwise")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}));
  e->add_option("--truth-unit", ev->truth_frame.unit, "Length unit of the truth (default: its format's)")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}));
  e->add_option("--other-unit", ev->other_frame.unit, "Length unit of the other (default: its format's)")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}));
  e->add_option("--truth-up", ev->truth_frame.up, "Up axis of the truth: y or z")->check(CLI::IsMember({"y", "z"}));
  e->add_option("--other-up", ev->other_frame.up, "Up axis of the other: y or z")->check(CLI::IsMember({"y", "z"}));
  e->add_flag("--align", ev->align, "First bring the other onto the truth by a rigid ICP alignment");
  e->add_flag("--any-scale", ev->any_scale, "Compare models whose sizes differ by over 20 times (refused otherwise: a unit mix-up)");
  e->add_option("--report", ev->report, "Also write an organ-by-organ Markdown report: matched organs, unit-cube Chamfer and "
                                        "Hausdorff, topology against each kind");
  e->add_option("--report-json", ev->report_json, "The organ-by-organ report as JSON");
  out.push_back({e, [ev] { return run_eval(*ev); }});

  auto tr = std::make_shared<TraitsArgs>();
  auto* t = app.add_subcommand("traits", "Organ traits for a table: length, width, depth, area, inclination of every organ (CSV)");
  t->add_option("input", tr->input, "Model or plant (.glb .gltf .obj .ply .stl .3mf .json)")->required();
  add_frame(t, tr->frame, "the input");
  t->add_option("-o,--output", tr->output, "Write .csv or .json (counts by kind too) instead of printing the CSV");
  out.push_back({t, [tr] { return run_traits(*tr); }});
}

}  // namespace anthesis::cli
