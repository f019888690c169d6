#include "procedural/params.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/check.h"
#include "core/error.h"
#include "core/json_reader.h"

namespace anthesis::procedural {

namespace {

using T = ParamType;

/// The components: Tables 1-5 of paper 004 (petal, receptacle, stamen, leaf, animation).
std::vector<ParamSpec> component_specs() {
  // name, type, min, max, default, unit, help, source
  return {
      // Paper 004, Table 1: petal.
      {"petal.width", T::Float, 0.05, 0.4, {0.24}, "scene", "width of petal", "004 Table 1 Width"},
      {"petal.length", T::Float, 0.1, 0.5, {0.4}, "scene", "length of petal", "004 Table 1 Length"},
      {"petal.symmetry", T::Bool, 0, 1, {1}, "", "the two edge curves mirror each other", "004 Table 1 Symmetry"},
      {"petal.control_points", T::Int, 3, 10, {5}, "", "number of control points of an edge curve", "004 Table 1 ControlPoints"},
      // Paper 004, Table 2: receptacle (and the branch, i.e. the stem, which is a receptacle tube).
      {"receptacle.min_width", T::Float, 0.03, 0.08, {0.05}, "scene", "min width of receptacle (at its base)", "004 Table 2 MinWidth"},
      {"receptacle.max_width", T::Float, 0.05, 0.1, {0.08}, "scene", "max width of receptacle", "004 Table 2 MaxWidth"},
      {"receptacle.height", T::Float, 0.02, 0.1, {0.06}, "scene", "height of receptacle", "004 Table 2 Height"},
      {"receptacle.divide_extent", T::Int, 4, 7, {5}, "", "extent of subdivision (mesh resolution)", "004 Table 2 DivideExtent"},
      {"receptacle.branch_radius", T::Float, 0.02, 0.7, {0.6}, "", "radius of branch (stem), over the receptacle's max radius", "004 Table 2 BranchRadius"},
      {"receptacle.branch_length", T::Float, 0, 2, {1.6}, "scene", "length of branch (stem); 0 for none", "004 Table 2 BranchLength"},
      {"receptacle.branch_curve", T::Float, 0, 1, {0.2}, "", "curve of branch: 0 straight, 1 bent by 60 degrees", "004 Table 2 BranchCurve"},
      // Paper 004, Table 3: stamen.
      {"stamen.cylinder_height", T::Float, 0.01, 0.08, {0.024}, "scene", "height of the anther (cylinder in stamen)", "004 Table 3 CylinderHeight"},
      {"stamen.cylinder_width", T::Float, 0.01, 0.05, {0.011}, "scene", "width of the anther", "004 Table 3 CylinderWidth"},
      {"stamen.divide_extent", T::Int, 4, 6, {4}, "", "extent of subdivision (mesh resolution)", "004 Table 3 DivideExtent"},
      {"stamen.tube_radius", T::Float, 0.02, 0.7, {0.3}, "", "radius of the filament (tube), over the anther width", "004 Table 3 TubeRadius"},
      {"stamen.tube_length", T::Float, 0, 2, {2.0}, "", "length of the filament, over the receptacle height", "004 Table 3 TubeLength"},
      {"stamen.tube_curve", T::Float, 0, 1, {0.3}, "", "curve of the filament: 0 straight, 1 bent by 90 degrees", "004 Table 3 TubeCurve"},
      // Paper 004, Table 4: leaf.
      {"leaf.width", T::Float, 0.05, 0.4, {0.2}, "scene", "width of leaf", "004 Table 4 Width"},
      {"leaf.length", T::Float, 0.1, 0.5, {0.5}, "scene", "length of leaf", "004 Table 4 Length"},
      {"leaf.symmetry", T::Bool, 0, 1, {1}, "", "the two edge curves mirror each other", "004 Table 4 Symmetry"},
      {"leaf.control_points", T::Int, 3, 10, {6}, "", "number of control points of an edge curve", "004 Table 4 ControlPoints"},
      {"leaf.serrate_mode", T::Bool, 0, 1, {0}, "", "serrated edges", "004 Table 4 SerrateMode"},
      {"leaf.sawt_num", T::Int, 5, 30, {12}, "", "number of teeth on each edge", "004 Table 4 SawtNum"},
      {"leaf.saw_height", T::Float, 0.01, 0.3, {0.08}, "", "height of the teeth, over the leaf width", "004 Table 4 SawHeight"},
      // Paper 004, Table 5: animation.
      {"animation.frame_num", T::Int, 10, 100, {50}, "", "number of frames of the bloom", "004 Table 5 FrameNum"},
      {"animation.fps", T::Int, 20, 80, {30}, "1/s", "frames a second", "004 Table 5 FPS"},
      {"animation.speed_curve", T::Float, 0, 1, {0.5}, "", "speed curve: 0 constant speed, 1 slow start and end", "004 Table 5 SpeedCurve"},
      {"animation.stamen_growth", T::Float, 0.2, 1, {0.6}, "", "stamen length at the start of the bloom over the open flower's (filaments lengthen at anthesis)", "added"},
  };
}

/// The assembly: Tables 6-9 of paper 004 (petals, stamens, leaf texture, leaves).
std::vector<ParamSpec> assembly_specs() {
  // name, type, min, max, default, unit, help, source
  return {
      // Paper 004, Table 6: assembling petals.
      {"petals.layer_num", T::Int, 1, 5, {2}, "", "number of petal layers (1 is the innermost, highest)", "004 Table 6 LayerNum"},
      {"petals.layer_x_num", T::IntList, 1, 20, {3, 3, 5, 8, 13}, "", "number of petals in layer X", "004 Table 6 LayerXNum"},
      {"petals.layer_x_size", T::FloatList, 0.1, 1.2, {0.94, 1, 1, 1, 1}, "", "size of the petals in layer X", "004 Table 6 LayerXSize"},
      {"petals.radius", T::Float, 0.02, 0.08, {0.03}, "scene", "radius of the circle of petal bases", "004 Table 6 Radius"},
      {"petals.center_height", T::Float, -0.1, 0, {0}, "scene", "height of the petals of layer 1 (from the receptacle top)", "004 Table 6 CenterHeight"},
      {"petals.delta_radius", T::Float, 0, 0.3, {0.006}, "scene", "radius difference between adjacent layers", "004 Table 6 DeltaRadius"},
      {"petals.delta_center", T::Float, -0.3, 0, {-0.008}, "scene", "height difference between adjacent layers (collision interval)", "004 Table 6 DeltaCenter"},
      {"petals.delta_center_in", T::Float, 0, 0.1, {0.001}, "scene", "height difference between adjacent petals of a layer (collision interval)", "004 Table 6 DeltaCenterIn"},
      {"petals.delta_angle", T::Float, 0, 3.14, {1.047}, "rad", "rotation between adjacent layers, so lower petals show between upper ones", "004 Table 6 DeltaAngle"},
      {"petals.close_angle", T::Float, 15, 50, {20}, "deg", "angle between the petal's base and the axis when closed", "004 Table 6 CloseAngle"},
      {"petals.open_angle", T::Float, 40, 100, {58}, "deg", "angle between petal and axis when open (beta)", "004 Table 6 OpenAngle"},
      {"petals.bud_radius", T::Float, 0.03, 0.2, {0.14}, "scene", "radius of the bud's maximum circle", "004 Table 6 BudRadius"},
      {"petals.bud_position", T::Float, 0, 0.95, {0.45}, "", "height of the maximum circle along the petal", "004 Table 6 BudPosition"},
      {"petals.central_curve", T::Float, 0, 1, {0.58}, "", "curve of the central vein: 0.5 straight, 0 bent inward, 1 outward (90 deg)", "004 Table 6 CentralCurve"},
      {"petals.weight", T::Float, -30, 30, {8}, "", "curvature weight omega (Fig. 6): 0 flat, > 0 edges curl up, < 0 down", "004 Table 6 Weight"},
      {"petals.close_random", T::Float, 0, 20, {2}, "deg", "randomisation of the close angle", "004 Table 6 CloseRandom"},
      {"petals.open_random", T::Float, 0, 20, {4}, "deg", "randomisation of the open angle", "004 Table 6 OpenRandom"},
      {"petals.size_random", T::Float, 0, 0.2, {0.06}, "", "randomisation of petal size", "004 Table 6 SizeRandom"},
      // Paper 004, Table 7: assembling stamens.
      {"stamens.num", T::Int, 0, 200, {16}, "", "number of stamens (at most the number of cells)", "004 Table 7 Num"},
      {"stamens.random_seed", T::Int, 0, 10, {0}, "", "seed for the stamens' random rotations", "004 Table 7 RandomSeed"},
      // Paper 004, Table 8: leaf texture.
      {"leaf_texture.color", T::Color, 0, 1, {0.07, 0.22, 0.04}, "", "base colour of leaf (linear RGB)", "004 Table 8 Color"},
      {"leaf_texture.contour_width", T::Float, 0, 1, {0.08}, "", "width of the contour band, over the half width", "004 Table 8 ContourWidth"},
      {"leaf_texture.contour_weight", T::Float, 0.7, 1.3, {0.9}, "", "colour weight of the contour", "004 Table 8 ContourWeight"},
      {"leaf_texture.vein_width", T::Float, 0.02, 0.2, {0.035}, "", "width of the veins, over the half width", "004 Table 8 VeinWidth"},
      {"leaf_texture.vein_num", T::Int, 3, 10, {6}, "", "number of side veins on each side", "004 Table 8 VeinNum"},
      {"leaf_texture.vein_weight", T::Float, 0.8, 1.2, {0.82}, "", "colour weight of the veins", "004 Table 8 VeinWeight"},
      {"leaf_texture.curve_num", T::Int, 0, 5, {1}, "", "number of curves across the leaf that change colour", "004 Table 8 CurveNum"},
      {"leaf_texture.curve_weight", T::Float, 0.9, 1.1, {0.95}, "", "colour weight of those curves", "004 Table 8 CurveWeight"},
      {"leaf_texture.weight_random", T::Float, 0, 0.1, {0.04}, "", "randomisation of the weights", "004 Table 8 WeightRandom"},
      // Paper 004, Table 9: assembling leaves.
      {"leaves.layer_num", T::Int, 1, 5, {1}, "", "number of leaf layers", "004 Table 9 LayerNum"},
      {"leaves.layer_x_num", T::IntList, 0, 5, {2, 2, 2, 2, 2}, "", "number of leaves in layer X", "004 Table 9 LayerXNum"},
      {"leaves.layer_x_size", T::FloatList, 0.3, 1, {1, 0.85, 0.7, 0.6, 0.5}, "", "size of the leaves in layer X", "004 Table 9 LayerXSize"},
      {"leaves.radius", T::Float, 0, 0.6, {0}, "scene", "radius of the circle of leaf bases around the stem", "004 Table 9 Radius"},
      {"leaves.center_height", T::Float, -0.1, 0, {0}, "scene", "height offset of layer 1", "004 Table 9 CenterHeight"},
      {"leaves.delta_angle", T::Float, 0, 3.14, {1.571}, "rad", "rotation between adjacent layers", "004 Table 9 DeltaAngle"},
      {"leaves.rotate_angle", T::Float, 30, 150, {55}, "deg", "angle between leaf and stem", "004 Table 9 RotateAngle"},
      {"leaves.interval_height", T::Float, 0.1, 0.5, {0.3}, "scene", "height between two layers", "004 Table 9 IntervalHeight"},
      {"leaves.delta_height", T::Float, 0, 0.1, {0.05}, "scene", "height difference between adjacent leaves of a layer", "004 Table 9 DeltaHeight"},
      {"leaves.central_curve", T::Float, 0, 1, {0.72}, "", "curve of the leaf's vein: 0.5 straight, > 0.5 droops", "004 Table 9 CentralCurve"},
      {"leaves.weight", T::Float, -30, 30, {5}, "", "curvature weight omega of the leaves (Fig. 6)", "004 Table 9 Weight"},
      {"leaves.size_random", T::Float, 0, 0.2, {0.08}, "", "randomisation of leaf size", "004 Table 9 SizeRandom"},
      {"leaves.angle_random", T::Float, 0, 10, {5}, "deg", "randomisation of the rotate angle", "004 Table 9 AngleRandom"},
  };
}

/// The textures (Tables 10-12 of paper 004) and what Anthesis adds.
std::vector<ParamSpec> texture_and_extra_specs() {
  // name, type, min, max, default, unit, help, source
  return {
      // Paper 004, Table 10: petal texture.
      {"petal_texture.color", T::Color, 0, 1, {0.85, 0.16, 0.42}, "", "base colour of petal (linear RGB)", "004 Table 10 Color"},
      {"petal_texture.contour_width", T::Float, 0, 1, {0.18}, "", "width of the contour band, over the half width", "004 Table 10 ContourWidth"},
      {"petal_texture.contour_weight", T::Float, 0.7, 1.3, {0.85}, "", "colour weight of the contour", "004 Table 10 ContourWeight"},
      {"petal_texture.streak_width", T::Float, 0.02, 0.2, {0.035}, "", "width of the streaks, over the petal width", "004 Table 10 StreakWidth"},
      {"petal_texture.max_weight", T::Float, 1, 1.2, {1.12}, "", "streak weight at the root (Eq. 6 tau_s)", "004 Table 10 MaxWeight"},
      {"petal_texture.min_weight", T::Float, 0.8, 1, {1.0}, "", "streak weight at the tip end (Eq. 6 tau_e)", "004 Table 10 MinWeight"},
      {"petal_texture.root_width", T::Float, 0, 1, {0.22}, "", "length of the root band, over the petal length", "004 Table 10 RootWidth"},
      {"petal_texture.root_weight", T::Float, 0.8, 1.2, {0.9}, "", "colour weight of the root", "004 Table 10 RootWeight"},
      {"petal_texture.curve_num", T::Int, 0, 5, {0}, "", "number of curves across the petal that change colour", "004 Table 10 CurveNum"},
      {"petal_texture.curve_weight", T::Float, 0.9, 1.1, {1.0}, "", "colour weight of those curves", "004 Table 10 CurveWeight"},
      {"petal_texture.weight_random", T::Float, 0, 0.1, {0.03}, "", "randomisation of the weights", "004 Table 10 WeightRandom"},
      // Paper 004, Table 11: receptacle texture.
      {"receptacle_texture.color", T::Color, 0, 1, {0.3, 0.5, 0.12}, "", "base colour of receptacle (linear RGB)", "004 Table 11 Color"},
      {"receptacle_texture.weight_random", T::Float, 0, 0.2, {0.08}, "", "randomisation of the colour", "004 Table 11 WeightRandom"},
      // Paper 004, Table 12: stamen texture.
      {"stamen_texture.color", T::Color, 0, 1, {0.85, 0.55, 0.05}, "", "base colour of stamen (anther, linear RGB)", "004 Table 12 Color"},
      {"stamen_texture.weight_random", T::Float, 0, 0.2, {0.1}, "", "randomisation of the colour", "004 Table 12 WeightRandom"},

      // Added by Anthesis.
      {"flower.scale", T::Float, 0.001, 10, {0.1}, "m", "metres per scene unit of the paper's parameters", "added"},
      {"flower.open", T::Float, 0, 1, {1}, "", "bloom state of a generated flower: 0 the closed bud, 1 open", "added"},
      {"petal.widest_at", T::Float, 0.1, 0.9, {0.62}, "", "where along the petal it is widest", "added"},
      {"petal.base_width", T::Float, 0, 0.9, {0.1}, "", "width at the base, over the width", "added"},
      {"petal.tip_sharpness", T::Float, 0, 1, {0.45}, "", "0 a round tip, 1 a pointed one", "added"},
      {"petal.jitter", T::Float, 0, 0.5, {0.08}, "", "how far control points move in the feasible region", "added"},
      {"petal.wave", T::Float, 0, 0.5, {0.01}, "", "ruffle of the petal edge, over the width", "added"},
      {"petal.mesh_size", T::Float, 0.02, 0.3, {0.08}, "", "target triangle size, over the petal length", "added"},
      {"petals.layer_open_step", T::Float, -30, 30, {10}, "deg", "each outer layer opens this much more", "added"},
      {"petals.arrangement", T::Int, 0, 1, {0}, "", "0 petals evenly in each layer, 1 one golden-angle spiral (capitula)", "added"},
      {"leaf.widest_at", T::Float, 0.1, 0.9, {0.38}, "", "where along the leaf it is widest", "added"},
      {"leaf.base_width", T::Float, 0, 0.9, {0.06}, "", "width at the base, over the width", "added"},
      {"leaf.tip_sharpness", T::Float, 0, 1, {0.85}, "", "0 a round tip, 1 a pointed one", "added"},
      {"leaf.saw_pattern", T::Int, 0, 3, {0}, "", "tooth pattern: 0 sharp, 1 round, 2 double, 3 crenate", "added"},
      {"leaves.start_height", T::Float, 0, 1, {0.3}, "", "height of the first leaf layer, over the stem length", "added"},
      {"sepals.num", T::Int, 0, 12, {5}, "", "number of sepals under the petals", "added"},
      {"sepals.length", T::Float, 0.02, 0.5, {0.16}, "scene", "length of a sepal", "added"},
      {"sepals.width", T::Float, 0.02, 0.4, {0.06}, "scene", "width of a sepal", "added"},
      {"sepals.open_angle", T::Float, 20, 170, {105}, "deg", "angle between sepal and axis in the open flower", "added"},
      {"sepals.close_angle", T::Float, 0, 170, {24}, "deg", "angle between sepal and axis in the closed bud, where sepals clasp it", "added"},
      {"sepals.color", T::Color, 0, 1, {0.22, 0.42, 0.12}, "", "colour of the sepals (linear RGB)", "added"},
      {"pistil.length", T::Float, 0, 1, {0.17}, "scene", "length of the style; 0 for no pistil", "added"},
      {"pistil.radius", T::Float, 0.001, 0.05, {0.008}, "scene", "radius of the style at its base", "added"},
      {"pistil.stigma_lobes", T::Int, 0, 6, {3}, "", "lobes of the stigma", "added"},
      {"pistil.color", T::Color, 0, 1, {0.55, 0.7, 0.25}, "", "colour of the pistil (linear RGB)", "added"},
      {"stamen_texture.filament_color", T::Color, 0, 1, {0.85, 0.8, 0.6}, "", "colour of the filaments (linear RGB)", "added"},
      {"petal_texture.root_color", T::Color, 0, 1, {1.0, 0.85, 0.3}, "", "colour the root band turns toward (linear RGB)", "added"},
      {"petal_texture.root_mix", T::Float, 0, 1, {0.6}, "", "how far the root band turns to root_color", "added"},
      {"petal_texture.streak_num", T::Int, 0, 40, {9}, "", "number of streaks (shortest paths root to edge)", "added"},
      {"petal_texture.size", T::Int, 16, 1024, {128}, "px", "texture size a side", "added"},
      {"petal_texture.spot_num", T::Int, 0, 200, {0}, "", "number of spots on the inner half of a petal (a lily's papillae)", "added"},
      {"petal_texture.spot_color", T::Color, 0, 1, {0.2, 0.01, 0.04}, "", "colour of the spots (linear RGB)", "added"},
      {"petal_texture.spot_size", T::Float, 0.005, 0.2, {0.03}, "", "radius of a spot, over the petal width", "added"},
      {"capitulum.enabled", T::Bool, 0, 1, {0}, "", "a flower head of disc florets (daisy, sunflower) instead of stamens", "added"},
      {"capitulum.florets", T::Int, 0, 3000, {400}, "", "number of disc florets, placed by Vogel's golden-angle model", "added"},
      {"capitulum.radius", T::Float, 0.02, 1, {0.12}, "scene", "radius of the disc", "added"},
      {"capitulum.dome", T::Float, 0, 1, {0.25}, "", "height of the disc's dome, over its radius", "added"},
      {"capitulum.floret_color", T::Color, 0, 1, {0.2, 0.08, 0.02}, "", "colour of the disc florets (linear RGB)", "added"},
      {"capitulum.center_color", T::Color, 0, 1, {0.35, 0.45, 0.05}, "", "colour of the youngest florets at the centre (linear RGB)", "added"},
  };
}

std::vector<ParamSpec> make_schema() {
  std::vector<ParamSpec> all = component_specs();
  for (const auto& part : {assembly_specs(), texture_and_extra_specs()}) all.insert(all.end(), part.begin(), part.end());
  return all;
}

size_t value_count(const ParamSpec& s) {
  switch (s.type) {
    case T::Color: return 3;
    case T::IntList:
    case T::FloatList: return 5;
    default: return 1;
  }
}

bool is_integral(ParamType t) { return t == T::Int || t == T::IntList || t == T::Bool; }

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string format_value(const ParamSpec& s, const std::vector<double>& v) {
  if (s.type == T::Bool) return v[0] != 0 ? "true" : "false";
  if (v.size() == 1) return format_number(v[0]);
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format_number(v[i]);
  return out + "]";
}

std::string range_text(const ParamSpec& s) {
  if (s.type == T::Bool) return "true or false";
  return "[" + format_number(s.min) + ", " + format_number(s.max) + "]";
}

}  // namespace

std::string_view param_type_name(ParamType t) {
  switch (t) {
    case T::Float: return "float";
    case T::Int: return "int";
    case T::Bool: return "bool";
    case T::Color: return "color";
    case T::IntList: return "int[5]";
    case T::FloatList: return "float[5]";
  }
  return "float";
}

const std::vector<ParamSpec>& parameter_schema() {
  static const std::vector<ParamSpec> schema = make_schema();
  return schema;
}

const ParamSpec* find_param(std::string_view name) {
  for (const ParamSpec& s : parameter_schema())
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> similar_param_names(std::string_view name, size_t count) {
  std::vector<std::pair<size_t, std::string>> scored;
  const std::string_view tail = name.substr(name.find('.') == std::string_view::npos ? 0 : name.find('.') + 1);
  for (const ParamSpec& s : parameter_schema()) {
    const std::string_view stail = std::string_view(s.name).substr(s.name.find('.') + 1);
    const size_t d = std::min(core::edit_distance(name, s.name), core::edit_distance(tail, stail) + 1);
    scored.emplace_back(d, s.name);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && out.size() < count; ++i)
    if (scored[i].first <= std::max<size_t>(3, name.size() / 3)) out.push_back(scored[i].second);
  return out;
}

ParamSet::ParamSet() {
  for (const ParamSpec& s : parameter_schema()) values_.emplace(s.name, s.def);
}

namespace {
const ParamSpec& spec_or_throw(std::string_view name) {
  const ParamSpec* s = find_param(name);
  if (s) return *s;
  std::string msg = "unknown parameter '" + std::string(name) + "'";
  const auto near = similar_param_names(name);
  if (!near.empty()) {
    msg += "; did you mean ";
    for (size_t i = 0; i < near.size(); ++i) msg += (i ? (i + 1 == near.size() ? " or " : ", ") : "") + near[i];
    msg += "?";
  }
  msg += " (anthesis params lists them all)";
  throw InputError(msg);
}
}  // namespace

void ParamSet::set(std::string_view name, const std::vector<double>& value) {
  const ParamSpec& s = spec_or_throw(name);
  std::vector<double> v = value;
  const size_t n = value_count(s);
  if (s.type == T::IntList || s.type == T::FloatList) {
    if (v.size() == 1) v.assign(n, v[0]);          // one value for every layer
    if (v.size() < n && !v.empty()) v.resize(n, v.back());  // later layers repeat the last
  }
  if (v.size() != n)
    throw InputError(s.name + " needs " + std::to_string(n) + " value" + (n > 1 ? "s" : "") + ", got " + std::to_string(value.size()));
  for (double x : v) {
    if (!std::isfinite(x)) throw InputError(s.name + " = " + format_value(s, value) + " is not a finite number");
    if (is_integral(s.type) && x != std::floor(x)) throw InputError(s.name + " = " + format_number(x) + " is not an integer");
    if (x < s.min || x > s.max)
      throw InputError(s.name + " = " + format_value(s, value) + " is outside " + range_text(s) + (s.unit.empty() ? "" : " " + s.unit) +
                       (s.unit == "scene" ? " (scene units: a length of 1 is flower.scale metres, 0.1 m unless set, so 0.2 is 2 cm)" : ""));
  }
  values_[s.name] = std::move(v);
}

void ParamSet::set_text(std::string_view name, std::string_view text) {
  const ParamSpec& s = spec_or_throw(name);
  std::string t(text);
  auto bad = [&]() -> InputError {
    return InputError(s.name + " = '" + t + "' is not a " + std::string(param_type_name(s.type)) +
                      (s.type == T::Color ? " ([r,g,b] in [0,1] or #rrggbb)" : ""));
  };
  if (s.type == T::Bool) {
    if (t == "true" || t == "1" || t == "yes" || t == "on") return set(name, 1.0);
    if (t == "false" || t == "0" || t == "no" || t == "off") return set(name, 0.0);
    throw bad();
  }
  if (s.type == T::Color && t.size() == 7 && t[0] == '#') {
    std::vector<double> c(3);
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      const std::string h = t.substr(1 + 2 * k, 2);
      const long v = std::strtol(h.c_str(), &end, 16);
      if (end != h.c_str() + 2) throw bad();
      // #rrggbb is sRGB as colour pickers give it; parameters are linear.
      const double srgb = v / 255.0;
      c[k] = srgb <= 0.04045 ? srgb / 12.92 : std::pow((srgb + 0.055) / 1.055, 2.4);
    }
    return set(name, c);
  }
  std::string body = t;
  if (!body.empty() && body.front() == '[') {
    if (body.back() != ']') throw bad();
    body = body.substr(1, body.size() - 2);
  }
  std::vector<double> v;
  std::stringstream ss(body);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double d;
    try {
      d = std::stod(item, &used);
    } catch (const std::exception&) {
      throw bad();
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used != item.size()) throw bad();
    v.push_back(d);
  }
  if (v.empty()) throw bad();
  set(name, v);
}

