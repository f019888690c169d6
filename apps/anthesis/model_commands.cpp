// render, validate, solid: previews, print checks and printable solids of any model.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/topology.h"
#include "core/wall_thickness.h"
#include "flower/animation.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "render/render.h"
#include "solid/labels.h"
#include "solid/solid.h"

namespace anthesis::cli {

namespace {

struct RenderArgs {
  std::string input;
  io::FileFrame frame;
  std::string output;
  render::RenderOptions options;
  std::string projection = "perspective";
  std::string background = "auto";
  std::vector<double> target;  ///< X,Y,Z metres
  double time = -1.0;          ///< seconds into the animation; < 0: the rest pose
  int frame_index = -1;        ///< key of the animation; < 0: by time
  int turntable = 0;           ///< frames round the plant; 0: one image
};

/// "out/f.png", 3 -> "out/f_003.png"
std::string numbered(const std::string& path, int k) {
  const std::filesystem::path p(path);
  char n[16];
  std::snprintf(n, sizeof n, "_%03d", k);
  return (p.parent_path() / (p.stem().string() + n + p.extension().string())).string();
}

int run_render(const RenderArgs& a) {
  if (core::file_extension(a.output) != "png") throw InputError(a.output + ": the preview is written as PNG (.png)");
  check_output_folder(a.output);
  if (a.time >= 0.0 && a.frame_index >= 0) throw InputError("--time and --frame both choose the moment: give one");
  if (!a.target.empty() && a.target.size() != 3) throw InputError("--target takes X,Y,Z in metres");
  if (a.turntable < 0 || a.turntable > 3600) throw InputError("--turntable = " + std::to_string(a.turntable) + " is outside [0, 3600]");
  render::RenderOptions o = a.options;
  if (a.projection == "perspective")
    o.projection = render::Projection::Perspective;
  else if (a.projection == "orthographic")
    o.projection = render::Projection::Orthographic;
  else
    throw InputError("--projection = " + a.projection + " is not perspective or orthographic");
  if (!a.target.empty()) {
    o.has_target = true;
    o.target = core::Vec3(a.target[0], a.target[1], a.target[2]);
  }
  flower::Plant plant = read_model_in(a.input, a.frame);
  // A moment of the animation: by time, or by key.
  if (a.time >= 0.0 || a.frame_index >= 0) {
    if (plant.animations.empty()) throw InputError(a.input + " has no animation: --time and --frame show a moment of one (bloom writes one)");
    const flower::Animation& anim = plant.animations.front();
    if (a.frame_index >= static_cast<int>(anim.times.size()))
      throw InputError("--frame " + std::to_string(a.frame_index) + ": the animation has " + std::to_string(anim.times.size()) + " keys");
    const double t = a.frame_index >= 0 ? anim.times[static_cast<size_t>(a.frame_index)] : a.time;
    plant = flower::posed_at(plant, t);
  }
  o.background = a.background == "auto" ? render::contrasting_background(plant) : render::parse_color(a.background);
  ProgressBar bar("render");
  o.progress = bar.callback();
  if (a.turntable == 0) {
    core::write_png(render::render_plant(plant, o), a.output);
    std::cerr << "wrote " << a.output << " (" << o.width << " x " << o.height << ")\n";
    return 0;
  }
  for (int k = 0; k < a.turntable; ++k) {
    render::RenderOptions ok = o;
    ok.azimuth = o.azimuth + 360.0 * k / a.turntable;
    core::write_png(render::render_plant(plant, ok), numbered(a.output, k));
  }
  std::cerr << "wrote " << a.turntable << " frames " << numbered(a.output, 0) << " to " << numbered(a.output, a.turntable - 1) << " ("
            << o.width << " x " << o.height << ", " << core::format_rounded(360.0 / a.turntable, 3) << " degrees apart)\n";
  return 0;
}

struct ValidateArgs {
  std::string input;
  io::FileFrame frame;
  bool solid = false;
  bool json = false;
  bool no_weld = false;
  double nozzle = 0.4;  ///< mm: walls under it warn
};

/// The print's size and walls: the bounding box in mm and, for a closed mesh, the thinnest
/// wall found and the share of the surface under the nozzle.
struct PrintCheck {
  core::Vec3 size_mm = core::Vec3::Zero();
  bool measured = false;
  double thinnest_mm = 0.0, wall_p01_mm = 0.0, under_nozzle = 0.0;
};

PrintCheck print_check(const core::TriangleMesh& mesh_m, const core::TopologyReport& r, double nozzle, io::ResolvedFrame frame) {
  PrintCheck c;
  frame.metres_per_unit = 0.001;  // the file's axes, in mm
  c.size_mm = io::to_file_frame(mesh_m, frame, false).bounds().extent();
  if (!r.closed()) return c;
  core::TriangleMesh mm = mesh_m;
  for (core::Vec3& p : mm.positions) p *= 1000.0;
  const core::WallThickness w = core::wall_thickness(mm);
  if (w.empty()) return c;
  c.measured = true;
  c.thinnest_mm = w.thinnest();
  c.wall_p01_mm = w.quantile(0.01);
  c.under_nozzle = w.fraction_below(nozzle);
  return c;
}

int run_validate(const ValidateArgs& a) {
  if (!(a.nozzle > 0.0)) throw InputError("--nozzle = " + std::to_string(a.nozzle) + " must be positive");
  const core::TriangleMesh mesh = io::read_mesh(a.input, true, a.frame);
  core::TopologyOptions o;
  o.weld = !a.no_weld;
  const core::TopologyReport r = core::analyze_topology(mesh, o);
  const PrintCheck pc = print_check(mesh, r, a.nozzle, io::frame_of(a.input, a.frame));
  if (a.json) {
    nlohmann::json j = nlohmann::json::parse(r.to_json());
    j["size_mm"] = {pc.size_mm.x(), pc.size_mm.y(), pc.size_mm.z()};
    if (pc.measured) {
      j["thinnest_wall_mm"] = pc.thinnest_mm;
      j["wall_1st_percentile_mm"] = pc.wall_p01_mm;
      j["surface_under_nozzle"] = pc.under_nozzle;
    }
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << r.to_text();
    std::printf("size %.1f x %.1f x %.1f mm (x, y, z of the file's frame)\n", pc.size_mm.x(), pc.size_mm.y(), pc.size_mm.z());
    if (pc.measured)
      std::printf("walls: 1%% of the surface under %.2f mm, thinnest %.2f mm, %.2f%% under the %.2f mm nozzle\n", pc.wall_p01_mm,
                  pc.thinnest_mm, 100.0 * pc.under_nozzle, a.nozzle);
  }
  if (pc.measured && pc.under_nozzle > 0.01)
    std::fprintf(stderr, "anthesis: warning: %.1f%% of the surface is on walls thinner than a %.2f mm nozzle (thinnest %.2f mm): "
                 "they may not print; make the solid with a larger --min-thickness or --scale\n",
                 100.0 * pc.under_nozzle, a.nozzle, pc.thinnest_mm);
  if (a.solid && !r.is_solid()) {
    const auto problems = r.problems(true);
    std::cerr << "anthesis: " << a.input << " is not a solid: " << problems.front() << "\n";
    return 2;
  }
  return 0;
}

/// A common printer's build volume, mm: a solid beyond it gets a warning.
constexpr double kBed[3] = {250.0, 210.0, 210.0};

struct SolidArgs {
  PlantSource source;
  std::vector<std::string> outputs;  ///< one solid, written to each (.stl, .3mf, .ply)
  solid::SolidOptions options;
  std::string up = "z";
  std::vector<double> fit;  ///< X, Y, Z mm
  double height = 0.0;      ///< mm along the up axis
};

/// The plant's extent in the print frame at scale 1, mm.
core::Vec3 print_extent(const flower::Plant& plant, io::Up up) {
  core::TriangleMesh m = plant.merged_mesh();
  for (core::Vec3& p : m.positions) p *= 1000.0;
  return io::mm_to_print_frame(m, up).bounds().extent();
}

/// The mesh scaled by `f` about its lowest centre, so it stays on the bed.
void rescale_on_bed(core::TriangleMesh& m, double f) {
  const core::Bounds b = m.bounds();
  const core::Vec3 anchor(b.center().x(), b.center().y(), b.min.z());
  for (core::Vec3& p : m.positions) p = anchor + f * (p - anchor);
}

int run_solid(SolidArgs a) {
  for (const std::string& output : a.outputs) {
    const std::string ext = std::filesystem::path(output).extension().string();
    if (ext != ".stl" && ext != ".3mf" && ext != ".ply")
      throw InputError(output + ": a solid is written as .stl, .3mf or .ply, not '" + ext + "'");
    check_output_folder(output);
  }
  if (!a.fit.empty() && a.fit.size() != 3) throw InputError("--fit takes X,Y,Z in mm, got " + std::to_string(a.fit.size()) + " numbers");
  for (const double v : a.fit)
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError("--fit: every size must be a positive number of mm");
  if (a.height < 0.0 || !std::isfinite(a.height)) throw InputError("--height must be a positive number of mm");
  if (!a.fit.empty() && a.height > 0.0) throw InputError("--fit and --height both set the scale: give one");
  const bool fitted = !a.fit.empty() || a.height > 0.0;
  if (fitted && a.options.scale != 1.0) throw InputError("--scale and --fit/--height both set the scale: give one");
  const io::Up up = io::parse_up(a.up);
  const flower::Plant plant = plant_from(a.source);
  // The box to fit, in the print frame: --fit's, or --height along the up axis.
  core::Vec3 box = core::Vec3::Constant(std::numeric_limits<double>::infinity());
  if (!a.fit.empty()) box = core::Vec3(a.fit[0], a.fit[1], a.fit[2]);
  if (a.height > 0.0) box[up == io::Up::Z ? 2 : 1] = a.height;
  if (fitted) {
    const core::Vec3 e = print_extent(plant, up);
    double s = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(box[k]) && e[k] > 0.0) s = std::min(s, box[k] / e[k]);
    if (!std::isfinite(s)) throw InputError("solid: the plant has no extent to fit");
    a.options.scale = s;
  }
  const auto t0 = std::chrono::steady_clock::now();
  ProgressBar bar("solid");
  a.options.progress = bar.callback();
  const solid::SolidResult r = solid::make_solid(plant, a.options);
  if (!r.ok()) throw FormatError("solid: " + r.failure);
  core::TriangleMesh out = io::mm_to_print_frame(r.mesh, up);
  // Walls add to the plant's extent: the solid is brought within the box exactly.
  // (--height to exactly its height, --fit to the largest within the box).
  double shrink = 1.0;
  if (fitted) {
    const core::Vec3 size = out.bounds().extent();
    const int h = up == io::Up::Z ? 2 : 1;
    if (a.height > 0.0) {
      shrink = a.height / size[h];
    } else {
      for (int k = 0; k < 3; ++k)
        if (size[k] > 0.0) shrink = std::min(shrink, box[k] / size[k]);
    }
    if (shrink != 1.0) rescale_on_bed(out, shrink);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string written;
  for (const std::string& output : a.outputs) {
    const std::string ext = std::filesystem::path(output).extension().string();
    if (ext == ".3mf") {
      const std::vector<int> organ = solid::triangle_organs(plant, r.mesh, a.options.scale);
      io::write_3mf(out, output, plant.name.empty() ? "flower" : plant.name, io::organ_materials(plant, organ));
    } else if (ext == ".stl") {
      io::write_stl(out, output);
    } else {
      io::write_ply(out, output);
    }
    written += (written.empty() ? "" : ", ") + output;
  }
  const core::Vec3 size = out.bounds().extent();
  std::printf("wrote %s: one solid of %d triangles, %.1f x %.1f x %.1f mm, %.2f cm^3 (%s union of %d parts, %d struts, %.2f s)\n",
              written.c_str(), out.triangle_count(), size.x(), size.y(), size.z(), out.volume() / 1000.0, r.method.c_str(),
              r.parts, r.connectors, s);
  if (fitted)
    std::printf("  scale %.4g of life size%s\n", a.options.scale * shrink,
                shrink < 0.999 || shrink > 1.001 ? (", walls scaled by " + core::format_rounded(shrink, 3) + " to fit").c_str() : "");
  if (r.repaired > 0) std::printf("  %d parts were not clean (degenerate or self-crossing) and were repaired or remeshed\n", r.repaired);
  if (!r.fallback_reason.empty() && r.method == "volumetric") std::printf("  volumetric because %s\n", r.fallback_reason.c_str());
  if (r.unsimplified_triangles > 0)
    std::printf("  simplified from %d triangles: every vertex within %s mm of the level set's surface (--simplify-tolerance)\n",
                r.unsimplified_triangles, core::format_rounded(r.simplified_within, 3).c_str());
  // Does it fit a common printer, standing as written (or turned a quarter about the up axis)?
  const int h = up == io::Up::Z ? 2 : 1, w = 0, d = up == io::Up::Z ? 1 : 2;
  const bool fits = size[h] <= kBed[2] && ((size[w] <= kBed[0] && size[d] <= kBed[1]) || (size[d] <= kBed[0] && size[w] <= kBed[1]));
  if (!fits)
    std::fprintf(stderr, "anthesis: warning: the solid is larger than a %.0f x %.0f x %.0f mm printer; pass --fit X,Y,Z (your "
                 "printer's build volume) or --height H\n", kBed[0], kBed[1], kBed[2]);
  return 0;
}

}  // namespace

void add_model_commands(CLI::App& app, Commands& out) {
  auto ren = std::make_shared<RenderArgs>();
  auto* r = app.add_subcommand("render", "Ray-trace a PNG preview of a model");
  r->add_option("input", ren->input, "Model (.glb .gltf .obj .ply .stl .3mf .json)")->required();
  r->add_option("-o,--output", ren->output, "Output PNG")->required();
  add_frame(r, ren->frame, "the input");
  add_fields(r, ren->options, render::render_option_table(), {"width", "height", "azimuth", "elevation"});
  r->add_option("--projection", ren->projection, "perspective or orthographic")->check(CLI::IsMember({"perspective", "orthographic"}));
  add_fields(r, ren->options, render::render_option_table(), {"fov"});
  r->add_option("--background", ren->background, "#rrggbb, #rrggbbaa, none for transparent, or auto (light, or slate behind a "
                                                 "light plant)");
  add_fields(r, ren->options, render::render_option_table(), {"antialias", "ao_samples", "seed", "frame_flowers", "zoom"});
  r->add_option("--target", ren->target, "Look at this point, X,Y,Z metres (default: the framed plant's centre)")->delimiter(',');
  r->add_option("--time", ren->time, "Show the animation (a bloom) at this many seconds");
  r->add_option("--frame", ren->frame_index, "Show the animation at this key (0 is the first)");
  r->add_option("--turntable", ren->turntable, "Write this many frames round the plant (out_000.png ...), azimuth stepping from "
                                               "--azimuth");
  out.push_back({r, [ren] { return run_render(*ren); }});

  auto val = std::make_shared<ValidateArgs>();
  auto* v = app.add_subcommand("validate", "Topology and print report: closed, manifold, oriented, self-intersections, size in mm, "
                                           "thinnest wall");
  v->add_option("input", val->input, "Mesh or model file")->required();
  add_frame(v, val->frame, "the input");
  v->add_option("--nozzle", val->nozzle, "Warn when more than 1% of the surface is on walls thinner than this, mm");
  v->add_flag("--solid", val->solid, "Exit with status 2 unless the mesh is a printable solid");
  v->add_flag("--json", val->json, "Print the report as JSON");
  v->add_flag("--no-weld", val->no_weld, "Do not merge vertices at identical positions first");
  out.push_back({v, [val] { return run_validate(*val); }});

  auto so = std::make_shared<SolidArgs>();
  auto* sd = app.add_subcommand("solid", "Merge a flower into one watertight solid for 3D printing (.stl, .3mf in mm, .ply)");
  sd->add_option("input", so->source.input, "Model or plant (.glb .gltf .obj .ply .stl .3mf .json); without it, a flower from "
                                            "--preset/--params");
  add_params(sd, so->source.params);
  sd->add_option("--seed", so->source.seed, "Random seed of a generated flower");
  sd->add_option("-o,--output", so->outputs, "Output .stl, .3mf or .ply; give several to write the one solid in several formats")->required();
  add_fields(sd, so->options, solid::solid_option_table(), {"scale", "min_thickness", "inflation", "volumetric", "voxel", "simplify_tolerance"});
  sd->add_option("--up", so->up, "Up axis of the output: z (printers' convention) or y")->check(CLI::IsMember({"y", "z"}));
  sd->add_option("--fit", so->fit, "Scale the solid to fit a build volume X,Y,Z mm (the largest that fits)")->delimiter(',');
  sd->add_option("--height", so->height, "Scale the solid to this height along the up axis, mm");
  add_frame(sd, so->source.frame, "the input model", "--input-up");
  out.push_back({sd, [so] { return run_solid(*so); }});
}

}  // namespace anthesis::cli
