// render, eval, validate, solid: previews, measures and printable solids of any model.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/topology.h"
#include "eval/distance.h"
#include "eval/organs.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "render/render.h"
#include "solid/solid.h"

namespace anthesis::cli {

namespace {

struct RenderArgs {
  std::string input;
  std::string output;
  render::RenderOptions options;
  std::string projection = "perspective";
  std::string background = "#f5f5f0";
};

int run_render(const RenderArgs& a) {
  if (core::file_extension(a.output) != "png") throw InputError(a.output + ": the preview is written as PNG (.png)");
  check_output_folder(a.output);
  render::RenderOptions o = a.options;
  if (a.projection == "perspective")
    o.projection = render::Projection::Perspective;
  else if (a.projection == "orthographic")
    o.projection = render::Projection::Orthographic;
  else
    throw InputError("--projection = " + a.projection + " is not perspective or orthographic");
  o.background = render::parse_color(a.background);
  const flower::Plant plant = read_model(a.input);
  ProgressBar bar("render");
  o.progress = bar.callback();
  core::write_png(render::render_plant(plant, o), a.output);
  std::cerr << "wrote " << a.output << " (" << o.width << " x " << o.height << ")\n";
  return 0;
}

struct EvalArgs {
  std::string truth;
  std::string other;
  eval::DistanceOptions options;
  std::string report;       ///< organ-by-organ Markdown report
  std::string report_json;  ///< the same as JSON
};

int run_eval(const EvalArgs& a) {
  if (!a.report.empty()) check_output_folder(a.report);
  if (!a.report_json.empty()) check_output_folder(a.report_json);
  const core::TriangleMesh truth = io::read_mesh(a.truth);
  const core::TriangleMesh other = io::read_mesh(a.other);
  std::cout << eval::distance_report_json(eval::compare_meshes(truth, other, a.options));
  if (!a.report.empty() || !a.report_json.empty()) {
    eval::OrganEvalOptions eo;
    eo.whole_samples = a.options.samples;
    eo.samples = std::max(1000, a.options.samples / 5);
    eo.seed = a.options.seed;
    const eval::OrganEvaluation e = eval::evaluate_organs(io::read_plant(a.truth), io::read_plant(a.other), eo);
    const std::string title = std::filesystem::path(a.other).filename().string() + " against " +
                              std::filesystem::path(a.truth).filename().string();
    if (!a.report.empty()) core::write_file_atomic(a.report, e.to_markdown(title));
    if (!a.report_json.empty()) core::write_file_atomic(a.report_json, e.to_json() + "\n");
  }
  return 0;
}

struct ValidateArgs {
  std::string input;
  bool solid = false;
  bool json = false;
  bool no_weld = false;
};

int run_validate(const ValidateArgs& a) {
  const core::TriangleMesh mesh = io::read_mesh(a.input);
  core::TopologyOptions o;
  o.weld = !a.no_weld;
  const core::TopologyReport r = core::analyze_topology(mesh, o);
  std::cout << (a.json ? r.to_json() : r.to_text());
  if (a.solid && !r.is_solid()) {
    const auto problems = r.problems(true);
    std::cerr << "anthesis: " << a.input << " is not a solid: " << problems.front() << "\n";
    return 2;
  }
  return 0;
}

struct SolidArgs {
  PlantSource source;
  std::string output;
  solid::SolidOptions options;
};

int run_solid(SolidArgs a) {
  const std::string ext = std::filesystem::path(a.output).extension().string();
  if (ext != ".stl" && ext != ".3mf" && ext != ".ply")
    throw InputError(a.output + ": a solid is written as .stl, .3mf or .ply, not '" + ext + "'");
  check_output_folder(a.output);
  const flower::Plant plant = plant_from(a.source);
  const auto t0 = std::chrono::steady_clock::now();
  ProgressBar bar("solid");
  a.options.progress = bar.callback();
  const solid::SolidResult r = solid::make_solid(plant, a.options);
  if (!r.ok()) throw FormatError("solid: " + r.failure);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (ext == ".3mf")
    io::write_3mf(r.mesh, a.output, plant.name.empty() ? "flower" : plant.name);
  else if (ext == ".stl")
    io::write_stl(r.mesh, a.output);
  else
    io::write_ply(r.mesh, a.output);
  const core::Vec3 size = r.mesh.bounds().extent();
  std::printf("wrote %s: one solid of %d triangles, %.1f x %.1f x %.1f mm, %.2f cm^3 (%s union of %d parts, %d struts, %.2f s)\n",
              a.output.c_str(), r.mesh.triangle_count(), size.x(), size.y(), size.z(), r.mesh.volume() / 1000.0, r.method.c_str(),
              r.parts, r.connectors, s);
  if (r.repaired > 0) std::printf("  %d parts were not clean (degenerate or self-crossing) and were repaired or remeshed\n", r.repaired);
  if (!r.fallback_reason.empty() && r.method == "volumetric") std::printf("  volumetric because %s\n", r.fallback_reason.c_str());
  return 0;
}

}  // namespace

void add_model_commands(CLI::App& app, Commands& out) {
  auto ren = std::make_shared<RenderArgs>();
  auto* r = app.add_subcommand("render", "Ray-trace a PNG preview of a model");
  r->add_option("input", ren->input, "Model (.glb .gltf .obj .ply .stl .json)")->required();
  r->add_option("-o,--output", ren->output, "Output PNG")->required();
  add_fields(r, ren->options, render::render_option_table(), {"width", "height", "azimuth", "elevation"});
  r->add_option("--projection", ren->projection, "perspective or orthographic")->check(CLI::IsMember({"perspective", "orthographic"}));
  add_fields(r, ren->options, render::render_option_table(), {"fov"});
  r->add_option("--background", ren->background, "#rrggbb, #rrggbbaa, or none for transparent");
  add_fields(r, ren->options, render::render_option_table(), {"antialias", "ao_samples", "seed", "frame_flowers"});
  out.push_back({r, [ren] { return run_render(*ren); }});

  auto ev = std::make_shared<EvalArgs>();
  auto* e = app.add_subcommand("eval", "Chamfer and Hausdorff distances between two models (JSON), organ by organ with --report");
  e->add_option("truth", ev->truth, "Reference model")->required();
  e->add_option("other", ev->other, "Model to measure")->required();
  add_fields(e, ev->options, eval::distance_option_table(), {"samples", "seed"});
  e->add_option("--report", ev->report, "Also write an organ-by-organ Markdown report: matched organs, unit-cube Chamfer and "
                                        "Hausdorff, topology against each kind");
  e->add_option("--report-json", ev->report_json, "The organ-by-organ report as JSON");
  out.push_back({e, [ev] { return run_eval(*ev); }});

  auto val = std::make_shared<ValidateArgs>();
  auto* v = app.add_subcommand("validate", "Topology report: closed, manifold, oriented, self-intersections");
  v->add_option("input", val->input, "Mesh or model file")->required();
  v->add_flag("--solid", val->solid, "Exit with status 2 unless the mesh is a printable solid");
  v->add_flag("--json", val->json, "Print the report as JSON");
  v->add_flag("--no-weld", val->no_weld, "Do not merge vertices at identical positions first");
  out.push_back({v, [val] { return run_validate(*val); }});

  auto so = std::make_shared<SolidArgs>();
  auto* sd = app.add_subcommand("solid", "Merge a flower into one watertight solid for 3D printing (.stl, .3mf in mm, .ply)");
  sd->add_option("input", so->source.input, "Model or plant (.glb .gltf .obj .ply .stl .json); without it, a flower from --preset/--params");
  add_params(sd, so->source.params);
  sd->add_option("--seed", so->source.seed, "Random seed of a generated flower");
  sd->add_option("-o,--output", so->output, "Output .stl, .3mf or .ply")->required();
  add_fields(sd, so->options, solid::solid_option_table(), {"scale", "min_thickness", "inflation", "volumetric", "voxel"});
  out.push_back({sd, [so] { return run_solid(*so); }});
}

}  // namespace anthesis::cli