void ParamSet::set_assignment(std::string_view a) {
  const size_t eq = a.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw InputError("--set '" + std::string(a) + "' is not name=value (e.g. --set petal.width=0.3)");
  set_text(a.substr(0, eq), a.substr(eq + 1));
}

void ParamSet::merge_json(const std::string& text, const std::string& what) {
  const nlohmann::json j = core::parse_json(text, what);
  if (!j.is_object()) throw FormatError(what + ": parameters must be a JSON object");
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& o, const std::string& prefix) {
    for (const auto& [k, v] : o.items()) {
      const std::string name = prefix.empty() ? k : prefix + "." + k;
      if (v.is_object()) {
        walk(v, name);
        continue;
      }
      try {
        const ParamSpec& s = spec_or_throw(name);
        std::vector<double> vals;
        if (v.is_boolean()) {
          vals.push_back(v.get<bool>() ? 1.0 : 0.0);
        } else if (v.is_number()) {
          vals.push_back(v.get<double>());
        } else if (v.is_array()) {
          for (const auto& x : v) {
            if (!x.is_number()) throw InputError(s.name + " holds a non-number");
            vals.push_back(x.get<double>());
          }
        } else if (v.is_string()) {
          set_text(name, v.get<std::string>());
          continue;
        } else {
          throw InputError(s.name + " has a value of the wrong type");
        }
        if (s.type == T::Bool && !v.is_boolean() && !(vals.size() == 1 && (vals[0] == 0 || vals[0] == 1)))
          throw InputError(s.name + " is not a boolean");
        set(name, vals);
      } catch (const InputError& e) {
        throw InputError(what + ": " + e.what());
      }
    }
  };
  walk(j, "");
}

