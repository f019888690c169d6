#include "common.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "flower/recognise.h"
#include "io/mesh_io.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "render/render.h"
#include "structure/document.h"

namespace anthesis::cli {

procedural::ParamSet load_params(const ParamArgs& a) {
  procedural::ParamSet p = procedural::preset_params(a.preset);
  if (!a.params_file.empty()) p.merge_json(core::read_text_file(a.params_file), a.params_file);
  for (const std::string& s : a.sets) p.set_assignment(s);
  return p;
}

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

flower::Plant plant_from(const std::string& input, const ParamArgs& params, uint64_t seed, const std::string& unit) {
  const double metres = unit.empty() || unit == "m" ? 1.0 : unit == "cm" ? 0.01 : unit == "mm" ? 0.001 : unit == "in" ? 0.0254 : 0.0;
  if (metres == 0.0) throw InputError("--unit = '" + unit + "' is not one of m, cm, mm, in");
  if (input.empty()) return procedural::generate_flower(load_params(params), seed);
  flower::Plant p = read_model(input);
  if (metres != 1.0) p.scale_uniformly(metres);
  // Read as metres without being told: a size no plant has suggests the file's unit.
  if (const std::string likely = unit.empty() ? flower::likely_unit(p) : ""; !likely.empty()) {
    std::fprintf(stderr, "anthesis: warning: %s is %s m across: if it is in %s, pass --unit %s\n", input.c_str(),
                 core::format_rounded(p.bounds().extent().maxCoeff(), 3).c_str(), likely.c_str(), likely.c_str());
  }
  // A foreign file whose parts name no organ kinds: the organs are recognised by shape.
  if (flower::needs_recognition(p)) {
    flower::Recognition r;
    flower::Plant recognised = flower::recognise_organs(p, &r);
    if (r.recognised == 0) {
      std::fprintf(stderr, "anthesis: warning: %s names no organ kinds, and none of its %d parts has an organ's shape\n",
                   input.c_str(), r.parts);
    } else {
      std::fprintf(stderr, "anthesis: %s names no organ kinds; recognised by shape: %s (of %d parts)\n", input.c_str(),
                   r.summary.c_str(), r.parts);
      p = std::move(recognised);
    }
  }
  return p;
}

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)) {}

ProgressBar::~ProgressBar() {
  if (shown_) std::fputs("\r\033[K", stderr);
}

core::ProgressFn ProgressBar::callback() {
  if (!isatty(STDERR_FILENO)) return {};
  return [this](double f) {
    const int percent = static_cast<int>(f * 100.0);
    if (percent == last_) return true;
    last_ = percent;
    constexpr int kWidth = 30;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), filled, "##############################", kWidth - filled, "", percent);
    shown_ = true;
    if (percent >= 100) {  // done: the line is cleared for what the command prints next
      std::fputs("\r\033[K", stderr);
      shown_ = false;
    }
    std::fflush(stderr);
    return true;
  };
}

}  // namespace anthesis::cli
