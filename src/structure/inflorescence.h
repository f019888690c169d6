#pragma once
/// Inflorescence diagrams after paper 002 (Section "Inflorescences modeling", Fig. 2-3): how
/// flowers sit on a stem. Four basic patterns (raceme, umbel, dichasium, drepanium) with the 11
/// parameters of Fig. 3a, per-branch edits, compound inflorescences by engrafting one diagram
/// onto a branch of another, the common derived types, and the nine editing gestures of Fig. 3b
/// as operations that keep the constraints. A diagram lays out as straight axes (stem and
/// branches) and spheres (flowers), as the paper draws it.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace anthesis::structure {

using core::Vec3;

enum class InflorescenceType {
  Raceme,     ///< branches one above the other along the stem (Hb + i Hd), rotated by alpha_r
  Umbel,      ///< all branches from the top of the stem
  Dichasium,  ///< cyme: a terminal flower and two opposite branches at each node, N levels deep
  Drepanium,  ///< cyme: one branch a node, all to the same side (a sickle), N levels deep
};

std::string_view inflorescence_type_name(InflorescenceType type);
std::optional<InflorescenceType> inflorescence_type_from_name(std::string_view name);
bool is_cyme(InflorescenceType type);

/// The 11 parameters of Fig. 3a. Lengths in metres, angles in degrees. Values of an engrafted
/// diagram are in its own frame; engrafting scales its stem to the branch it replaces.
struct InflorescenceParams {
  Vec3 root = Vec3::Zero();      ///< P0: stem root position
  double stem_height = 0.30;     ///< Hs: stem length, > 0
  double base_length = 0.10;     ///< Hb: stem root to the first branch root, > 0
  double internode = 0.03;       ///< Hd: between neighbouring branch roots, > 0
  double branch_length = 0.05;   ///< Lb: length of the first branch, >= 0 (0 sessile, a spike)
  double down_angle = 50.0;      ///< alpha_v: between a branch and its parent axis, [0, 180]
  double rotation_angle = 137.5; ///< alpha_r: turn about the parent axis from branch to branch
  double flower_size = 0.015;    ///< Rb: radius of the first branch's flower, > 0
  double length_ratio = 0.92;    ///< rL: branch length over its neighbour's (paper: usually rL = rR)
  double size_ratio = 0.95;      ///< rR: flower size over its neighbour's
  int degree = 7;                ///< N: branches (raceme, umbel) or branching levels (cymes)
};

/// Values one branch (component) overrides; the others follow the diagram's parameters.
struct BranchEdit {
  std::optional<double> branch_length;   ///< m
  std::optional<double> down_angle;      ///< degrees
  std::optional<double> rotation_angle;  ///< degrees, absolute azimuth about the parent axis
  std::optional<double> flower_size;     ///< m
  bool empty() const { return !branch_length && !down_angle && !rotation_angle && !flower_size; }
};

struct Graft;

struct InflorescenceDiagram {
  InflorescenceType type = InflorescenceType::Raceme;
  InflorescenceParams params;
  /// Raceme and umbel: a flower at the stem tip too (cymes always end in one).
  bool terminal_flower = false;
  /// Per-branch overrides: (branch index, edit), indices as branch_count() numbers them.
  std::vector<std::pair<int, BranchEdit>> edits;
  /// Diagrams engrafted onto branches: each replaces its branch and that branch's flower.
  std::vector<Graft> grafts;
};

/// One diagram engrafted onto a branch of another (Fig. 2): its stem takes the branch's root,
/// direction and length; everything else follows by that similarity.
struct Graft {
  int branch = 0;
  InflorescenceDiagram diagram;
};

/// Branches of one diagram level (grafts not counted): N for raceme, umbel and drepanium,
/// 2 + 4 + ... + 2^N for a dichasium. Branch order: raceme from the bottom up, umbel by turn,
/// cymes level by level.
int branch_count(const InflorescenceDiagram& d);

/// Throws InputError naming the first violated constraint, with the diagram's path (e.g.
/// "b3/": the diagram engrafted on branch 3): Hb > 0, Hd > 0, a raceme's last branch root
/// within the stem (Hb + (N-1) Hd <= Hs; umbels and cymes branch at the stem tip), finite values and the ranges in InflorescenceParams, edits and
/// grafts on existing branches, at most one graft a branch, and at most 100,000 flowers.
void check(const InflorescenceDiagram& d);

/// A straight axis of the diagram: the stem or a branch (a line segment in Fig. 2).
struct DiagramAxis {
  std::string id;      ///< "stem", "b3", "b3/b1" (branch 1 of the diagram on branch 3)
  int parent = -1;     ///< index into InflorescenceLayout::axes, -1 for the main stem
  Vec3 start, end;     ///< metres
  Vec3 side;           ///< unit, perpendicular to the axis: the reference of azimuths
  int depth = 0;       ///< graft depth (0 main diagram)
  bool is_stem = true; ///< the stem of a diagram (main or engrafted), else a branch
  double length() const { return (end - start).norm(); }
  Vec3 direction() const;
};