const std::vector<double>& ParamSet::get(std::string_view name, ParamType want) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw InputError("internal: no parameter '" + std::string(name) + "'");
  const ParamSpec* s = find_param(name);
  const bool ok = s->type == want || (want == T::Float && s->type == T::Int) || (want == T::FloatList && s->type == T::IntList);
  if (!ok) throw InputError("internal: parameter '" + std::string(name) + "' read as the wrong type");
  return it->second;
}

double ParamSet::num(std::string_view name) const { return get(name, T::Float)[0]; }
int ParamSet::integer(std::string_view name) const { return static_cast<int>(get(name, T::Int)[0]); }
bool ParamSet::flag(std::string_view name) const { return get(name, T::Bool)[0] != 0.0; }
core::Vec3 ParamSet::color(std::string_view name) const {
  const auto& v = get(name, T::Color);
  return {v[0], v[1], v[2]};
}
const std::vector<double>& ParamSet::list(std::string_view name) const { return get(name, T::FloatList); }

std::string ParamSet::to_json(bool only_changed) const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const ParamSpec& s : parameter_schema()) {
    const auto& v = values_.at(s.name);
    if (only_changed && v == s.def) continue;
    const size_t dot = s.name.find('.');
    const std::string group = s.name.substr(0, dot), key = s.name.substr(dot + 1);
    nlohmann::ordered_json value;
    if (s.type == T::Bool)
      value = v[0] != 0;
    else if (s.type == T::Int)
      value = static_cast<long long>(v[0]);
    else if (v.size() == 1)
      value = v[0];
    else if (s.type == T::IntList) {
      value = nlohmann::ordered_json::array();
      for (double x : v) value.push_back(static_cast<long long>(x));
    } else
      value = v;
    j[group][key] = value;
  }
  return j.dump(2) + "\n";
}

