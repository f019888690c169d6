#include "core/rigid_fit.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace anthesis::core {

Mat4 RigidFit::matrix() const {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

RigidFit fit_rigid(const std::vector<Vec3>& source, const std::vector<Vec3>& target, const std::vector<double>& weights,
                   const RigidFitOptions& opt) {
  const size_t n = source.size();
  if (target.size() != n)
    throw InputError("fit_rigid: " + std::to_string(n) + " source points against " + std::to_string(target.size()) + " target points");
  if (!weights.empty() && weights.size() != n)
    throw InputError("fit_rigid: " + std::to_string(weights.size()) + " weights for " + std::to_string(n) + " point pairs");
  double total = 0.0;
  size_t used = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!source[i].allFinite()) throw InputError("fit_rigid: source point " + std::to_string(i) + " is not finite");
    if (!target[i].allFinite()) throw InputError("fit_rigid: target point " + std::to_string(i) + " is not finite");
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w >= 0.0 && std::isfinite(w)))
      throw InputError("fit_rigid: weight " + std::to_string(i) + " = " + std::to_string(w) + " is not finite and >= 0");
    total += w;
    used += w > 0.0;
  }
  if (used < 3) throw InputError("fit_rigid: " + std::to_string(used) + " point pairs of positive weight, at least 3 needed");
  const auto weight = [&](size_t i) { return weights.empty() ? 1.0 : weights[i]; };

  // Umeyama 1991, Eqs. 34-39 (means, variance, cross-covariance), each sum weighted and divided
  // by the total weight.
  Vec3 mu_x = Vec3::Zero(), mu_y = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    mu_x += weight(i) * source[i];
    mu_y += weight(i) * target[i];
  }
  mu_x /= total;
  mu_y /= total;
  Mat3 cov = Mat3::Zero();
  double var_x = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 dx = source[i] - mu_x, dy = target[i] - mu_y;
    cov += weight(i) * dy * dx.transpose();
    var_x += weight(i) * dx.squaredNorm();
  }
  cov /= total;
  var_x /= total;

  RigidFit r;
  const Eigen::JacobiSVD<Mat3> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 d = svd.singularValues();
  // Rank below 2: the rotation about the points' line (or about anything) is free.
  r.degenerate = !(d(1) > 1e-12 * d(0));
  if (d(0) > 0.0) {
    // Eqs. 40 and 43: flip the weakest axis when U V^T would be a reflection; Eq. 42 the scale.
    Vec3 s = Vec3::Ones();
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2) = -1.0;
    r.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
    if (opt.with_scale && var_x > 0.0) r.scale = d.dot(s) / var_x;
  }
  r.translation = mu_y - r.scale * (r.rotation * mu_x);  // Eq. 41

  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double e = (r.apply(source[i]) - target[i]).norm();
    sum += weight(i) * e * e;
    if (weight(i) > 0.0) r.max_error = std::max(r.max_error, e);
  }
  r.rms_error = std::sqrt(sum / total);
  return r;
}

RigidFit fit_rigid(const std::vector<Vec3>& source, const std::vector<Vec3>& target, const RigidFitOptions& opt) {
  return fit_rigid(source, target, {}, opt);
}

}  // namespace anthesis::core
