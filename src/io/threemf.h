#pragma once
/// 3MF, the printing format that carries units: one mesh object in millimetres.
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace anthesis::io {

/// The 3MF package (a zip of XML parts) of one mesh whose coordinates are millimetres.
std::vector<uint8_t> threemf_bytes(const core::TriangleMesh& mesh, const std::string& name = "anthesis");
/// Writes it atomically (temporary file, then rename).
void write_3mf(const core::TriangleMesh& mesh, const std::string& path, const std::string& name = "anthesis");

struct ThreeMf {
  core::TriangleMesh mesh;  ///< every build item's mesh, placed by its transform, appended, in the unit
  std::string unit;         ///< "millimeter", "micron", "centimeter", "inch", "foot" or "meter"
  int objects = 0;          ///< build items read
};
/// Reads what a 3MF package builds; throws FormatError naming `what` when it is not a package or
/// builds a components object (assemblies are not read).
ThreeMf threemf_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what = "3MF");
ThreeMf read_3mf(const std::string& path);

}  // namespace anthesis::io
