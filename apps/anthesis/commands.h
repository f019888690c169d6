#pragma once
/// The subcommands of the anthesis tool; main.cpp parses the command line into these options.
#include <cstdint>
#include <string>
#include <vector>

#include "render/render.h"

namespace anthesis::cli {

struct GenerateArgs {
  std::vector<std::string> outputs;  ///< one or more of .glb .gltf .obj .ply .stl .json
  uint64_t seed = 1;
  int petals = 6;
};
int run_generate(const GenerateArgs& a);

struct RenderArgs {
  std::string input;
  std::string output;
  render::RenderOptions options;
  std::string projection = "perspective";
  std::string background = "#f5f5f0";
};
int run_render(const RenderArgs& a);

struct EvalArgs {
  std::string truth;
  std::string other;
  int samples = 100000;
  uint64_t seed = 1;
};
int run_eval(const EvalArgs& a);

struct ValidateArgs {
  std::string input;
  bool solid = false;
  bool json = false;
  bool no_weld = false;
};
int run_validate(const ValidateArgs& a);

}  // namespace anthesis::cli
