#pragma once
/// The floral diagram after paper 002 (Section "Individual flower modeling", Fig. 5): rings
/// (whorls) of petals or calyx and of stamens, five parameters each (distance from the centre,
/// size, rotation, down angle, count), and the pistil (centre, size): 12 parameters for the
/// paper's one perianth ring and one stamen ring. More rings (a calyx under the corolla, a
/// second stamen ring) are allowed. The editing gestures A-I of Fig. 5b are operations here.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "flower/organ.h"

namespace anthesis::structure {

/// One element's overrides within its ring.
struct WhorlEdit {
  std::optional<double> distance;  ///< m
  std::optional<double> size;      ///< m
  std::optional<double> rotation;  ///< degrees, absolute azimuth
  std::optional<double> down_angle;///< degrees
};

struct Whorl {
  flower::OrganKind kind = flower::OrganKind::Petal;  ///< Petal, Sepal or Stamen
  double distance = 0.003;   ///< m, from the flower centre to each element's base, >= 0
  double size = 0.03;        ///< m, element length base to tip, > 0
  double rotation = 0.0;     ///< degrees, azimuth of the first element about the flower axis
  double down_angle = -25.0; ///< degrees below the horizontal, [-90, 90] (negative: rising)
  int count = 6;             ///< elements, evenly spaced, [1, 200]
  std::vector<std::pair<int, WhorlEdit>> edits;  ///< by element index
};

struct FloralDiagram {
  /// Default: the paper's Fig. 5a with six perianth members; six stamens in between.
  std::vector<Whorl> whorls = {
      Whorl{flower::OrganKind::Petal, 0.003, 0.03, 0.0, -25.0, 6, {}},
      Whorl{flower::OrganKind::Stamen, 0.0018, 0.014, 30.0, -62.0, 6, {}},
  };
  core::Vec2 pistil_center = core::Vec2::Zero();  ///< m, (x, z): the diagram centre, rings about it
  double pistil_size = 0.014;                       ///< m, pistil height, > 0
};

/// Throws InputError naming the first bad value (e.g. "whorls[1].count = 0 is outside [1, 200]").
void check(const FloralDiagram& d);

/// One element placed by the diagram, in the flower's frame (+Y the flower axis, the
/// receptacle plane y = 0).
struct FloralSite {
  flower::OrganKind kind;  ///< Petal, Sepal, Stamen or Pistil
  int whorl = -1;          ///< -1 for the pistil
  int index = 0;           ///< within the ring
  core::Vec3 base;         ///< m
  core::Vec3 direction;    ///< unit, base to tip
  core::Vec3 normal;       ///< unit, perpendicular to direction: a sheet's upper side
  double size = 0;         ///< m
};

/// Every element, rings in order, then the pistil.
std::vector<FloralSite> layout(const FloralDiagram& d);

/// Floral parameters: distance, size, rotation, down_angle, count (of a ring) and
/// pistil_size; pistil_center is moved by move_center.
enum class FloralParam { Distance, Size, Rotation, DownAngle, Count, PistilSize };
std::optional<FloralParam> floral_param_from_name(std::string_view name);

/// Gestures A, B, C, F, G, H, I (and E with FloralParam::PistilSize): sets `param` of ring
/// `whorl` (or of its element `element` when >= 0); throws InputError on a bad value or index
/// and leaves the input as it was.
FloralDiagram set_parameter(const FloralDiagram& d, int whorl, int element, FloralParam param, double value);
/// Gesture D: translates the whole flower diagram: its centre, where the pistil stands and
/// about which every ring lies.
FloralDiagram move_center(const FloralDiagram& d, const core::Vec2& offset);
/// Index of the first ring of `kind`, or -1.
int find_whorl(const FloralDiagram& d, flower::OrganKind kind);

/// JSON: {"whorls": [{"kind", "distance", "size", "rotation", "down_angle", "count",
/// "edits": [{"index", ...}]}], "pistil": {"center": [x, z], "size"}}.
FloralDiagram floral_from_json(const std::string& text, const std::string& what = "floral diagram");
std::string floral_to_json(const FloralDiagram& d);

}  // namespace anthesis::structure
