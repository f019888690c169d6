#pragma once
/// Sheet components (petals, sepals, leaves) after paper 004, Section 3.1: two boundary curves
/// on a plane from control points drawn inside a feasible region, smoothed by B-spline
/// sampling; optional serration by a tooth pattern; a central vein from head to tail; a
/// refined constrained Delaunay triangulation; then a 3D shape by linear blend skinning along
/// a vein curve, with the curvature weight omega (Fig. 6).
#include <array>
#include <functional>
#include <vector>

#include "core/mesh.h"
#include "core/polyline.h"
#include "core/random.h"

namespace anthesis::procedural {

struct OutlineParams {
  double length = 0.04;        ///< m, base to tip along the vein
  double width = 0.025;        ///< m, at the widest point
  int control_points = 5;      ///< boundary control points a side, [3, 10] (Fig. 2a)
  bool symmetric = true;       ///< the two sides share their control points (Fig. 2d/e)
  double widest_at = 0.6;      ///< where along the vein it is widest, fraction (0.1, 0.9)
  double base_width = 0.12;    ///< width at the base over the width, [0, 1)
  double tip_sharpness = 0.5;  ///< 0 a round tip, 1 a pointed one
  double jitter = 0.08;        ///< control points move this fraction within the feasible region
  bool serrate = false;        ///< teeth on the edges (Fig. 3)
  int teeth = 12;              ///< teeth on each edge, evenly spaced
  double tooth_height = 0.08;  ///< over the width
  int tooth_pattern = 0;       ///< 0 sharp, 1 round, 2 double, 3 crenate (unit-region patterns)
};

/// Checks every field; throws InputError naming `what`.field and its range.
void check_outline_params(const OutlineParams& p, const char* what);

/// Half-widths on the two sides of the vein as functions of the distance along it.
struct SheetOutline {
  double length = 0.0;
  std::vector<double> x;      ///< samples along the vein, 0 .. length
  std::vector<double> right;  ///< half-width on the +Z side
  std::vector<double> left;   ///< half-width on the -Z side
  double right_at(double xq) const;
  double left_at(double xq) const;
  double area() const;        ///< m^2, of the smooth outline (without teeth)
  double max_width() const;   ///< widest left + right
  /// Limits the half-widths (e.g. so that neighbouring petals keep an interval).
  void clamp(const std::function<double(double x)>& max_half_width);
};

SheetOutline sheet_outline(const OutlineParams& p, core::Random& rng);

/// The flat, triangulated sheet: X along the vein, Z across; the vein vertices lie on Z = 0.
struct FlatSheet {
  double length = 0.0;
  double width = 0.0;             ///< widest, for UVs
  std::vector<core::Vec2> points; ///< (x, z)
  std::vector<core::Triangle> triangles;  ///< facing +Y once lifted to 3D
  std::vector<int> vein;          ///< vertex indices on the vein, by increasing x
  std::vector<bool> on_boundary;  ///< per vertex
};

/// Polygon of the outline (with teeth when asked), meshed with the vein as a constraint.
FlatSheet mesh_sheet(const SheetOutline& outline, const OutlineParams& p, double max_edge);
/// The points mesh_sheet starts from (the outline polygon and the vein), without triangles:
/// posed like a sheet, it shows where the sheet's edge and vein go at a fraction of the cost
/// of meshing, for searches that end with a real mesh.
FlatSheet sheet_probe(const SheetOutline& outline, const OutlineParams& p, double max_edge);

/// The sheet narrowed across its vein without meshing it again: each point's z times the
/// factor at its x, factors given at the outline's stations `x` (linear between, constant
/// beyond). The vein, the triangles, the boundary and the UV width stay (a caller whose outline
/// narrowed with the sheet sets the width of that outline, as mesh_sheet would).
FlatSheet narrowed(const FlatSheet& sheet, const std::vector<double>& x, const std::vector<double>& factor);

/// Algorithm 1 of paper 004: for each vertex the three nearest vein vertices and the weights
/// Distance_i / sum(Distance) * omega (vein vertices get their own index with weight omega).
struct Rigging {
  std::vector<std::array<int, 3>> bones;    ///< indices into FlatSheet::vein
  std::vector<std::array<double, 3>> weights;
  std::vector<std::array<double, 3>> distances;
};
Rigging rigging_weights(const FlatSheet& sheet, double omega);

/// A planar curve in the XY plane by arc length: the shape the vein is fitted to (Fig. 4).
struct VeinCurve {
  double length = 0.0;
  std::vector<double> angle;        ///< tangent angle from +X toward +Y at evenly spaced arc lengths
  std::vector<core::Vec3> points;   ///< positions at the same arc lengths, from the origin
  static VeinCurve from_angles(double length, const std::function<double(double s01)>& angle, int samples = 256);
  /// A curve through `pts` (XY plane, first at the origin), resampled by arc length.
  static VeinCurve from_polyline(const std::vector<core::Vec3>& pts, int samples = 256);
  core::Vec3 point_at(double s) const;
  double angle_at(double s) const;
};

struct PoseParams {
  double curl = 0.0;        ///< curvature across the sheet, 1/m: > 0 edges toward +Y (up)
  double wave = 0.0;        ///< edge ruffle amplitude over the width
  double wave_count = 3.0;  ///< ruffles along the edge
  double wave_phase = 0.0;  ///< rad
  bool chord_to_x = true;   ///< turn the result so the base-to-tip chord lies on +X
};

/// The 3D sheet: each vertex follows its three nearest vein vertices (blended by inverse
/// distance) fitted to `curve`; across the vein the sheet bends with curvature `curl`.
/// UV: u across (0 at -Z), v along (0 at the tip, 1 at the base). Normals face +Y when flat.
struct Sheet {
  core::TriangleMesh mesh;
  core::Polyline vein;  ///< posed vein, base to tip
};
Sheet pose_sheet(const FlatSheet& flat, const Rigging& rig, const VeinCurve& curve, const PoseParams& p);

}  // namespace anthesis::procedural
