#pragma once
/// An organ of a flower: its kind, mesh, skeleton, material, place in the organ tree.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "core/polyline.h"
#include "core/transform.h"

namespace anthesis::flower {

using core::Vec3;
using core::Vec4;

enum class OrganKind { Stem, Receptacle, Pistil, Stamen, Petal, Sepal, Leaf, Bract, Other };

/// Every kind, in declaration order.
inline constexpr OrganKind kAllOrganKinds[] = {OrganKind::Stem,  OrganKind::Receptacle, OrganKind::Pistil,
                                               OrganKind::Stamen, OrganKind::Petal,     OrganKind::Sepal,
                                               OrganKind::Leaf,  OrganKind::Bract,      OrganKind::Other};

/// "stem", "receptacle", ... ("other" is a part of unknown kind read from a foreign file).
std::string_view organ_kind_name(OrganKind kind);
/// The kind named `name`; std::nullopt when it is none.
std::optional<OrganKind> organ_kind_from_name(std::string_view name);
/// The kind a part's name in a foreign file suggests, case-insensitively: a kind's name, or a
/// botanical synonym in it ("Leaf.003", "stalk", "Tepal_2", "anther", "calyx"); std::nullopt
/// when it suggests none ("Pot", "Flower.001").
std::optional<OrganKind> organ_kind_guess(std::string_view name);
/// Sheets (petal, sepal, leaf, bract) are open surfaces seen from both sides.
bool is_sheet(OrganKind kind);

/// PBR metallic-roughness material, as glTF holds it.
struct Material {
  Vec4 base_color = Vec4(0.8, 0.8, 0.8, 1.0);  ///< linear RGBA in [0,1]
  double metallic = 0.0;                        ///< [0,1]
  double roughness = 0.6;                       ///< [0,1]
  bool double_sided = false;                    ///< true for sheets
  /// Base colour texture (sRGB), multiplied by base_color; shared between organs that use it.
  std::shared_ptr<const core::Image> texture;
  /// Tangent-space normal texture (linear, +Z out of the surface, +X along u, +Y along -v as
  /// glTF), or none.
  std::shared_ptr<const core::Image> normal_texture;
  /// > 0: the surface is cut where the texture's alpha falls below it (glTF alphaMode MASK;
  /// impostor cards); 0: opaque, or blended when base_color's alpha is below 1.
  double alpha_cutoff = 0.0;

  bool operator==(const Material& o) const {
    return base_color == o.base_color && metallic == o.metallic && roughness == o.roughness &&
           double_sided == o.double_sided && texture == o.texture && normal_texture == o.normal_texture &&
           alpha_cutoff == o.alpha_cutoff;
  }
};

/// Free-form organ attributes (the parameters that made it, measurements, provenance).
using AttributeValue = std::variant<bool, double, std::string, std::vector<double>>;
using Attributes = std::map<std::string, AttributeValue>;

/// A blend shape: per-vertex offsets added to the mesh times the target's weight.
struct MorphTarget {
  std::string name;
  std::vector<Vec3> positions;  ///< deltas, one a vertex
  std::vector<Vec3> normals;    ///< deltas, one a vertex, or empty
  bool operator==(const MorphTarget& o) const { return name == o.name && positions == o.positions && normals == o.normals; }
};

struct Organ {
  OrganKind kind = OrganKind::Other;
  core::TriangleMesh mesh;                 ///< in the organ's own frame
  std::vector<MorphTarget> morph_targets;  ///< blend shapes of the mesh (e.g. closed -> open)
  std::vector<double> morph_weights;       ///< rest weights, one a target
  std::optional<core::Polyline> skeleton;  ///< shaft axis or central vein, organ frame
  Material material;
  int parent = -1;                         ///< index into Plant::organs, -1 for a root
  core::Transform local;                   ///< organ frame -> parent frame
  Attributes attributes;
};

}  // namespace anthesis::flower
