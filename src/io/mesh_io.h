#pragma once
/// Meshes and plants in and out by file extension: .glb .gltf .obj .ply .stl .3mf (read) .json (plant).
#include <string>

#include "core/mesh.h"
#include "flower/plant.h"
#include "io/frame.h"

namespace anthesis::io {

/// OBJ with an MTL beside it (and PNG textures), one object per organ named `kind.index`.
void write_obj(const flower::Plant& plant, const std::string& path);
/// Binary little-endian PLY of the merged plant, with normals, UVs and colours.
void write_ply(const core::TriangleMesh& mesh, const std::string& path);
/// Binary STL (float32 facets with normals).
void write_stl(const core::TriangleMesh& mesh, const std::string& path);

/// OBJ: one organ per object or group (kind from the name when it is `kind.index`).
flower::Plant read_obj(const std::string& path);
/// PLY (ascii, binary little or big endian): vertices with optional normals, UVs and colours;
/// polygon faces are fanned into triangles. A file without faces gives an empty mesh.
core::TriangleMesh read_ply(const std::string& path);
core::TriangleMesh ply_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what);
/// STL (binary or ascii); identical vertex positions are welded.
core::TriangleMesh read_stl(const std::string& path);
core::TriangleMesh stl_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what);

/// Any supported file as a plant in Anthesis's frame (metres, +Y up). PLY, STL and 3MF give a
/// single organ of kind Other. The file's unit and up axis are `frame`'s, else the format's
/// (frame.h): STL is millimetres +Z up, 3MF its declared unit +Z up, the rest metres +Y up.
flower::Plant read_plant(const std::string& path, const FileFrame& frame = {});
/// Any supported file as one mesh in plant coordinates. Throws FormatError on a file without
/// triangles when `require_triangles`.
core::TriangleMesh read_mesh(const std::string& path, bool require_triangles = true, const FileFrame& frame = {});
/// Writes a plant in the format the extension names (.glb .gltf .obj .ply .stl .3mf .json), in
/// `frame` or the format's own: STL and 3MF in millimetres, +Z up, the lowest point at z = 0,
/// the 3MF with one colour per organ kind. glTF and plant JSON are metres +Y up by definition;
/// another frame for them is refused.
void write_plant(const flower::Plant& plant, const std::string& path, const FileFrame& frame = {});

}  // namespace anthesis::io