const std::vector<ParamGroup>& parameter_groups() {
  static const std::vector<ParamGroup> groups = {
      {"petal", "the shape of one petal", "004 Table 1"},
      {"receptacle", "the receptacle and the stem below it", "004 Table 2"},
      {"stamen", "the shape of one stamen", "004 Table 3"},
      {"leaf", "the shape of one leaf", "004 Table 4"},
      {"animation", "the blooming animation", "004 Table 5"},
      {"petals", "how the petals are arranged, layer by layer", "004 Table 6"},
      {"stamens", "how the stamens are arranged", "004 Table 7"},
      {"leaf_texture", "the colours and veins of a leaf", "004 Table 8"},
      {"leaves", "how the leaves are arranged on the stem", "004 Table 9"},
      {"petal_texture", "the colours and veins of a petal", "004 Table 10"},
      {"receptacle_texture", "the colour of the receptacle", "004 Table 11"},
      {"stamen_texture", "the colours of a stamen", "004 Table 12"},
      {"sepals", "the sepals under the petals", "added"},
      {"pistil", "the pistil at the centre", "added"},
      {"capitulum", "a capitulum's disc of florets (daisies, sunflowers)", "added"},
      {"flower", "the whole flower: its scale and bloom state", "added"},
  };
  return groups;
}

