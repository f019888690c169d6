#pragma once
/// Private to src/procedural, not a public API (users include procedural/assembly.h): what the
/// stages of the flower generator share. The inputs every stage reads, the petal layers and
/// placements that the sepals, the stamens and the bloom read back, the small helpers of more
/// than one stage, and the closed petal's vein (Fig. 10). The stages live in assembly.cpp (stem, receptacle, florets, sepals,
/// stamens, pistil, leaves and the driver), petal_layers.cpp (the petals) and bloom.cpp (the
/// bloom states of Eq. 2-5 and the animation).
#include <cstdint>
#include <memory>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "core/polyline.h"
#include "core/random.h"
#include "core/types.h"
#include "flower/plant.h"
#include "procedural/params.h"
#include "procedural/sheet.h"

namespace anthesis::procedural::detail {

/// What every stage reads. Each stage forks its own generator from `root` by a fixed key, so
/// that the draws of one stage do not shift those of another.
struct BuildInputs {
  const ParamSet& P;
  core::Random root;
  double u;  ///< metres per unit (flower.scale)
};

/// A layer of identical petals (mesh and texture shared; size, angles and place per petal).
struct PetalLayer {
  core::TriangleMesh closed, open;  ///< in the petal frame: chord along +X
  core::Polyline closed_vein, open_vein;
  std::shared_ptr<const core::Image> texture;
};

struct PetalPlacement {
  int organ = -1;
  int layer = 0;
  double azimuth = 0, close = 0, open = 0;  ///< radians
};

/// The petals as built: their layers and every petal's place, layer by layer.
struct PetalSet {
  std::vector<PetalLayer> layers;
  std::vector<PetalPlacement> petals;
  double rim_r = 0;  ///< petal ring radius of layer 1
};

/// A flower as built by build_flower: the plant, and the petals and sepals the bloom animates.
struct BuiltFlower {
  flower::Plant plant;
  PetalSet petals;
  std::vector<PetalPlacement> sepals;  ///< layer unused
};

// --- helpers of more than one stage (builder.cpp) ---

/// The rotation by `rad` about `axis`.
core::Quat about(const core::Vec3& axis, double rad);

/// Orientation of a sheet on a ring: turn by `azimuth` about the axis (+Y), then open by `open`
/// from it. The sheet's chord (+X) then points outward and up, its upper face (+Y) inward.
core::Quat ring_orientation(double azimuth, double open);

flower::Material material(const core::Vec3& c, double roughness, bool sheet, std::shared_ptr<const core::Image> tex = nullptr);

/// The vein of a petal in the open state: straight at central_curve 0.5, its tip turned by up
/// to 90 degrees toward the lower face (> 0.5) or the upper face (< 0.5).
VeinCurve open_vein(double length, double central_curve);

/// Curvature across a sheet from the weight omega (Fig. 6): omega degrees x 3 of arc at the
/// edge, so omega = 30 rolls the edges by 90 degrees.
double curl_from_weight(double omega, double half_width);

/// The outline parameters of parameter group `group` ("petal", "leaf"), scaled by `size`.
OutlineParams outline(const BuildInputs& in, const char* group, double size);

// The closed petal's vein (Fig. 10): the bud's shape, which the petal layers close on.

/// The vein of a closed petal (Fig. 10), in the axial plane (r outward, h up) from the petal's
/// base at radius `base_r`: it leaves the base at the close angle from the axis, touches the
/// bud's maximum circle (radius `bud_r`) with a vertical tangent at fraction `bud_pos` of its
/// length, and turns in toward the axis at the tip. Two cubic Hermite arcs, scaled in height
/// until the vein has the petal's length.
std::vector<core::Vec2> bud_profile(double length, double base_r, double close, double bud_r, double bud_pos, double tip_frac = 0.12);

/// The bud profile as a vein curve in the petal frame (X along the base-to-tip chord, Y toward
/// the axis), and the chord's angle from the axis (the closed direction d_a of Eq. 3).
VeinCurve bud_vein(const std::vector<core::Vec2>& prof, double& chord_angle);

/// Radial distance of the profile at arc length s.
double profile_radius(const std::vector<core::Vec2>& prof, double s);

// --- the stages ---

/// The whole flower in bloom state x (0 the closed bud, 1 open); assembly.cpp. The petals'
/// stage is declared in petal_layers.h.
BuiltFlower build_flower(const ParamSet& P, uint64_t seed, double x);

/// Eq. 3-4: the rotation of a petal or sepal in bloom state x; bloom.cpp.
core::Quat ring_rotation(const PetalPlacement& pl, double x);

/// Puts every petal in the state x (0 closed, 1 open): vertices by Eq. 2, direction by Eq. 3;
/// bloom.cpp.
void pose_petals(const PetalSet& set, double x, flower::Plant& plant);

}  // namespace anthesis::procedural::detail
