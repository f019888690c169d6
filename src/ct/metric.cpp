#include "ct/metric.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace anthesis::ct {

const char* metric_kind_name(MetricKind k) {
  switch (k) {
    case MetricKind::Identity: return "identity";
    case MetricKind::Shaft: return "shaft";
    case MetricKind::Beam: return "beam";
    case MetricKind::Bound: return "bound";
  }
  return "?";
}

Metric::Metric(const Preprocessed& pre, MetricKind kind, const MetricOptions& opt) : pre_(pre), kind_(kind), opt_(opt) {
  if (!(opt.a > 0.0 && opt.a <= 1.0)) throw InputError("the metric's a must be in (0, 1], got " + std::to_string(opt.a));
  if (!(opt.w_dist >= 0.0)) throw InputError("w_dist must be >= 0 voxels");
}

Mat3 Metric::at(int64_t v) const {
  if (kind_ == MetricKind::Identity || near_receptacle(v)) return Mat3::Identity();
  if (kind_ == MetricKind::Shaft) return Mat3::Identity() / (1.0 + pre_.boundary.data[static_cast<size_t>(v)]);
  const TensorFrame& f = pre_.tensor_at(v);
  const Mat3 u = f.frame();
  Vec3 w;
  if (kind_ == MetricKind::Beam) {
    const double d = pre_.centeredness.data[static_cast<size_t>(v)];
    w = d * Vec3(1.0, opt_.a, opt_.a);
  } else {  // Bound: U (l1 / (l2 l3)) diag(l1, l2, l3) U^T
    const double s = f.lambda[0] / (static_cast<double>(f.lambda[1]) * f.lambda[2]);
    w = s * Vec3(f.lambda[0], f.lambda[1], f.lambda[2]);
  }
  return u * w.asDiagonal() * u.transpose();
}

double Metric::quadratic(int64_t v, const Vec3& t) const {
  if (kind_ == MetricKind::Identity || near_receptacle(v)) return t.squaredNorm();
  if (kind_ == MetricKind::Shaft) return t.squaredNorm() / (1.0 + pre_.boundary.data[static_cast<size_t>(v)]);
  const TensorFrame& f = pre_.tensor_at(v);
  const double c0 = f.axis(0).dot(t), c1 = f.axis(1).dot(t), c2 = f.axis(2).dot(t);
  if (kind_ == MetricKind::Beam)
    return pre_.centeredness.data[static_cast<size_t>(v)] * (c0 * c0 + opt_.a * (c1 * c1 + c2 * c2));
  const double s = f.lambda[0] / (static_cast<double>(f.lambda[1]) * f.lambda[2]);
  return s * (f.lambda[0] * c0 * c0 + f.lambda[1] * c1 * c1 + f.lambda[2] * c2 * c2);
}

Mat3 Metric::surface(int64_t v) const {
  if (near_receptacle(v)) return Mat3::Zero();
  const TensorFrame& f = pre_.tensor_at(v);
  const double d = pre_.centeredness.data[static_cast<size_t>(v)];
  return d * Vec3(1.0, opt_.a, opt_.a).asDiagonal() * f.frame().transpose();
}

}  // namespace anthesis::ct
