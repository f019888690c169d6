#include "procedural/presets.h"

#include "core/error.h"

namespace anthesis::procedural {

namespace {

/// The first half of the list: the default and the flowers of the paper's figures.
std::vector<Preset> first_presets() {
  return {
      {"default", "a six-petalled pink flower in two whorls", "{}"},
      {"lily", "lily: six recurved, pointed, spotted tepals, long stamens and style",
       R"({"petal": {"length": 0.5, "width": 0.16, "widest_at": 0.42, "tip_sharpness": 0.85, "base_width": 0.15},
           "petals": {"layer_x_num": [3, 3], "layer_x_size": [0.95, 1], "open_angle": 70, "layer_open_step": 4,
                      "central_curve": 0.97, "weight": 4, "radius": 0.025, "bud_radius": 0.07},
           "petal_texture": {"color": [0.92, 0.3, 0.55], "streak_num": 14, "max_weight": 1.2, "min_weight": 0.95,
                             "root_color": [0.85, 0.9, 0.35], "root_mix": 0.7, "contour_weight": 0.8,
                             "spot_num": 60, "spot_color": [0.25, 0.01, 0.06], "spot_size": 0.035, "size": 256},
           "stamens": {"num": 6}, "stamen": {"tube_length": 2.0, "tube_curve": 0.7, "cylinder_height": 0.05, "cylinder_width": 0.012},
           "stamen_texture": {"color": [0.55, 0.12, 0.02]}, "pistil": {"length": 0.42, "radius": 0.006},
           "leaves": {"layer_num": 3, "layer_x_num": [2, 2, 2], "rotate_angle": 45, "interval_height": 0.25, "central_curve": 0.62},
           "leaf": {"width": 0.07, "length": 0.45, "widest_at": 0.3, "tip_sharpness": 1.0}})"},
      {"tulip", "tulip: six broad red tepals in a deep cup, two broad leaves at the base",
       R"({"petal": {"length": 0.45, "width": 0.3, "widest_at": 0.62, "tip_sharpness": 0.25, "base_width": 0.3, "wave": 0.0},
           "petals": {"layer_x_num": [3, 3], "layer_x_size": [0.96, 1], "open_angle": 40, "layer_open_step": 4,
                      "central_curve": 0.38, "weight": 18, "radius": 0.028, "delta_radius": 0.004},
           "petal_texture": {"color": [0.78, 0.02, 0.02], "root_color": [0.08, 0.05, 0.01], "root_mix": 0.55,
                             "root_width": 0.16, "streak_num": 4, "contour_weight": 0.95},
           "stamens": {"num": 6}, "stamen_texture": {"color": [0.08, 0.05, 0.1]}, "pistil": {"length": 0.12, "radius": 0.012},
           "receptacle": {"branch_length": 1.9, "branch_curve": 0.05},
           "leaves": {"layer_x_num": [2, 2], "start_height": 0.04, "rotate_angle": 30, "central_curve": 0.62, "weight": 12},
           "leaf": {"width": 0.22, "length": 0.5, "widest_at": 0.3, "base_width": 0.4}, "sepals": {"num": 0}})"},
      {"rose", "rose-like: five layers of round cupped petals opening outward, serrated leaves",
       R"({"petal": {"length": 0.32, "width": 0.36, "widest_at": 0.72, "tip_sharpness": 0.05, "base_width": 0.25, "wave": 0.03},
           "petals": {"layer_num": 5, "layer_x_num": [3, 3, 4, 4, 5], "layer_x_size": [0.55, 0.7, 0.85, 1.0, 1.08],
                      "open_angle": 40, "layer_open_step": 13, "central_curve": 0.62, "weight": 16, "radius": 0.02,
                      "delta_radius": 0.008, "delta_center": -0.012, "delta_angle": 0.7, "bud_radius": 0.08},
           "petal_texture": {"color": [0.55, 0.01, 0.05], "root_mix": 0.15, "contour_weight": 1.15, "streak_num": 6},
           "stamens": {"num": 0}, "pistil": {"length": 0}, "sepals": {"open_angle": 145},
           "leaf": {"serrate_mode": true, "sawt_num": 14, "saw_height": 0.06, "width": 0.22, "length": 0.35, "widest_at": 0.45},
           "leaves": {"layer_num": 2, "layer_x_num": [2, 1], "rotate_angle": 50}})"},
      {"daisy", "daisy: a yellow capitulum of disc florets and two rings of white ray petals",
       R"({"capitulum": {"enabled": true, "radius": 0.08, "florets": 260, "dome": 0.35,
                         "floret_color": [0.85, 0.5, 0.01], "center_color": [0.55, 0.6, 0.05]},
           "petal": {"length": 0.34, "width": 0.07, "widest_at": 0.55, "tip_sharpness": 0.2, "base_width": 0.4, "wave": 0.0},
           "petals": {"layer_x_num": [17, 17], "layer_x_size": [0.95, 1], "open_angle": 88, "layer_open_step": 3,
                      "central_curve": 0.55, "weight": 3, "delta_angle": 0.0925, "delta_radius": 0.004},
           "petal_texture": {"color": [0.92, 0.92, 0.9], "root_mix": 0.1, "streak_num": 3, "contour_weight": 1.0},
           "sepals": {"num": 0}, "pistil": {"length": 0},
           "leaf": {"serrate_mode": true, "saw_pattern": 1, "sawt_num": 7, "saw_height": 0.12, "width": 0.12, "length": 0.3},
           "leaves": {"layer_num": 2, "layer_x_num": [1, 1], "start_height": 0.15}})"},
      {"sunflower", "sunflower-like capitulum: 55 broad golden ray petals by the golden angle round a dark disc (Fig. 20g)",
       R"({"capitulum": {"enabled": true, "radius": 0.3, "florets": 1100, "dome": 0.12,
                         "floret_color": [0.05, 0.02, 0.005], "center_color": [0.2, 0.15, 0.02]},
           "petal": {"length": 0.34, "width": 0.15, "widest_at": 0.5, "tip_sharpness": 0.7, "wave": 0.03},
           "petals": {"layer_num": 3, "layer_x_num": [18, 18, 19], "layer_x_size": [0.9, 0.95, 1], "arrangement": 1, "open_angle": 80,
                      "layer_open_step": 4, "central_curve": 0.6, "weight": 6, "delta_center_in": 0.0006},
           "petal_texture": {"color": [0.95, 0.42, 0.004], "root_mix": 0.3, "root_color": [0.8, 0.35, 0.0], "streak_num": 5,
                             "contour_weight": 1.0},
           "receptacle": {"max_width": 0.1, "height": 0.08, "branch_length": 2.0, "branch_radius": 0.5, "branch_curve": 0.35},
           "sepals": {"num": 12, "length": 0.2, "width": 0.09, "open_angle": 110}, "pistil": {"length": 0},
           "leaves": {"layer_x_num": [0, 0, 0, 0, 0]}})"},
      {"gerbera", "gerbera: a capitulum with two dense rings of orange ray petals",
       R"({"capitulum": {"enabled": true, "radius": 0.12, "florets": 380, "dome": 0.15,
                         "floret_color": [0.35, 0.15, 0.02], "center_color": [0.3, 0.45, 0.05]},
           "petal": {"length": 0.38, "width": 0.08, "widest_at": 0.6, "tip_sharpness": 0.3, "base_width": 0.3, "wave": 0.0},
           "petals": {"layer_x_num": [20, 20], "layer_x_size": [0.85, 1], "open_angle": 82, "layer_open_step": 6,
                      "central_curve": 0.52, "weight": 2, "delta_angle": 0.08},
           "petal_texture": {"color": [0.95, 0.22, 0.02], "root_mix": 0.35, "root_color": [0.95, 0.6, 0.05]},
           "sepals": {"num": 0}, "pistil": {"length": 0}, "leaves": {"layer_x_num": [0, 0, 0, 0, 0]}})"},
      {"cosmos", "cosmos: eight broad notched magenta petals round a small yellow disc",
       R"({"capitulum": {"enabled": true, "radius": 0.05, "florets": 70, "dome": 0.4,
                         "floret_color": [0.9, 0.55, 0.02], "center_color": [0.8, 0.6, 0.05]},
           "petal": {"length": 0.38, "width": 0.27, "widest_at": 0.8, "tip_sharpness": 0.0, "base_width": 0.15, "wave": 0.05},
           "petals": {"layer_num": 1, "layer_x_num": [8], "open_angle": 86, "central_curve": 0.52, "weight": 1},
           "petal_texture": {"color": [0.78, 0.12, 0.45], "root_color": [0.55, 0.02, 0.25], "root_mix": 0.5, "streak_num": 12,
                             "max_weight": 1.15},
           "sepals": {"num": 8, "length": 0.1}, "pistil": {"length": 0},
           "leaf": {"width": 0.05, "length": 0.3, "tip_sharpness": 1.0}, "leaves": {"layer_num": 3, "layer_x_num": [2, 2, 2]}})"},
  };
}

