#include "commands.h"

#include <filesystem>
#include <iostream>

#include "core/error.h"
#include "core/file_io.h"
#include "eval/distance.h"
#include "eval/topology.h"
#include "io/mesh_io.h"
#include "procedural/assembly.h"

namespace anthesis::cli {

namespace {
void check_output_folder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw IoError(path + ": folder '" + parent.string() + "' does not exist");
}
}  // namespace

int run_generate(const GenerateArgs& a) {
  procedural::FlowerParams p;
  p.petal_count = a.petals;
  const flower::Plant plant = procedural::generate_flower(p, a.seed);
  for (const std::string& out : a.outputs) {
    check_output_folder(out);
    io::write_plant(plant, out);
    std::cerr << "wrote " << out << " (" << plant.organs.size() << " organs)\n";
  }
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
  const flower::Plant plant = io::read_plant(a.input);
  core::write_png(render::render_plant(plant, o), a.output);
  std::cerr << "wrote " << a.output << " (" << o.width << " x " << o.height << ")\n";
  return 0;
}

int run_eval(const EvalArgs& a) {
  const core::TriangleMesh truth = io::read_mesh(a.truth);
  const core::TriangleMesh other = io::read_mesh(a.other);
  eval::DistanceOptions o;
  o.samples = a.samples;
  o.seed = a.seed;
  std::cout << eval::distance_report_json(eval::compare_meshes(truth, other, o));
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

}  // namespace anthesis::cli
