#pragma once
/// The data-driven Riemannian metrics of paper 000 (Section 4): M_shaft (Eq. 5) for stem,
/// receptacle, pistil and stamen axes; M_beam (Eq. 6) for a petal's beam curves; M_bound (Eq. 8)
/// for its boundary curve; B (Eq. 9) for its active surface. Near the fitted receptacle
/// (d^r < w_dist) the curve metric is the identity and B = 0.
#include <vector>

#include "ct/preprocess.h"

namespace anthesis::ct {

enum class MetricKind { Identity, Shaft, Beam, Bound };
const char* metric_kind_name(MetricKind k);

struct MetricOptions {
  double a = 0.1;          ///< the a of Eq. 6 and 9 (paper: 0.1)
  double w_dist = 100.0;   ///< voxels: within this of the receptacle the metric is the identity (paper: 100; 20 for small flowers)
};

/// The metrics over a preprocessed volume, looked up at the voxel nearest a point (the paper
/// does the same, for speed).
class Metric {
 public:
  Metric(const Preprocessed& pre, MetricKind kind, const MetricOptions& opt = {});
  /// d^r, voxels from the fitted receptacle (within V_f), or empty for none yet.
  void set_receptacle_distance(const std::vector<float>* d) { receptacle_ = d; }

  MetricKind kind() const { return kind_; }
  /// The curve metric M at a voxel (index space).
  Mat3 at(int64_t voxel) const;
  /// B of Eq. 9 at a voxel.
  Mat3 surface(int64_t voxel) const;
  /// t^T M t at a voxel without forming M.
  double quadratic(int64_t voxel, const Vec3& t) const;
  /// The voxel nearest a continuous index, clamped into the volume (inline: the descents ask it
  /// for every vertex and triangle at every step).
  int64_t voxel_of(const Vec3& index) const {
    const auto& d = pre_.grid.dims;
    return nearest_index(index.x(), d[0]) + d[0] * (nearest_index(index.y(), d[1]) + d[1] * nearest_index(index.z(), d[2]));
  }
  const Preprocessed& pre() const { return pre_; }
  double a() const { return opt_.a; }
  /// B is zero here (within w_dist of the receptacle).
  bool surface_off(int64_t voxel) const { return near_receptacle(voxel); }

 private:
  /// llround(x) clamped to [0, n - 1] without the library call: a truncation of x + 0.5 once
  /// that is at least 1. The two differ only at the largest double below 0.5 (1 here, 0 there)
  /// and for +infinity (n - 1 here); NaN gives 0.
  static int64_t nearest_index(double x, int64_t n) {
    const double r = x + 0.5;
    if (!(r >= 1.0)) return 0;
    if (r >= static_cast<double>(n)) return n - 1;
    return static_cast<int64_t>(r);
  }

  const Preprocessed& pre_;
  MetricKind kind_;
  MetricOptions opt_;
  const std::vector<float>* receptacle_ = nullptr;
  bool near_receptacle(int64_t voxel) const {
    return receptacle_ && (*receptacle_)[static_cast<size_t>(voxel)] < opt_.w_dist;
  }
};

}  // namespace anthesis::ct
