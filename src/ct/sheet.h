#pragma once
/// The sheet primitive of paper 000 (Sections 4.3 and 5.2): a petal or sepal as a curve network
/// of beam curves (active curves in M_beam on their cross sections) and a boundary curve (in
/// M_bound through the beams' ends and sheet-top points), an active surface that interpolates
/// the network (initialised by multiple shortest paths, Fig. 11, then descent on Eq. 13-14), and
/// front and back offsets by rays that inflate it into a closed, thick organ. Index space.
#include <functional>
#include <vector>

#include "core/mesh.h"
#include "ct/active_curve.h"
#include "ct/organ_mask.h"

namespace anthesis::ct {

struct SheetOptions {
  CurveOptions curve;            ///< the beams' and the boundary's active curves (h = 6 voxels, ...)
  double spacing = 2.0;          ///< voxels between the surface's vertices (the paper's petal of Fig. 13 has 1794)
  double beta = 0.01;            ///< the area term's weight in Eq. 13 (paper: 0.01)
  double epsilon = 0.005;        ///< descent step of Eq. 14 (paper: 0.005)
  int max_iterations = 1000;     ///< (paper: converged within 1000)
  double tolerance = 1e-3;       ///< voxels: stop when the mean vertex change falls below (paper: 10^-3 voxel pitches)
  int flip_every = 10;           ///< iterations between the edge-flip passes (the paper flips after each)
  double max_offset = 8.0;       ///< voxels, the offsets' rays' maximum length
  double min_offset = 0.5;       ///< voxels: the thinnest half-thickness a petal keeps
  double ray_step = 0.25;        ///< voxels between an offset ray's samples
  /// The initial surface of each loop by Coons' transfinite interpolation of its four sides
  /// instead of the paper's vertical shortest paths in V_f: the smooth start, blind to the
  /// volume, that the paper's Fig. 13 shows latching onto a neighbouring petal.
  bool transfinite_init = false;
};

/// One beam curve as the user clicked it: its points in order and its section.
struct BeamInput {
  std::vector<Vec3> points;  ///< index space, at least 2
  Section section;
};

/// The receptacle's frame in index space and d^r, which the network's order comes from.
struct SheetFrame {
  Vec3 top = Vec3::Zero();               ///< the receptacle's top
  Vec3 b1 = Vec3::UnitY(), b2 = Vec3::UnitX(), b3 = -Vec3::UnitZ();  ///< unit, b3 = b1 x b2
  std::function<double(const Vec3&)> receptacle_distance;  ///< d^r at a point, voxels
};

struct SheetFit {
  std::vector<std::vector<Vec3>> beams;  ///< fitted, each run clockwise about b1, sorted by d^r from the base
  std::vector<Vec3> boundary;            ///< the fitted boundary curve: up the left ends, over the top, down the right ends
  core::TriangleMesh initial;            ///< the mid-surface from the shortest paths (Fig. 11)
  core::TriangleMesh surface;            ///< the mid-surface after descent
  std::vector<double> front, back;       ///< offsets a surface vertex, voxels
  core::TriangleMesh solid;              ///< the inflated sheet: closed, outward-facing, with UVs
  int iterations = 0;
  bool converged = false;
  double initial_energy = 0.0, energy = 0.0;
};

/// Orients each beam clockwise about b1 (seen from b1's tip), sorts the beams by the d^r of their
/// midpoints, and returns the boundary curve's control points: the beams' left ends from the
/// base up, the sheet-top points from left to right, the right ends from the top down.
std::vector<Vec3> boundary_control_points(std::vector<std::vector<Vec3>>& beams, const std::vector<Vec3>& sheet_top,
                                          const SheetFrame& frame);

/// The whole sheet. `beam_metric`, `bound_metric` and `surface_metric` are M_beam, M_bound and
/// the metric whose B (Eq. 9) the surface descends in (they share one preprocessed volume);
/// offsets stop at background, at organs in `mask` (may be null) or at max_offset. Throws
/// InputError for no beam, a beam of fewer than 2 points, or points off the foreground.
SheetFit fit_sheet(const Metric& beam_metric, const Metric& bound_metric, const Metric& surface_metric,
                   const std::vector<BeamInput>& beams, const std::vector<Vec3>& sheet_top, const SheetFrame& frame,
                   const OrganMask* mask, const SheetOptions& opt = {});

/// Eq. 13 of a mesh: the umbrella bi-Laplacian's energy (zero Laplacians on `fixed`) plus beta
/// times the triangles' areas in B at their centroids.
double surface_energy(const Metric& m, const core::TriangleMesh& mesh, const std::vector<char>& fixed, double beta);

/// Descent on Eq. 13 (Eq. 14) with the vertices marked in `fixed` held, and the edge flips that
/// keep triangles from skewing. Returns the iterations run; `converged` tells whether the mean
/// change fell below the tolerance.
int descend_surface(const Metric& m, core::TriangleMesh& mesh, const std::vector<char>& fixed, const SheetOptions& opt,
                    bool& converged);

}  // namespace anthesis::ct
