#pragma once
/// The one concrete mesh type of Anthesis: an indexed triangle mesh with optional attributes.
#include <array>
#include <cstdint>
#include <vector>

#include "core/types.h"

namespace anthesis::core {

using Triangle = std::array<int, 3>;

/// Axis-aligned box; empty until a point is added.
struct Bounds {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());

  bool empty() const { return !(min.x() <= max.x()); }
  void add(const Vec3& p);
  void add(const Bounds& b);
  Vec3 extent() const { return empty() ? Vec3::Zero() : Vec3(max - min); }
  Vec3 center() const { return empty() ? Vec3::Zero() : Vec3(0.5 * (min + max)); }
  double diagonal() const { return extent().norm(); }
  double max_extent() const { return extent().maxCoeff(); }
};

/// Indexed triangles. Attribute arrays are either empty or have one entry per vertex.
/// UVs follow glTF: u to the right, v downwards from the top row of the image.
struct TriangleMesh {
  std::vector<Vec3> positions;   ///< metres
  std::vector<Vec3> normals;     ///< unit vectors, or empty
  std::vector<Vec2> uvs;         ///< texture coordinates, or empty
  std::vector<Vec4> colors;      ///< linear RGBA in [0,1], or empty
  std::vector<Triangle> triangles;

  int vertex_count() const { return static_cast<int>(positions.size()); }
  int triangle_count() const { return static_cast<int>(triangles.size()); }
  bool empty() const { return triangles.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_uvs() const { return !uvs.empty(); }
  bool has_colors() const { return !colors.empty(); }

  /// Adds a vertex and returns its index; attributes stay in step only if given for all.
  int add_vertex(const Vec3& p);
  void add_triangle(int a, int b, int c) { triangles.push_back({a, b, c}); }

  /// Area-weighted vertex normals (angle-independent); isolated vertices get +Y.
  void compute_normals();
  /// glTF tangents for normal textures (needs normals and UVs): xyz along increasing u,
  /// orthogonal to the normal, w = +1 or -1 so that cross(normal, xyz) * w points toward the
  /// top of the texture (decreasing v), as glTF's normal textures have +Y up. Accumulated
  /// over the triangles about each vertex; a vertex without a usable UV gradient gets any
  /// unit vector orthogonal to its normal.
  std::vector<Vec4> tangents() const;
  Bounds bounds() const;
  /// Applies an affine map to positions and its inverse transpose to normals.
  void transform(const Mat4& m);
  /// Appends another mesh; an attribute present in only one of them is filled with a default
  /// (normal +Y, uv 0, colour white) so that every array keeps one entry per vertex.
  void append(const TriangleMesh& other);
  /// Flips every triangle (and the normals).
  void flip_orientation();
  /// Surface area, m^2.
  double area() const;
  /// Signed enclosed volume by the divergence theorem, m^3; meaningful for closed meshes,
  /// positive when the triangles face outward.
  double volume() const;
  /// Area of one triangle.
  double triangle_area(int t) const;
  Vec3 triangle_normal(int t) const;  ///< unit, or zero when degenerate

  /// Throws InputError naming the first problem: attribute sizes, indices out of range,
  /// non-finite values. `what` names the mesh in the message.
  void check(const char* what = "mesh") const;

  /// Merges vertices with exactly equal positions (attributes of the first kept); returns the
  /// number of vertices removed. Used for STL and for topology, where UV seams are not edges.
  int weld_exact();
  /// Removes vertices no triangle uses; the others keep their order.
  void remove_unused_vertices();
};

}  // namespace anthesis::core