/// The second half: more species, the bud, and two surreal ones.
std::vector<Preset> second_presets() {
  return {
      {"poppy", "poppy: four crumpled scarlet petals with black blotches, a ring of dark stamens",
       R"({"petal": {"length": 0.4, "width": 0.4, "widest_at": 0.65, "tip_sharpness": 0.0, "base_width": 0.2, "wave": 0.08},
           "petals": {"layer_x_num": [2, 2], "layer_x_size": [0.95, 1], "open_angle": 50, "layer_open_step": 8,
                      "central_curve": 0.5, "weight": 13, "delta_angle": 1.5708},
           "petal_texture": {"color": [0.85, 0.012, 0.004], "root_color": [0.01, 0.005, 0.01], "root_mix": 0.97,
                             "root_width": 0.34, "streak_num": 8, "contour_weight": 1.05},
           "stamens": {"num": 110}, "stamen": {"tube_length": 1.2, "cylinder_height": 0.012, "cylinder_width": 0.01},
           "stamen_texture": {"color": [0.04, 0.02, 0.08], "filament_color": [0.05, 0.04, 0.06]},
           "pistil": {"length": 0.06, "radius": 0.022, "stigma_lobes": 6, "color": [0.3, 0.45, 0.2]},
           "sepals": {"num": 0}, "receptacle": {"branch_curve": 0.4},
           "leaf": {"serrate_mode": true, "saw_pattern": 2, "sawt_num": 8, "saw_height": 0.2}})"},
      {"camellia", "camellia: four layers of round rose-pink petals round a golden boss of stamens",
       R"({"petal": {"length": 0.32, "width": 0.34, "widest_at": 0.7, "tip_sharpness": 0.05, "base_width": 0.3},
           "petals": {"layer_num": 4, "layer_x_num": [5, 6, 7, 8], "layer_x_size": [0.7, 0.85, 0.95, 1.05], "open_angle": 46,
                      "layer_open_step": 13, "central_curve": 0.56, "weight": 10, "radius": 0.03, "delta_radius": 0.008,
                      "delta_angle": 0.45},
           "petal_texture": {"color": [0.85, 0.12, 0.28], "root_mix": 0.1, "contour_weight": 0.92},
           "stamens": {"num": 70}, "stamen": {"tube_length": 1.6, "tube_curve": 0.1},
           "stamen_texture": {"color": [0.95, 0.75, 0.1], "filament_color": [0.95, 0.9, 0.6]},
           "leaf": {"width": 0.22, "length": 0.36, "widest_at": 0.5, "serrate_mode": true, "saw_pattern": 3, "sawt_num": 18, "saw_height": 0.03},
           "leaf_texture": {"color": [0.03, 0.14, 0.03]}, "leaves": {"layer_num": 2, "layer_x_num": [2, 2]}})"},
      {"magnolia", "magnolia: three layers of long cupped white tepals flushed pink at the base",
       R"({"petal": {"length": 0.5, "width": 0.24, "widest_at": 0.62, "tip_sharpness": 0.3, "base_width": 0.3, "wave": 0.0},
           "petals": {"layer_num": 3, "layer_x_num": [3, 3, 3], "layer_x_size": [0.9, 0.95, 1], "open_angle": 40,
                      "layer_open_step": 10, "central_curve": 0.45, "weight": 16, "delta_angle": 1.047},
           "petal_texture": {"color": [0.96, 0.88, 0.92], "root_color": [0.65, 0.1, 0.38], "root_mix": 0.85, "root_width": 0.5,
                             "streak_num": 10, "contour_weight": 0.9},
           "stamens": {"num": 40}, "stamen_texture": {"color": [0.6, 0.2, 0.3]},
           "pistil": {"length": 0.22, "radius": 0.014, "stigma_lobes": 0},
           "sepals": {"num": 0}, "leaves": {"layer_x_num": [0, 0, 0, 0, 0]}, "receptacle": {"branch_length": 0.8, "branch_radius": 0.7}})"},
      {"plumeria", "plumeria: five waxy white petals with yellow hearts, turned like a pinwheel",
       R"({"petal": {"length": 0.4, "width": 0.24, "widest_at": 0.75, "tip_sharpness": 0.0, "base_width": 0.15, "symmetry": false,
                     "jitter": 0.2},
           "petals": {"layer_num": 1, "layer_x_num": [5], "open_angle": 80, "central_curve": 0.62, "weight": -6, "radius": 0.022},
           "petal_texture": {"color": [0.95, 0.93, 0.85], "root_color": [0.95, 0.65, 0.05], "root_mix": 0.95, "root_width": 0.38,
                             "streak_num": 0},
           "stamens": {"num": 0}, "pistil": {"length": 0}, "sepals": {"num": 0},
           "leaf": {"width": 0.18, "length": 0.5, "widest_at": 0.55},
           "leaves": {"layer_x_num": [3], "start_height": 0.7, "rotate_angle": 60}})"},
      {"bud", "a closed tulip-like bud on its stem",
       R"({"flower": {"open": 0}, "petal": {"length": 0.42, "width": 0.28, "widest_at": 0.6, "tip_sharpness": 0.5},
           "petals": {"layer_x_num": [3, 3], "close_angle": 16, "bud_radius": 0.1, "bud_position": 0.5, "weight": 14},
           "petal_texture": {"color": [0.85, 0.25, 0.4], "root_color": [0.3, 0.5, 0.1], "root_mix": 0.6, "root_width": 0.35}})"},
      {"glass-spiral", "surreal: five golden-angle layers of rolled cyan blades and curling stamens",
       R"({"petal": {"length": 0.45, "width": 0.12, "widest_at": 0.3, "tip_sharpness": 1.0, "base_width": 0.2},
           "petals": {"layer_num": 5, "layer_x_num": [5, 8, 13, 13, 13], "layer_x_size": [0.5, 0.7, 0.85, 1, 1.15],
                      "arrangement": 1, "open_angle": 45, "layer_open_step": 12, "central_curve": 0.95, "weight": 26},
           "petal_texture": {"color": [0.05, 0.75, 0.95], "root_color": [0.4, 0.05, 0.9], "root_mix": 0.9, "root_width": 0.5,
                             "streak_num": 20, "max_weight": 1.2},
           "stamens": {"num": 150}, "stamen": {"tube_curve": 1.0, "tube_length": 2.0},
           "stamen_texture": {"color": [0.95, 0.95, 1.0], "filament_color": [0.6, 0.2, 0.95]},
           "receptacle": {"branch_curve": 0.8}, "leaves": {"layer_x_num": [3, 3], "layer_num": 2},
           "leaf_texture": {"color": [0.2, 0.05, 0.35]}})"},
      {"starburst", "surreal: a black star of twenty hooked petals round a green dome, saw-toothed leaves",
       R"({"capitulum": {"enabled": true, "radius": 0.16, "florets": 500, "dome": 1.0,
                         "floret_color": [0.1, 0.9, 0.2], "center_color": [0.9, 0.95, 0.1]},
           "petal": {"length": 0.5, "width": 0.07, "tip_sharpness": 1.0, "widest_at": 0.3},
           "petals": {"layer_num": 1, "layer_x_num": [20], "open_angle": 100, "central_curve": 0.0, "weight": -10},
           "petal_texture": {"color": [0.03, 0.0, 0.05], "root_color": [0.1, 0.95, 0.3], "root_mix": 0.9, "root_width": 0.3},
           "leaf": {"serrate_mode": true, "saw_pattern": 2, "sawt_num": 30, "saw_height": 0.25},
           "leaf_texture": {"color": [0.02, 0.02, 0.02]}, "leaves": {"layer_x_num": [3]}})"},
  };
}

}  // namespace

const std::vector<Preset>& presets() {
  static const std::vector<Preset> list = [] {
    std::vector<Preset> all = first_presets();
    for (Preset& p : second_presets()) all.push_back(std::move(p));
    return all;
  }();
  return list;
}

ParamSet preset_params(const std::string& name) {
  for (const Preset& p : presets())
    if (p.name == name) {
      ParamSet s;
      s.merge_json(p.json, "preset " + name);
      return s;
    }
  std::string known;
  for (const Preset& p : presets()) known += (known.empty() ? "" : ", ") + p.name;
  throw InputError("unknown preset '" + name + "' (known: " + known + ")");
}

}  // namespace anthesis::procedural
