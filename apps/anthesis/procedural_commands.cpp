// generate, bloom, params, presets, garden: flowers from parameters (paper 004).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli.h"
#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "flower/scene.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/params.h"
#include "procedural/presets.h"

namespace anthesis::cli {

namespace {

struct GenerateArgs {
  ParamArgs params;
  std::vector<std::string> outputs;  ///< one or more of .glb .gltf .obj .ply .stl .json
  uint64_t seed = 1;
  int lod = 1;                       ///< levels of detail (files name_lod1.glb ...)
  std::string up;                    ///< of the .stl .3mf .obj .ply outputs; "" the format's
};

int triangles_of(const flower::Plant& p) {
  int n = 0;
  for (const auto& o : p.organs) n += o.mesh.triangle_count();
  return n;
}

/// The frame an output is written in: glTF and plant JSON have their own; --up is for the rest.
io::FileFrame output_frame(const std::string& path, const std::string& up) {
  const std::string ext = core::file_extension(path);
  if (ext == "glb" || ext == "gltf" || ext == "json") return {};
  return {"", up};
}

/// "out/f.glb", 2 -> "out/f_lod2.glb"
std::string lod_path(const std::string& path, int level) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "_lod" + std::to_string(level) + p.extension().string())).string();
}

int run_generate(const GenerateArgs& a) {
  const procedural::ParamSet params = load_params(a.params);
  for (const std::string& out : a.outputs) check_output_folder(out);
  const flower::Plant plant = procedural::generate_flower(params, a.seed);
  int vertices = 0;
  for (const auto& o : plant.organs) vertices += o.mesh.vertex_count();
  const int triangles = triangles_of(plant);
  std::vector<flower::Plant> levels;  // made once, written in every format
  for (int level = 1; level < a.lod; ++level) levels.push_back(flower::level_of_detail(plant, std::pow(0.5, level)));
  for (const std::string& out : a.outputs) {
    io::write_plant(plant, out, output_frame(out, a.up));
    std::cerr << "wrote " << out << " (" << plant.organs.size() << " organs, " << vertices << " vertices, " << triangles
              << " triangles)\n";
    for (int level = 1; level < a.lod; ++level) {
      const flower::Plant& coarse = levels[static_cast<size_t>(level - 1)];
      io::write_plant(coarse, lod_path(out, level), output_frame(out, a.up));
      const int t = triangles_of(coarse);
      std::cerr << "wrote " << lod_path(out, level) << " (level " << level << ": " << t << " triangles, "
                << core::format_rounded(100.0 * t / std::max(1, triangles), 3) << "% of the full flower's; asked "
                << core::format_rounded(100.0 * std::pow(0.5, level), 3) << "%)\n";
    }
  }
  return 0;
}

struct BloomArgs {
  ParamArgs params;
  std::string output;
  uint64_t seed = 1;
  procedural::BloomOptions options;
  std::string frames_dir;  ///< also write one GLB a frame into this folder
};

