#pragma once
/// 3MF, the printing format that carries units and colours: one mesh object, its triangles
/// coloured by base materials (one per organ kind, so slicers and multi-material printers show
/// petals, leaves and stem apart).
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "flower/plant.h"

namespace anthesis::io {

/// Named display colours of a 3MF (a base material group), and each triangle's.
struct ThreeMfMaterials {
  std::vector<std::string> names;
  std::vector<core::Vec3> colours;      ///< sRGB in [0,1]
  std::vector<int> triangle_material;   ///< one per triangle, an index into names; empty: no colours
  bool empty() const { return names.empty(); }
};

/// The 3MF package (a zip of XML parts) of one mesh in `unit` (3MF's names: "millimeter", ...).
/// Throws InputError when `materials` does not give every triangle one of its materials.
std::vector<uint8_t> threemf_bytes(const core::TriangleMesh& mesh, const std::string& name = "anthesis",
                                   const ThreeMfMaterials& materials = {}, const std::string& unit = "millimeter");
/// Writes it atomically (temporary file, then rename).
void write_3mf(const core::TriangleMesh& mesh, const std::string& path, const std::string& name = "anthesis",
               const ThreeMfMaterials& materials = {}, const std::string& unit = "millimeter");

/// 3MF's name of a unit given in metres ("millimeter" for 0.001); "millimeter" for one 3MF lacks.
std::string unit_name_3mf(double metres_per_unit);
/// For each triangle of plant.merged_mesh(), the organ it comes from.
std::vector<int> organ_of_merged_triangles(const flower::Plant& plant);
/// One material per organ kind that owns a triangle, named by the kind ("petal"), coloured by
/// the mean of its organs' colours (base colour times the texture's mean), in kind order.
ThreeMfMaterials organ_materials(const flower::Plant& plant, const std::vector<int>& triangle_organ);

struct ThreeMf {
  core::TriangleMesh mesh;  ///< every build item's mesh, placed by its transform, appended, in the unit
  std::string unit;         ///< "millimeter", "micron", "centimeter", "inch", "foot" or "meter"
  int objects = 0;          ///< build items read
  ThreeMfMaterials materials;  ///< the first base material group, with each triangle's (-1: none)
};
/// Reads what a 3MF package builds; throws FormatError naming `what` when it is not a package or
/// builds a components object (assemblies are not read).
ThreeMf threemf_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what = "3MF");
ThreeMf read_3mf(const std::string& path);

}  // namespace anthesis::io
