#include "commands.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/error.h"
#include "core/file_io.h"
#include "eval/distance.h"
#include "eval/organs.h"
#include "eval/topology.h"
#include "flower/scene.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/params.h"
#include "procedural/presets.h"
#include "render/render.h"
#include "solid/solid.h"
#include "structure/document.h"
#include <nlohmann/json.hpp>

namespace anthesis::cli {

void check_output_folder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw IoError(path + ": folder '" + parent.string() + "' does not exist");
}

flower::Plant read_model(const std::string& path) {
  if (core::file_extension(path) == "json") {
    const std::string text = core::read_text_file(path);
    // A sketch document (strokes and diagrams) builds its plant; other JSON is a plant file.
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_object() && j.contains("components")) return structure::build_plant(structure::sketch_from_json(text, path));
  }
  return io::read_plant(path);
}

void write_model(const flower::Plant& plant, const std::string& path) {
  if (core::file_extension(path) == "png") {
    render::RenderOptions o;
    o.width = 640;
    o.height = 640;
    core::write_png(render::render_plant(plant, o), path);
  } else {
    io::write_plant(plant, path);
  }
}

namespace {

procedural::ParamSet load_params(const ParamArgs& a) {
  procedural::ParamSet p = procedural::preset_params(a.preset);
  if (!a.params_file.empty()) p.merge_json(core::read_text_file(a.params_file), a.params_file);
  for (const std::string& s : a.sets) p.set_assignment(s);
  return p;
}

/// "out/f.glb", 2 -> "out/f_lod2.glb"
std::string lod_path(const std::string& path, int level) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "_lod" + std::to_string(level) + p.extension().string())).string();
}
}  // namespace

flower::Plant plant_from(const std::string& input, const ParamArgs& params, uint64_t seed, const std::string& unit) {
  const double metres = unit == "m" ? 1.0 : unit == "cm" ? 0.01 : unit == "mm" ? 0.001 : unit == "in" ? 0.0254 : 0.0;
  if (metres == 0.0) throw InputError("--unit = '" + unit + "' is not one of m, cm, mm, in");
  if (input.empty()) return procedural::generate_flower(load_params(params), seed);
  flower::Plant p = read_model(input);
  if (metres != 1.0) p.scale_uniformly(metres);
  return p;
}

int run_generate(const GenerateArgs& a) {
  const procedural::ParamSet params = load_params(a.params);
  for (const std::string& out : a.outputs) check_output_folder(out);
  const flower::Plant plant = procedural::generate_flower(params, a.seed);
  int vertices = 0;
  for (const auto& o : plant.organs) vertices += o.mesh.vertex_count();
  for (const std::string& out : a.outputs) {
    io::write_plant(plant, out);
    std::cerr << "wrote " << out << " (" << plant.organs.size() << " organs, " << vertices << " vertices)\n";
    for (int level = 1; level < a.lod; ++level) {
      const flower::Plant coarse = flower::level_of_detail(plant, std::pow(0.5, level));
      io::write_plant(coarse, lod_path(out, level));
      std::cerr << "wrote " << lod_path(out, level) << "\n";
    }
  }
  return 0;
}

int run_bloom(const BloomArgs& a) {
  const procedural::ParamSet params = load_params(a.params);
  check_output_folder(a.output);
  const std::string ext = core::file_extension(a.output);
  if (ext != "glb" && ext != "gltf") throw InputError(a.output + ": the bloom animation is written as glTF (.glb or .gltf)");
  procedural::BloomOptions o;
  o.frames = a.frames;
  o.fps = a.fps;
  const flower::Plant bloom = procedural::generate_bloom(params, a.seed, o);
  io::write_gltf(bloom, a.output);
  const auto& anim = bloom.animations.front();
  std::cerr << "wrote " << a.output << " (" << anim.times.size() << " frames, " << anim.times.back() << " s)\n";
  if (!a.frames_dir.empty()) {
    if (!std::filesystem::is_directory(a.frames_dir)) throw IoError(a.frames_dir + ": folder does not exist");
    const std::vector<double> xs = procedural::bloom_schedule(static_cast<int>(anim.times.size()), params.num("animation.speed_curve"));
    for (size_t f = 0; f < xs.size(); ++f) {
      procedural::FlowerOptions fo;
      fo.open = xs[f];
      char name[32];
      std::snprintf(name, sizeof name, "frame_%03zu.glb", f);
      io::write_gltf(procedural::generate_flower(params, a.seed, fo), (std::filesystem::path(a.frames_dir) / name).string());
    }
    std::cerr << "wrote " << xs.size() << " frame meshes into " << a.frames_dir << "\n";
  }
  return 0;
}