namespace {
std::string group_of(const std::string& name) {
  const size_t dot = name.find('.');
  return dot == std::string::npos ? "" : name.substr(0, dot);
}
/// "petals" and "petal", "leaves" and "leaf": one organ's name for both.
std::string organ_stem(std::string g) {
  if (const size_t t = g.find("_texture"); t != std::string::npos) g = g.substr(0, t);
  if (g == "leaves") return "leaf";
  if (g.size() > 1 && g.back() == 's') g.pop_back();
  return g;
}
}  // namespace

std::vector<std::string> matching_groups(const std::string& filter) {
  std::vector<std::string> out;
  const bool exact_texture = filter.find("_texture") != std::string::npos;
  for (const ParamGroup& g : parameter_groups()) {
    const bool match = exact_texture ? g.name == filter : organ_stem(g.name) == organ_stem(filter);
    if (match) out.push_back(g.name);
  }
  if (out.empty()) {
    std::vector<std::string> names;
    std::string all;
    for (const ParamGroup& g : parameter_groups()) {
      names.push_back(g.name);
      all += (all.empty() ? "" : ", ") + g.name;
    }
    throw InputError("no parameter group '" + filter + "'" + core::did_you_mean(filter, names) + "; the groups are " + all);
  }
  return out;
}

std::string schema_table(const std::vector<std::string>& filters) {
  std::vector<std::string> wanted;
  for (const std::string& f : filters)
    for (const std::string& g : matching_groups(f)) wanted.push_back(g);
  std::ostringstream o;
  char line[512];
  o << "Lengths in 'scene' units: a length of 1 is flower.scale metres (0.1 m unless set, so petal.width 0.24 is 2.4 cm).\n";
  std::snprintf(line, sizeof line, "%-32s %-8s %-22s %-26s %s\n", "name", "type", "range", "default", "meaning");
  o << line;
  std::string last_group = "-";
  for (const ParamSpec& s : parameter_schema()) {
    const std::string group = group_of(s.name);
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), group) == wanted.end()) continue;
    if (group != last_group) {
      last_group = group;
      for (const ParamGroup& g : parameter_groups())
        if (g.name == group) o << "\n" << g.name << ": " << g.meaning << " (" << (g.source == "added" ? "added to the paper's" : g.source) << ")\n";
    }
    const std::string range = range_text(s) + (s.unit.empty() ? "" : " " + s.unit);
    std::snprintf(line, sizeof line, "%-32s %-8s %-22s %-26s %s%s\n", s.name.c_str(), std::string(param_type_name(s.type)).c_str(),
                  range.c_str(), format_value(s, s.def).c_str(), s.help.c_str(), s.source == "added" ? " (added)" : "");
    o << line;
  }
  return o.str();
}

std::string schema_json() {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const ParamSpec& s : parameter_schema()) {
    nlohmann::ordered_json e = {{"name", s.name}, {"type", std::string(param_type_name(s.type))}, {"min", s.min}, {"max", s.max}};
    if (s.type == T::Bool)
      e["default"] = s.def[0] != 0;
    else if (s.def.size() == 1)
      e["default"] = s.def[0];
    else
      e["default"] = s.def;
    e["unit"] = s.unit;
    e["help"] = s.help;
    e["source"] = s.source;
    a.push_back(e);
  }
  return a.dump(2) + "\n";
}

std::string schema_markdown() {
  std::ostringstream o;
  o << "| name | type | range | default | meaning | source |\n|---|---|---|---|---|---|\n";
  for (const ParamSpec& s : parameter_schema())
    o << "| `" << s.name << "` | " << param_type_name(s.type) << " | " << range_text(s) << (s.unit.empty() ? "" : " " + s.unit)
      << " | " << format_value(s, s.def) << " | " << s.help << " | " << s.source << " |\n";
  return o.str();
}

}  // namespace anthesis::procedural
