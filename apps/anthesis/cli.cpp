#include "cli.h"

namespace anthesis::cli {

std::string flag_name(std::string_view field) {
  std::string s = "--";
  for (const char c : field) s += c == '_' ? '-' : c;
  return s;
}

void add_params(CLI::App* c, ParamArgs& p) {
  c->add_option("--preset", p.preset, "Start from a preset (anthesis presets lists them)");
  c->add_option("--params", p.params_file, "JSON file of parameters (flat or nested by component)")->check(CLI::ExistingFile);
  c->add_option("--set", p.sets, "Set one parameter, name=value (e.g. petal.width=0.3); repeatable");
}

void add_frame(CLI::App* c, io::FileFrame& frame, const std::string& what, const std::string& up_flag) {
  c->add_option("--unit", frame.unit, "Length unit of " + what + ": m, cm, mm, in (default: mm for .stl, the declared one for .3mf, "
                                      "m for the rest)")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}));
  c->add_option(up_flag, frame.up, "Up axis of " + what + ": y or z (default: z for .stl and .3mf, y for the rest)")
      ->check(CLI::IsMember({"y", "z"}));
}

void add_source(CLI::App* c, PlantSource& src, const std::string& seed_help) {
  c->add_option("input", src.input, "Model or plant (.glb .gltf .obj .ply .stl .3mf .json); without it, a flower from --preset/--params");
  add_params(c, src.params);
  add_frame(c, src.frame, "the input model");
  c->add_option("--seed", src.seed, seed_help);
}

}  // namespace anthesis::cli
