#pragma once
/// JSON form of a Plant ("anthesis.plant", schema version 1): organs with inline meshes,
/// textures as base64 PNG. Lossless for everything a Plant holds (doubles round-trip exactly).
#include <string>

#include "flower/plant.h"

namespace anthesis::flower {

inline constexpr int kPlantSchemaVersion = 1;

std::string plant_to_json(const Plant& plant, bool pretty = false);
/// Parses and validates; throws FormatError naming the JSON path of the first problem
/// (`organs[3].mesh.triangles[12] = 999 is out of range [0, 120)`). `what` names the source.
Plant plant_from_json(const std::string& text, const std::string& what = "plant.json");

void write_plant_json(const Plant& plant, const std::string& path);
Plant read_plant_json(const std::string& path);

}  // namespace anthesis::flower
