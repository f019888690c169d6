#pragma once
/// Organs built from strokes after paper 002 (Fig. 4 and 6, after Ijiri et al. 2005). A stroke
/// is a 2D polyline in a view plane with the view's transform, as a sketching UI sends it:
/// stem and branch, a circle swept along one stroke; pistil and receptacle, a surface of
/// revolution from two silhouette strokes; stamen, a filament swept along a stroke and an
/// anther inflated from a closed stroke (Teddy, Igarashi et al. 1999); petal and calyx, a
/// B-spline surface between two boundary strokes whose central vein is the iso-curve u = 0.5.
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/polyline.h"
#include "core/types.h"
#include "flower/organ.h"

namespace anthesis::structure {

/// A view plane: stroke point (x, y) is the world point matrix * (x * units, y * units, 0, 1);
/// the plane's normal (matrix column 2) points toward the viewer.
struct View {
  core::Mat4 matrix = core::Mat4::Identity();  ///< view plane -> world, rigid
  double units = 0.001;                        ///< metres a stroke unit (default millimetres)
};

/// True when `m` is a rotation (no reflection) and a translation, with bottom row (0, 0, 0, 1).
bool is_rigid(const core::Mat4& m);

struct Stroke {
  std::vector<core::Vec2> points;
  View view;
};

/// The strokes of one component and the few values its gestures set.
struct ComponentSketch {
  flower::OrganKind kind = flower::OrganKind::Petal;
  std::string name;               ///< optional, for messages and the organ attributes
  /// stem: [axis]; pistil, receptacle: [left silhouette, right silhouette], bottom to top;
  /// stamen: [filament, closed anther outline]; petal, sepal: [left boundary, right boundary],
  /// base to tip.
  std::vector<Stroke> strokes;
  double radius_bottom = 0.0;     ///< m, stem and filament; 0: from the strokes' bounding box
  double radius_top = 0.0;        ///< m; 0: 0.6 of the bottom radius
  double cup = 0.0;               ///< petal: bulge out of the view plane at u = 0.5, over the width
  double inflation = 1.0;         ///< anther: thickness over Teddy's round section, (0, 4]
  std::optional<core::Vec4> color;///< linear RGBA; default by kind
};

/// A geometric component in its canonical frame, ready to be mapped onto a diagram. Shafts
/// (stem, pistil, receptacle, stamen) start at the origin and run along +Y; sheets (petal,
/// sepal) start at the origin with the vein along +X and the upper side facing +Y.
struct Component {
  flower::OrganKind kind = flower::OrganKind::Petal;
  std::string name;
  core::TriangleMesh mesh;   ///< sheets open (one boundary loop), the others closed
  core::Polyline skeleton;   ///< shaft axis or central vein
  double length = 0.0;       ///< m, base to tip along the main axis: what mapping scales
  flower::Material material;
};

/// The colour and finish a component of `kind` gets unless its sketch names one.
flower::Material default_material(flower::OrganKind kind);

/// Builds the component; throws InputError naming the component and stroke when the strokes
/// are too few, degenerate (a zero-length stroke, an outline that crosses itself), not finite.
Component build_component(const ComponentSketch& sketch);

/// Teddy-style inflation of a closed outline in the plane: a constrained Delaunay mesh of the
/// inside, each vertex lifted to sqrt(d (2w - d)) (d its distance to the outline, w the
/// distance at the chordal axis it climbs to), so sections across the spine are round; a top
/// and a mirrored bottom sewn along the outline. Closed, manifold, facing outward; z is the
/// thickness direction. `ratio` scales the height.
core::TriangleMesh inflate_outline(const std::vector<core::Vec2>& outline, double ratio = 1.0, int boundary_points = 48);

}  // namespace anthesis::structure
