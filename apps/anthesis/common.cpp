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

flower::Plant read_model(const std::string& path, const io::FileFrame& frame) {
  if (core::file_extension(path) == "json") {
    const std::string text = core::read_text_file(path);
    // A sketch document (strokes and diagrams) builds its plant; other JSON is a plant file.
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_object() && j.contains("components")) return structure::build_plant(structure::sketch_from_json(text, path));
  }
  return io::read_plant(path, frame);
}

void write_model(const flower::Plant& plant, const std::string& path, const render::RenderOptions* view) {
  if (core::file_extension(path) == "png") {
    render::RenderOptions o;
    if (view) {
      o = *view;
    } else {
      o.width = 640;
      o.height = 640;
    }
    o.background = render::contrasting_background(plant);
    core::write_png(render::render_plant(plant, o), path);
  } else {
    io::write_plant(plant, path);
  }
}

flower::Plant read_model_in(const std::string& path, const io::FileFrame& frame) {
  const io::ResolvedFrame f = io::frame_of(path, frame);
  flower::Plant p = read_model(path, frame);
  // Read in the format's unit without being told: a size no plant has suggests the file's unit.
  // A 3MF says its unit itself.
  if (const std::string likely = f.unit_given || core::file_extension(path) == "3mf" ? "" : flower::likely_unit(p, f.metres_per_unit);
      !likely.empty()) {
    const double size = p.bounds().extent().maxCoeff();
    std::fprintf(stderr, "anthesis: warning: %s is %s across as read (in %s): if it is in %s, pass --unit %s\n", path.c_str(),
                 size < 0.01 ? (core::format_rounded(size * 1000.0, 3) + " mm").c_str() : (core::format_rounded(size, 3) + " m").c_str(),
                 io::default_unit(core::file_extension(path)).c_str(), likely.c_str(), likely.c_str());
  }
  return p;
}

flower::Plant plant_from(const std::string& input, const ParamArgs& params, uint64_t seed, const io::FileFrame& frame) {
  if (input.empty()) {
    if (!frame.unit.empty() || !frame.up.empty()) throw InputError("--unit and --up describe an input model, and none was given");
    return procedural::generate_flower(load_params(params), seed);
  }
  flower::Plant p = read_model_in(input, frame);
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