int run_bloom(const BloomArgs& a) {
  const procedural::ParamSet params = load_params(a.params);
  check_output_folder(a.output);
  const std::string ext = core::file_extension(a.output);
  if (ext != "glb" && ext != "gltf") throw InputError(a.output + ": the bloom animation is written as glTF (.glb or .gltf)");
  // Every output's folder is checked before anything is written.
  if (!a.frames_dir.empty() && !std::filesystem::is_directory(a.frames_dir))
    throw IoError(a.frames_dir + ": folder does not exist (--frame-meshes writes one GLB a frame into it)");
  const flower::Plant bloom = procedural::generate_bloom(params, a.seed, a.options);
  io::write_gltf(bloom, a.output);
  const auto& anim = bloom.animations.front();
  std::cerr << "wrote " << a.output << " (" << anim.times.size() << " frames, " << anim.times.back() << " s)\n";
  if (!a.frames_dir.empty()) {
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

struct ParamsArgs {
  std::vector<std::string> groups;  ///< filters: petal, leaves, ...
  bool json = false;
  bool markdown = false;
  ParamArgs params;  ///< with a preset or sets: print the resulting values as JSON
  bool values = false;
};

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
    std::cout << procedural::schema_table(a.groups);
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

struct GardenArgs {
  procedural::GardenOptions options;
  std::vector<std::string> presets;
  std::vector<std::string> params_files;  ///< one species each
  std::vector<std::string> sets;          ///< applied to every species
  std::vector<double> mix;                ///< weights, presets then parameter files
  std::string output;
  bool plain_nodes = false;               ///< a node an instance instead of EXT_mesh_gpu_instancing
};

int run_garden(GardenArgs a) {
  check_output_folder(a.output);
  if (!a.presets.empty()) a.options.presets = a.presets;
  // One's own flowers: each preset and each parameter file is a species; --set changes them all.
  if (!a.params_files.empty() || !a.sets.empty() || !a.mix.empty()) {
    std::vector<std::string> names = a.presets.empty() && !a.params_files.empty() ? std::vector<std::string>{} : a.options.presets;
    for (const std::string& name : names) a.options.species.push_back({name, load_params({name, "", a.sets}), 1.0});
    for (const std::string& file : a.params_files)
      a.options.species.push_back({std::filesystem::path(file).stem().string(), load_params({"default", file, a.sets}), 1.0});
    if (!a.mix.empty() && a.mix.size() != a.options.species.size())
      throw InputError("--mix gives " + std::to_string(a.mix.size()) + " weights for " + std::to_string(a.options.species.size()) +
                       " species (the presets, then the parameter files, in order)");
    for (size_t i = 0; i < a.mix.size(); ++i) a.options.species[i].weight = a.mix[i];
  }
  const flower::Scene scene = procedural::make_garden(a.options);
  io::write_scene_gltf(scene, a.output, !a.plain_nodes);
  std::cerr << "wrote " << a.output << " (" << a.options.count << " flowers from " << scene.prototypes.size() - 1 << " distinct ones, "
            << (a.plain_nodes ? "a node each" : "instanced with EXT_mesh_gpu_instancing") << ")\n";
  return 0;
}

}  // namespace

void add_procedural_commands(CLI::App& app, Commands& out) {
  auto gen = std::make_shared<GenerateArgs>();
  auto* g = app.add_subcommand("generate", "Make a flower from parameters and write it (.glb .gltf .obj .ply .stl .3mf .json)");
  add_params(g, gen->params);
  g->add_option("-o,--output", gen->outputs, "Output file; give several to write several formats")->required();
  g->add_option("--seed", gen->seed, "Random seed (same seed, same flower)");
  g->add_option("--lod", gen->lod, "Levels of detail to write, the full flower counted: 3 adds name_lod1 (about half the "
                                   "triangles) and name_lod2 (about a quarter)")->check(CLI::Range(1, 8));
  g->add_option("--up", gen->up, "Up axis of the .stl .3mf .obj .ply outputs: y or z (default z for .stl and .3mf, y for the "
                                 "rest; glTF is always +Y up)")->check(CLI::IsMember({"y", "z"}));
  out.push_back({g, [gen] { return run_generate(*gen); }});

  auto bl = std::make_shared<BloomArgs>();
  auto* b = app.add_subcommand("bloom", "Make a flower's blooming animation (glTF morph targets and node rotations)");
  add_params(b, bl->params);
  b->add_option("-o,--output", bl->output, "Output .glb or .gltf")->required();
  b->add_option("--seed", bl->seed, "Random seed");
  b->add_option("--frames", bl->options.frames, "Keyframes (default animation.frame_num)")->check(CLI::Range(2, 10000));
  b->add_option("--fps", bl->options.fps, "Frames a second (default animation.fps)")->check(CLI::Range(1, 1000));
  b->add_option("--frame-meshes", bl->frames_dir, "Also write one GLB a frame into this folder");
  out.push_back({b, [bl] { return run_bloom(*bl); }});

  auto pa = std::make_shared<ParamsArgs>();
  auto* pr = app.add_subcommand("params", "List every parameter with type, range, default and meaning, by group");
  pr->add_option("groups", pa->groups, "Only these groups: petal (its shape, arrangement and colours), leaf, stamen, ...");
  pr->add_flag("--json", pa->json, "As JSON");
  pr->add_flag("--markdown", pa->markdown, "As a Markdown table");
  pr->add_flag("--values", pa->values, "Print the values a preset and --set give, as parameter JSON");
  add_params(pr, pa->params);
  out.push_back({pr, [pa] { return run_params(*pa); }});

  auto presets_json = std::make_shared<bool>(false);
  auto* ps = app.add_subcommand("presets", "List the presets");
  ps->add_flag("--json", *presets_json, "One JSON object a line");
  out.push_back({ps, [presets_json] { return run_presets(*presets_json); }});

  auto ga = std::make_shared<GardenArgs>();
  auto* gd = app.add_subcommand("garden", "Lay out many varied flowers in blossom clusters on a ground patch, as one GLB");
  add_fields(gd, ga->options, procedural::garden_option_table(), {"count", "seed", "size", "variants"});
  gd->add_option("--presets", ga->presets, "Presets to draw from (comma-separated); with --params, these and the files")->delimiter(',');
  gd->add_option("--params", ga->params_files, "Parameter JSON of a species of one's own (on the default preset); repeatable")
      ->check(CLI::ExistingFile);
  gd->add_option("--set", ga->sets, "Set one parameter of every species, name=value; repeatable");
  gd->add_option("--mix", ga->mix, "Share of each species, comma-separated weights: the presets, then the parameter files")
      ->delimiter(',');
  gd->add_option("-o,--output", ga->output, "Output .glb or .gltf")->required();
  gd->add_flag("--plain-nodes", ga->plain_nodes,
               "A node for each flower instead of one instanced node a distinct flower (EXT_mesh_gpu_instancing), for viewers without the extension");
  out.push_back({gd, [ga] { return run_garden(*ga); }});
}

}  // namespace anthesis::cli
