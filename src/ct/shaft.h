#pragma once
/// The shaft primitives of paper 000 (Sections 4.1 and 4.2): a generalised cylinder whose axis
/// is an active curve in M_shaft and whose radius at each axis vertex is the mean length of rays
/// cast orthogonally to the axis at a constant angle step, each stopped at the first background
/// voxel or at a maximum length. The stem and receptacle are one such shaft, split at a ratio
/// of its length and capped by a hemi-ellipsoid; a pistil or stamen is one whose control points
/// are ordered by their distance from the receptacle. Index space (voxel units) throughout.
#include <vector>

#include "core/mesh.h"
#include "ct/active_curve.h"
#include "ct/organ_mask.h"

namespace anthesis::ct {

struct ShaftOptions {
  CurveOptions curve;        ///< the axis' active curve (h = 6 voxels, ...)
  int rays = 16;             ///< rays about the axis at each vertex (the paper gives no number)
  double max_ray = 40.0;     ///< voxels, the user's maximum ray length
  double ray_step = 0.25;    ///< voxels between a ray's samples
  double axis_step = 1.0;    ///< voxels between the tube's rings (the axis is resampled this fine)
  /// Axis points each side whose radii are averaged (0: the raw ray means, as the paper; the
  /// noise of a CT makes a one-voxel radius step a visible ripple)
  int radius_smoothing = 2;
  int segments = 16;         ///< vertices around the tube's rings
};

/// A fitted shaft: its axis, resampled at `axis_step`, with a radius at each point.
struct Shaft {
  std::vector<Vec3> axis;     ///< voxels, index space, from the first control point to the last
  std::vector<double> radii;  ///< voxels, one an axis point
  CurveFit fit;               ///< the active curve (at h) the axis was resampled from
  double length() const;
  double mean_radius() const;
};

/// The mean length of `rays` rays from `p`, orthogonal to `tangent` at a constant angle step,
/// each marched until it leaves V_f (the ray ends half a step before the first background
/// sample), enters an organ already in `mask` (may be null: a shaft standing in the receptacle
/// stops at its wall, as the paper's petal offsets stop at rasterised organs) or reaches
/// `max_ray`. A point outside V_f has radius 0.
double ray_radius(const Preprocessed& pre, const Vec3& p, const Vec3& tangent, const ShaftOptions& opt = {},
                  const OrganMask* mask = nullptr);

/// The shaft through `control` (in order, at least two, within 3 voxels of V_f): the active curve
/// in the metric `m` (M_shaft for the paper), resampled at `axis_step`, and its ray radii
/// (stopped at the organs in `mask`, which may be null).
Shaft fit_shaft(const Metric& m, const std::vector<Vec3>& control, const ShaftOptions& opt = {}, const OrganMask* mask = nullptr);

/// The shaft as a closed tube: rings of `segments` vertices along the axis with its radii
/// (rotation-minimising frames), flat-capped at both ends. Index space.
core::TriangleMesh shaft_mesh(const Shaft& s, int segments = 16);

/// Stem and receptacle (Section 4.1): one shaft split at `split` of its length from the bottom.
struct StemOptions {
  double split = 0.75;        ///< fraction of the axis' length that is stem, in [0, 1) (the paper's slider)
  double top_radius = -1.0;   ///< voxels, the top hemi-ellipsoid's half-height along the axis; < 0: the receptacle's top radius (a hemisphere)
};

struct StemModel {
  Shaft shaft;                       ///< the whole axis, bottom to top
  size_t split_index = 0;            ///< the axis point where the receptacle begins
  core::TriangleMesh stem;           ///< closed, index space; empty when the split is at 0
  core::TriangleMesh receptacle;     ///< closed, capped by the hemi-ellipsoid
  Vec3 top = Vec3::Zero();           ///< the receptacle's top: the end of the axis (index space)
  Vec3 axis_direction = Vec3::UnitY();  ///< unit, along the axis at its top (b1 of the local frame)
};

/// Sorts the control points by height along `up` (the paper sorts them "by their height along
/// the stem"), fits the shaft and splits it. Throws InputError for fewer than two points, a
/// split outside [0, 1) or points off the foreground.
StemModel fit_stem(const Metric& m, std::vector<Vec3> control, const Vec3& up, const StemOptions& stem = {},
                   const ShaftOptions& opt = {});

}  // namespace anthesis::ct
