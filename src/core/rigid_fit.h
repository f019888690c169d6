#pragma once
/// Least-squares rigid and similarity transforms between corresponding point sets (Umeyama,
/// "Least-squares estimation of transformation parameters between two point patterns", IEEE
/// PAMI 13(4), 1991), with optional weights a pair.
#include <vector>

#include "core/types.h"

namespace anthesis::core {

struct RigidFitOptions {
  bool with_scale = false;  ///< also fit one uniform scale (a similarity), Eq. 42 of Umeyama
};

/// target_i ~ scale * rotation * source_i + translation, with its fit.
struct RigidFit {
  Mat3 rotation = Mat3::Identity();  ///< proper rotation (det +1): reflections are never returned
  Vec3 translation = Vec3::Zero();   ///< metres
  double scale = 1.0;                ///< 1 unless with_scale
  double rms_error = 0.0;            ///< weighted root mean square of |T(source_i) - target_i|, metres
  double max_error = 0.0;            ///< largest |T(source_i) - target_i| over the pairs of positive weight, metres
  /// The pairs do not fix the rotation (the points are collinear or coincide: the cross-covariance
  /// has rank below 2), so the rotation returned is one of many that fit as well.
  bool degenerate = false;

  /// The 4x4 matrix of x -> scale * rotation * x + translation.
  Mat4 matrix() const;
  Vec3 apply(const Vec3& p) const { return scale * (rotation * p) + translation; }
};

/// The rigid (or similarity) transform that minimises sum_i w_i |T(source_i) - target_i|^2.
/// `weights` is empty (all 1) or one a pair, each finite and >= 0. Throws InputError when the
/// sets differ in size, fewer than 3 pairs have positive weight, or a point or weight is not finite
/// or a weight is negative.
RigidFit fit_rigid(const std::vector<Vec3>& source, const std::vector<Vec3>& target, const std::vector<double>& weights,
                   const RigidFitOptions& opt = {});
/// Unweighted.
RigidFit fit_rigid(const std::vector<Vec3>& source, const std::vector<Vec3>& target, const RigidFitOptions& opt = {});

}  // namespace anthesis::core