int run_params(const ParamsArgs& a) {
  if (a.values) {
    std::cout << load_params(a.params).to_json();
    return 0;
  }
  if (a.json)
    std::cout << procedural::schema_json();
  else if (a.markdown)
    std::cout << procedural::schema_markdown();
  else
    std::cout << procedural::schema_table();
  return 0;
}

int run_presets(bool json) {
  for (const auto& p : procedural::presets()) {
    if (json)
      std::cout << "{\"name\": \"" << p.name << "\", \"description\": \"" << p.description << "\"}\n";
    else
      std::cout << p.name << std::string(std::max<size_t>(1, 14 - p.name.size()), ' ') << p.description << "\n";
  }
  return 0;
}

int run_garden(const GardenArgs& a) {
  check_output_folder(a.output);
  procedural::GardenOptions o;
  o.count = a.count;
  o.seed = a.seed;
  if (!a.presets.empty()) o.presets = a.presets;
  o.size = a.size;
  o.variants = a.variants;
  const flower::Scene scene = procedural::make_garden(o);
  io::write_scene_gltf(scene, a.output);
  std::cerr << "wrote " << a.output << " (" << a.count << " flowers from " << scene.prototypes.size() - 1 << " distinct ones)\n";
  return 0;
}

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
  core::write_png(render::render_plant(plant, o), a.output);
  std::cerr << "wrote " << a.output << " (" << o.width << " x " << o.height << ")\n";
  return 0;
}

int run_eval(const EvalArgs& a) {
  if (!a.report.empty()) check_output_folder(a.report);
  if (!a.report_json.empty()) check_output_folder(a.report_json);
  const core::TriangleMesh truth = io::read_mesh(a.truth);
  const core::TriangleMesh other = io::read_mesh(a.other);
  eval::DistanceOptions o;
  o.samples = a.samples;
  o.seed = a.seed;
  std::cout << eval::distance_report_json(eval::compare_meshes(truth, other, o));
  if (!a.report.empty() || !a.report_json.empty()) {
    eval::OrganEvalOptions eo;
    eo.whole_samples = a.samples;
    eo.samples = std::max(1000, a.samples / 5);
    eo.seed = a.seed;
    const eval::OrganEvaluation e = eval::evaluate_organs(io::read_plant(a.truth), io::read_plant(a.other), eo);
    const std::string title = std::filesystem::path(a.other).filename().string() + " against " +
                              std::filesystem::path(a.truth).filename().string();
    if (!a.report.empty()) core::write_file_atomic(a.report, e.to_markdown(title));
    if (!a.report_json.empty()) core::write_file_atomic(a.report_json, e.to_json() + "\n");
  }
  return 0;
}

int run_validate(const ValidateArgs& a) {
  const core::TriangleMesh mesh = io::read_mesh(a.input);
  eval::TopologyOptions o;
  o.weld = !a.no_weld;
  const eval::TopologyReport r = eval::analyze_topology(mesh, o);
  std::cout << (a.json ? r.to_json() : r.to_text());
  if (a.solid && !r.is_solid()) {
    const auto problems = r.problems(true);
    std::cerr << "anthesis: " << a.input << " is not a solid: " << problems.front() << "\n";
    return 2;
  }
  return 0;
}

int run_solid(const SolidArgs& a) {
  const std::string ext = std::filesystem::path(a.output).extension().string();
  if (ext != ".stl" && ext != ".3mf" && ext != ".ply")
    throw InputError(a.output + ": a solid is written as .stl, .3mf or .ply, not '" + ext + "'");
  check_output_folder(a.output);
  const flower::Plant plant = plant_from(a.input, a.params, a.seed);
  solid::SolidOptions o;
  o.scale = a.scale;
  o.min_thickness = a.min_thickness;
  o.inflation = a.inflation;
  o.force_volumetric = a.volumetric;
  o.voxel = a.voxel;
  const auto t0 = std::chrono::steady_clock::now();
  const solid::SolidResult r = solid::make_solid(plant, o);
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

}  // namespace anthesis::cli
