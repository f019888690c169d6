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
#include "eval/distance.h"
#include "flower/scene.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/levels.h"
#include "procedural/params.h"
#include "procedural/presets.h"
#include "procedural/wind.h"

namespace anthesis::cli {

namespace {

struct GenerateArgs {
  ParamArgs params;
  std::vector<std::string> outputs;  ///< one or more of .glb .gltf .obj .ply .stl .json
  uint64_t seed = 1;
  int lod = 1;                       ///< levels of detail (files name_lod1.glb ...)
  std::string up;                    ///< of the .stl .3mf .obj .ply outputs; "" the format's
  bool lod_chain = false;            ///< one glTF with MSFT_lod levels
  bool impostor = false;             ///< an impostor as the chain's last level
  bool wind = false;                 ///< a looping wind animation
  procedural::WindOptions wind_options;
};

/// The game-ready asset: the flower (with wind) and, with a chain, its levels in one glTF.
void write_game_asset(const flower::Plant& plant, const GenerateArgs& a, const std::string& out) {
  const std::string ext = core::file_extension(out);
  if (ext != "glb" && ext != "gltf")
    throw InputError(out + ": --lod-chain, --impostor and --wind are written as glTF (.glb or .gltf)");
  procedural::LevelOptions lo;
  if (!a.lod_chain && !a.impostor) lo.ratios.clear();  // --wind alone: the flower as it is
  lo.impostor = a.impostor;
  lo.coverage.resize(lo.ratios.size() + (lo.impostor ? 1 : 0));
  std::vector<flower::Plant> levels = procedural::level_chain(plant, lo);
  if (a.wind)
    for (flower::Plant& l : levels) procedural::add_wind(l, a.wind_options);
  std::vector<double> coverage = {lo.coverage.begin(), lo.coverage.end()};
  coverage.push_back(0.0);  // the coarsest at any size
  io::write_lod_gltf(levels, coverage, out);
  std::cerr << "wrote " << out << " (";
  const core::TriangleMesh full = plant.merged_mesh();
  eval::DistanceOptions d;
  d.samples = 20000;
  for (size_t l = 0; l < levels.size(); ++l) {
    std::cerr << (l ? ", " : "") << levels[l].name << " " << levels[l].triangle_count() << " triangles";
    // How far a simplified level strays from the full flower (an impostor's cards are flat).
    if (l > 0 && !(a.impostor && l + 1 == levels.size()))
      std::cerr << " (Hausdorff " << core::format_rounded(100.0 * eval::compare_meshes(full, levels[l].merged_mesh(), d).hausdorff_by_diagonal(), 2)
                << "% of the diagonal)";
  }
  if (levels.size() > 1) std::cerr << "; MSFT_lod";
  if (a.wind)
    std::cerr << "; wind loop of " << core::format_rounded(a.wind_options.cycles / a.wind_options.frequency, 3) << " s";
  std::cerr << ")\n";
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
  const int64_t triangles = plant.triangle_count();
  std::vector<flower::Plant> levels;  // made once, written in every format
  for (int level = 1; level < a.lod; ++level) levels.push_back(flower::level_of_detail(plant, std::pow(0.5, level)));
  for (const std::string& out : a.outputs) {
    if (a.lod_chain || a.impostor || a.wind) {
      write_game_asset(plant, a, out);
      continue;
    }
    io::write_plant(plant, out, output_frame(out, a.up));
    std::cerr << "wrote " << out << " (" << plant.organs.size() << " organs, " << vertices << " vertices, " << triangles
              << " triangles)\n";
    for (int level = 1; level < a.lod; ++level) {
      const flower::Plant& coarse = levels[static_cast<size_t>(level - 1)];
      io::write_plant(coarse, lod_path(out, level), output_frame(out, a.up));
      const int64_t t = coarse.triangle_count();
      std::cerr << "wrote " << lod_path(out, level) << " (level " << level << ": " << t << " triangles, "
                << core::format_rounded(100.0 * static_cast<double>(t) / static_cast<double>(std::max<int64_t>(1, triangles)), 3) << "% of the full flower's; asked "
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
  bool levels = false;                    ///< levels of detail per instance at the camera
  int64_t budget_triangles = 0;           ///< > 0: levels coarsened until the garden has at most this many
  int budget_draw_calls = 200;            ///< with levels: groups coarsened until at most this many (0: any)
  std::vector<double> camera;             ///< eye X,Y,Z then target X,Y,Z, metres
  double fov = 50.0;                      ///< degrees, vertical
  int impostor_resolution = 128;
};

/// The garden at its levels of detail, with what it draws at the camera told on stderr.
flower::Scene garden_at_levels(const flower::Scene& scene, const GardenArgs& a) {
  procedural::ViewCamera cam = procedural::default_garden_camera(scene);
  if (!a.camera.empty()) {
    if (a.camera.size() != 6) throw InputError("--camera takes six numbers: the eye X,Y,Z then the target X,Y,Z, in metres");
    cam.eye = core::Vec3(a.camera[0], a.camera[1], a.camera[2]);
    cam.target = core::Vec3(a.camera[3], a.camera[4], a.camera[5]);
  }
  cam.fov = a.fov;
  procedural::LevelOptions lo;
  lo.impostor_options.resolution = a.impostor_resolution;
  procedural::LevelReport r;
  flower::Scene out = procedural::garden_levels(scene, lo, cam, a.budget_triangles, a.budget_draw_calls, &r);
  const char* names[] = {"full", "lod1", "lod2", "impostor"};
  std::cerr << "levels at the camera (eye " << cam.eye.x() << "," << cam.eye.y() << "," << cam.eye.z() << ", looking at " << cam.target.x() << ","
            << cam.target.y() << "," << cam.target.z() << ", " << cam.fov << " degrees): " << r.triangles << " triangles (" << r.triangles_in_view
            << " in view; " << r.full_triangles << " at full detail), " << r.draw_calls << " draw calls instanced; flowers a level:";
  for (size_t l = 0; l < r.instances_per_level.size(); ++l) std::cerr << " " << (l < 4 ? names[l] : "?") << " " << r.instances_per_level[l];
  if (r.coverage_scale > 1.0) std::cerr << " (switching sizes x" << r.coverage_scale << " for the budget)";
  std::cerr << "\n";
  return out;
}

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
  flower::Scene scene = procedural::make_garden(a.options);
  const size_t distinct = scene.prototypes.size() - 1;  // the ground is one too
  if (a.levels || a.budget_triangles > 0 || !a.camera.empty()) scene = garden_at_levels(scene, a);
  io::write_scene_gltf(scene, a.output, !a.plain_nodes);
  std::cerr << "wrote " << a.output << " (" << a.options.count << " flowers from " << distinct << " distinct ones, "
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
  g->add_flag("--lod-chain", gen->lod_chain, "Write one glTF with levels of detail (MSFT_lod): the full flower, about 25% and "
                                             "about 6% of its triangles, each level also a node of its own");
  g->add_flag("--impostor", gen->impostor, "End the level chain with an impostor: three baked cards (albedo with alpha, normal map)");
  g->add_flag("--wind", gen->wind, "Add a looping wind animation: the flower sways about its base, its petals and leaves flutter");
  g->add_option("--wind-sway", gen->wind_options.sway, "With --wind: degrees the flower leans at most")->check(CLI::Range(0.0, 45.0));
  g->add_option("--wind-frequency", gen->wind_options.frequency, "With --wind: sway cycles a second")->check(CLI::Range(0.01, 20.0));
  g->add_option("--wind-flutter", gen->wind_options.flutter, "With --wind: degrees petals and leaves turn at most")->check(CLI::Range(0.0, 45.0));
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
  gd->add_flag("--levels", ga->levels,
               "Levels of detail: each distinct flower as its full mesh, about 25% and 6% of its triangles and an impostor (three "
               "baked cards), each flower at the level its size on screen at --camera calls for");
  gd->add_option("--budget-triangles", ga->budget_triangles,
                 "With levels: coarsen them until the garden holds at most this many triangles (implies --levels)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  gd->add_option("--budget-draw-calls", ga->budget_draw_calls,
                 "With levels: move a flower's least-used levels coarser until the garden draws in at most this many calls "
                 "(instanced; 0: no limit)")
      ->check(CLI::Range(0, 1000000));
  gd->add_option("--camera", ga->camera, "With levels: the camera's eye X,Y,Z and target X,Y,Z in metres (default: 1.7 m high "
                                         "beyond the garden's +Z edge, looking at its centre; implies --levels)")
      ->delimiter(',');
  gd->add_option("--fov", ga->fov, "With levels: the camera's vertical field of view, degrees")->check(CLI::Range(1.0, 170.0));
  gd->add_option("--impostor-resolution", ga->impostor_resolution, "With levels: texels along an impostor card's longer side")
      ->check(CLI::Range(16, 2048));
  out.push_back({gd, [ga] { return run_garden(*ga); }});
}

}  // namespace anthesis::cli