/// A flower of the diagram (a sphere in Fig. 2), at the tip of its axis.
struct DiagramFlower {
  std::string id;  ///< the id of its axis
  int axis = 0;    ///< index into InflorescenceLayout::axes
  Vec3 base;       ///< where the flower sits (its axis' end), metres
  Vec3 direction;  ///< unit: the way the flower faces (its axis' direction)
  Vec3 side;       ///< unit, perpendicular to direction
  double size = 0; ///< radius, metres
};

struct InflorescenceLayout {
  std::vector<DiagramAxis> axes;
  std::vector<DiagramFlower> flowers;
  int find_axis(std::string_view id) const;  ///< -1 when absent
};

/// Lays the diagram out (after check()).
InflorescenceLayout layout(const InflorescenceDiagram& d);

/// The similarity that engrafting applies to `child` on `branch` of `parent`: child frame ->
/// parent frame, as x -> scale * R * (x - child.root) + t. Returned as a 4x4 matrix.
core::Mat4 graft_transform(const InflorescenceDiagram& parent, int branch, const InflorescenceDiagram& child);

/// Engrafts `child` onto `branch` of the diagram at `level` (a path like "" or "b3/") and
/// returns the result; throws InputError when the branch does not exist or already has one.
InflorescenceDiagram engraft(const InflorescenceDiagram& d, const std::string& level, int branch,
                             const InflorescenceDiagram& child);

/// The basic and derived types: raceme, umbel, dichasium, drepanium, spike, corymb, panicle,
/// compound-raceme, compound-umbel, cincinnus, raceme-of-umbels, drepanium-of-dichasia.
InflorescenceDiagram named_inflorescence(std::string_view name);
std::vector<std::string> inflorescence_names();
/// The type the diagram is, by the names above: a raceme whose branches are all sessile is a
/// spike, one whose flowers reach one height a corymb, a raceme of racemes shrinking upward a
/// panicle; other compounds "BASE-of-CHILDREN" ("raceme-of-umbels").
std::string derived_type_name(const InflorescenceDiagram& d);

// ---- Editing (Fig. 3b). Each returns the edited diagram, or throws InputError naming the
// ---- broken constraint and leaves the input as it was.

/// Where an edit applies: a whole diagram level with every diagram engrafted below it, or one
/// branch (component) of that level.
struct EditTarget {
  std::string level;  ///< "" the whole inflorescence, "b3/" the sub-level on branch 3, ...
  int branch = -1;    ///< >= 0: only this branch (Lb, alpha_v, alpha_r, Rb)
};

/// Parameters by their paper names: P0 is not settable here (gestures A and B move it), the
/// others are Hs, Hb, Hd, Lb, av, ar, Rb, rL, rR, N (also stem_height, base_length, ...).
InflorescenceDiagram set_parameter(const InflorescenceDiagram& d, const EditTarget& where, std::string_view name,
                                   double value);

/// Gesture A: moves the stem bottom up by dy (m): P0.y += dy and Hb -= dy, branches stay.
InflorescenceDiagram move_stem_bottom(const InflorescenceDiagram& d, double dy);
/// Gesture B: translates the whole diagram (P0 += offset).
InflorescenceDiagram translate(const InflorescenceDiagram& d, const Vec3& offset);
/// Gesture F: drags the flower of branch `branch` of the diagram at `level` to `point`
/// (main-diagram frame): that branch's length and down angle become those that reach it. With
/// `whole_level`, the level's Lb and alpha_v are set instead, so that every branch follows.
InflorescenceDiagram drag_flower(const InflorescenceDiagram& d, const std::string& level, int branch, const Vec3& point,
                                 bool whole_level = false);

/// The diagram at `level` ("" the main one); throws InputError when there is none.
const InflorescenceDiagram& diagram_at(const InflorescenceDiagram& d, const std::string& level);

/// JSON: {"type", "P0": [x,y,z], "Hs", "Hb", "Hd", "Lb", "av", "ar", "Rb", "rL", "rR", "N",
/// "terminal_flower", "edits": [{"branch", "Lb", "av", "ar", "Rb"}], "grafts": [{"branch",
/// "diagram": {...}}]}, or {"preset": "panicle", ...overrides}. Unknown keys are errors.
InflorescenceDiagram inflorescence_from_json(const std::string& text, const std::string& what = "inflorescence");
std::string inflorescence_to_json(const InflorescenceDiagram& d);

}  // namespace anthesis::structure
