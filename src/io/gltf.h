#pragma once
/// glTF 2.0 (.gltf with embedded buffers, .glb) writer and reader for plants.
/// One node per organ named `kind.index` (`petal.3`), the organ tree as the node tree, PBR
/// materials (double-sided for sheets), normals, UVs, vertex colours, embedded PNG textures.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "flower/plant.h"
#include "flower/scene.h"

namespace anthesis::io {

struct GltfWriteOptions {
  bool binary = true;       ///< GLB when true, .gltf JSON with data URIs when false
  bool write_extras = true; ///< organ kind and attributes in node extras ("anthesis")
  /// Encodes a texture as PNG; empty: core::encode_png. A caller writing many similar plants
  /// (the studio's live preview) passes one that keeps the bytes of textures seen before.
  std::function<std::vector<uint8_t>(const core::Image&)> encode_png = {};
};

/// The file's bytes. Throws InputError when the plant is invalid (Plant::check).
std::vector<uint8_t> gltf_bytes(const flower::Plant& plant, const GltfWriteOptions& opt = {});
/// Writes .glb or .gltf (chosen by the extension) atomically.
void write_gltf(const flower::Plant& plant, const std::string& path);

/// A flower as levels of detail for engines (MSFT_lod): each level's organ tree under a node
/// named as its plant; the first (full) level's node is the scene's and lists the others in
/// MSFT_lod's ids, with `coverage` (one a level, decreasing: the least fraction of the screen's
/// height the flower spans for that level to be drawn; 0 last draws the coarsest at any size)
/// as its MSFT_screencoverage extras. The extension is used, not required: a viewer without it
/// draws the full flower, and an engine picking levels itself finds each by its node's name.
/// Each level's animations target its own nodes. Throws InputError on mismatched lists.
std::vector<uint8_t> lod_gltf_bytes(const std::vector<flower::Plant>& levels, const std::vector<double>& coverage,
                                    const GltfWriteOptions& opt = {});
void write_lod_gltf(const std::vector<flower::Plant>& levels, const std::vector<double>& coverage, const std::string& path);

/// A scene of many plants (a garden): each prototype becomes one glTF mesh with a primitive a
/// material (its organs merged in the prototype's frame). With `instancing`, each prototype is
/// one node carrying EXT_mesh_gpu_instancing (its instances' translations, rotations and, where
/// any is not 1, scales, in the scene's order), so an engine draws a prototype's instances in
/// one call a primitive; the extension is used, not required, so a viewer without it draws each
/// prototype once. Without: a node an instance, named as the instance.
std::vector<uint8_t> scene_gltf_bytes(const flower::Scene& scene, bool binary = true, bool instancing = true);
void write_scene_gltf(const flower::Scene& scene, const std::string& path, bool instancing = true);

/// Reads a .glb or .gltf; organs from nodes with meshes, kinds from the node names
/// (`petal.3`) or extras, else OrganKind::Other. Throws FormatError on a malformed file.
flower::Plant read_gltf(const std::string& path);
flower::Plant gltf_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what = "model.glb",
                              const std::string& base_dir = "");

}  // namespace anthesis::io
