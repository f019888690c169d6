#pragma once
/// What the commands share: where a plant comes from, how models are read and written, and a
/// progress bar for long work.
#include <cstdint>
#include <string>
#include <vector>

#include "core/progress.h"
#include "flower/plant.h"
#include "io/frame.h"
#include "procedural/params.h"
#include "render/render.h"

namespace anthesis::cli {

/// How a flower's parameters are chosen: a preset, then a JSON file, then --set assignments.
struct ParamArgs {
  std::string preset = "default";
  std::string params_file;
  std::vector<std::string> sets;
};
procedural::ParamSet load_params(const ParamArgs& a);

/// Where a command's plant comes from: a model file (its unit and up axis in `frame`, else the
/// format's: io/frame.h), or a flower generated from the parameters and seed.
struct PlantSource {
  std::string input;
  io::FileFrame frame;  ///< an empty unit takes the format's, and warns when the size suggests another
  ParamArgs params;
  uint64_t seed = 1;  ///< of a generated flower, and of the command's own randomness
};

/// The plant of a command: read from `input` in `frame`, or generated from the parameters.
flower::Plant plant_from(const std::string& input, const ParamArgs& params, uint64_t seed, const io::FileFrame& frame = {});
inline flower::Plant plant_from(const PlantSource& s) { return plant_from(s.input, s.params, s.seed, s.frame); }
/// A model file in `frame`, with a warning on standard error when its size suggests that the
/// unit it was read in is not the one it was written in.
flower::Plant read_model_in(const std::string& path, const io::FileFrame& frame);
/// Throws IoError when the folder `path` would be written into does not exist.
void check_output_folder(const std::string& path);
/// A model, plant JSON or sketch document (JSON with "components").
flower::Plant read_model(const std::string& path, const io::FileFrame& frame = {});
/// Any model format io::write_plant writes, or a PNG preview (640 x 640 on a background the
/// plant stands out on, unless `view` says otherwise).
void write_model(const flower::Plant& plant, const std::string& path, const render::RenderOptions* view = nullptr);

/// A progress bar on standard error when it is a terminal (nothing otherwise), for the
/// callback of long work: `make_solid(plant, {.progress = bar.callback()})`.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  /// The callback to hand to the work; empty when standard error is not a terminal.
  core::ProgressFn callback();

 private:
  std::string label_;
  bool shown_ = false;
  int last_ = -1;
};

}  // namespace anthesis::cli
