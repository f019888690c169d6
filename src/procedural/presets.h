#pragma once
/// Named parameter sets that a person recognises (lily, tulip, rose, daisy, sunflower, ...).
#include <string>
#include <vector>

#include "procedural/params.h"

namespace anthesis::procedural {

struct Preset {
  std::string name;
  std::string description;
  std::string json;  ///< the parameters that differ from the defaults
};

const std::vector<Preset>& presets();
/// The defaults with the preset applied; throws InputError naming the unknown preset and the
/// known ones.
ParamSet preset_params(const std::string& name);

}  // namespace anthesis::procedural
