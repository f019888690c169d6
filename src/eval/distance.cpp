#include "eval/distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/point_cloud.h"
#include "core/rigid_fit.h"

namespace anthesis::eval {

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - core::closest_point_on_triangle(p, a, b, c).point).norm();
}

namespace {
OneSided summary(const std::vector<double>& d) {
  double sum = 0, sum2 = 0, max = 0;
  for (const double x : d) {
    sum += x;
    sum2 += x * x;
    max = std::max(max, x);
  }
  const double n = static_cast<double>(d.size());
  return {sum / n, std::sqrt(sum2 / n), max};
}

/// A geometry as compared: its sample points, and the distance to it from anywhere.
struct Side {
  std::vector<Vec3> samples;
  std::unique_ptr<core::SurfaceQuery> surface;  ///< when it has triangles
  std::unique_ptr<core::KdTree> points;         ///< else its points
  std::vector<double> distances(const std::vector<Vec3>& from) const {
    if (surface) return surface->distances(from);
    std::vector<double> d(from.size());
    for (size_t i = 0; i < from.size(); ++i) d[i] = points->nearest(from[i]).distance;
    return d;
  }
};

/// Samples uniform by area on a surface; a point cloud's own points, every k-th when there are
/// more than `count` (so the same points whatever the seed).
Side make_side(const core::TriangleMesh& m, int count, core::Random& rng) {
  Side s;
  if (!m.triangles.empty()) {
    s.samples = sample_surface(m, count, rng).points;
    s.surface = std::make_unique<core::SurfaceQuery>(m);
  } else {
    const size_t step = std::max<size_t>(1, (m.positions.size() + static_cast<size_t>(count) - 1) / static_cast<size_t>(count));
    for (size_t i = 0; i < m.positions.size(); i += step) s.samples.push_back(m.positions[i]);
    s.points = std::make_unique<core::KdTree>(m.positions);
  }
  return s;
}
}  // namespace

const core::OptionTable<DistanceOptions>& distance_option_table() {
  using O = DistanceOptions;
  static const core::OptionTable<O> table = {
      {"samples", &O::samples, 1, 1e8, "", "Points sampled on each surface"},
      {"seed", &O::seed, 0, 0, "", "Sampling seed"},
  };
  return table;
}

DistanceReport compare_meshes(const core::TriangleMesh& truth, const core::TriangleMesh& other, const DistanceOptions& opt) {
  if (truth.empty()) throw InputError("compare: the truth mesh has no triangles");
  if (other.empty()) throw InputError("compare: the other mesh has no triangles");
  return compare_geometry(truth, other, opt);
}

DistanceReport compare_geometry(const core::TriangleMesh& truth, const core::TriangleMesh& other, const DistanceOptions& opt) {
  if (truth.positions.empty()) throw InputError("compare: the truth has no points or triangles");
  if (other.positions.empty()) throw InputError("compare: the other has no points or triangles");
  core::check_options(opt, distance_option_table(), "compare: ");
  truth.check("truth");
  other.check("other");
  core::Random rng_t(opt.seed, 1), rng_o(opt.seed, 2);
  const Side t = make_side(truth, opt.samples, rng_t), o = make_side(other, opt.samples, rng_o);
  DistanceReport r;
  r.truth_to_other = summary(o.distances(t.samples));
  r.other_to_truth = summary(t.distances(o.samples));
  r.chamfer = 0.5 * (r.truth_to_other.mean + r.other_to_truth.mean);
  r.hausdorff = std::max(r.truth_to_other.max, r.other_to_truth.max);
  const core::Bounds b = truth.bounds();
  r.truth_diagonal = b.diagonal();
  r.truth_max_extent = b.max_extent();
  r.samples = static_cast<int>(std::max(t.samples.size(), o.samples.size()));
  r.truth_points = truth.triangles.empty();
  r.other_points = other.triangles.empty();
  return r;
}

Alignment align_rigid(const core::TriangleMesh& truth, const core::TriangleMesh& other, const AlignOptions& opt) {
  if (opt.iterations < 1) throw InputError("align: iterations must be at least 1");
  core::Random rng(opt.seed, 3);
  const Side t = make_side(truth, 1, rng);  // its query only: one sample drawn
  core::Random rng_o(opt.seed, 4);
  const Side o = make_side(other, opt.samples, rng_o);
  // ICP from where it is: each sample of `other` matched to its nearest point of the truth.
  // Against a surface, point-to-plane steps (Chen and Medioni 1992: the linearised rotation and
  // the translation that move each sample along its match's normal, a 6x6 solve), which do not
  // creep along flat parts as point-to-point steps do; against a cloud, point-to-point (Besl and
  // McKay 1992, the rigid fit of the pairs).
  std::vector<Vec3> moved = o.samples;
  Alignment a;
  const double diag = truth.bounds().diagonal();
  double last = std::numeric_limits<double>::infinity();
  for (a.iterations = 0; a.iterations < opt.iterations; ++a.iterations) {
    core::Mat4 step = core::Mat4::Identity();
    double sum2 = 0.0;
    if (t.surface) {
      const std::vector<core::ClosestPoint> cp = t.surface->closest_points(moved);
      Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
      for (size_t i = 0; i < cp.size(); ++i) {
        const core::Triangle& tri = truth.triangles[static_cast<size_t>(cp[i].triangle)];
        Vec3 n = (truth.positions[tri[1]] - truth.positions[tri[0]]).cross(truth.positions[tri[2]] - truth.positions[tri[0]]);
        if (!(n.norm() > 0.0)) continue;
        n.normalize();
        Eigen::Matrix<double, 6, 1> row;
        row << moved[i].cross(n), n;
        const double r = (cp[i].point - moved[i]).dot(n);
        ata += row * row.transpose();
        atb += row * r;
        sum2 += (cp[i].point - moved[i]).squaredNorm();
      }
      const Eigen::Matrix<double, 6, 1> x = ata.ldlt().solve(atb);
      if (!x.allFinite()) break;
      const Vec3 w = x.head<3>();
      const core::Mat3 rot = w.norm() > 0.0 ? core::Mat3(Eigen::AngleAxisd(w.norm(), w.normalized())) : core::Mat3::Identity();
      step.topLeftCorner<3, 3>() = rot;
      step.topRightCorner<3, 1>() = x.tail<3>();
    } else {
      std::vector<Vec3> target(moved.size());
      for (size_t i = 0; i < moved.size(); ++i) {
        target[i] = truth.positions[static_cast<size_t>(t.points->nearest(moved[i]).index)];
        sum2 += (target[i] - moved[i]).squaredNorm();
      }
      step = core::fit_rigid(moved, target).matrix();
    }
    for (Vec3& p : moved) p = (step * p.homogeneous()).head<3>();
    a.transform = step * a.transform;
    a.rms = std::sqrt(sum2 / static_cast<double>(std::max<size_t>(1, moved.size())));
    if (last - a.rms <= opt.tolerance * diag && a.iterations > 0) {
      ++a.iterations;
      break;
    }
    last = a.rms;
  }
  return a;
}

core::TriangleMesh transformed(const core::TriangleMesh& m, const core::Mat4& t) {
  core::TriangleMesh out = m;
  for (Vec3& p : out.positions) p = (t * p.homogeneous()).head<3>();
  const core::Mat3 r = t.topLeftCorner<3, 3>();
  for (Vec3& n : out.normals) n = (r * n).normalized();
  return out;
}

std::string distance_report_json(const DistanceReport& r) {
  auto side = [](const OneSided& s) { return nlohmann::json{{"mean", s.mean}, {"rms", s.rms}, {"max", s.max}}; };
  nlohmann::ordered_json j = {{"chamfer", r.chamfer},
                              {"hausdorff", r.hausdorff},
                              {"chamfer_by_diagonal", r.chamfer_by_diagonal()},
                              {"hausdorff_by_diagonal", r.hausdorff_by_diagonal()},
                              {"chamfer_unit_cube", r.chamfer_unit_cube()},
                              {"hausdorff_unit_cube", r.hausdorff_unit_cube()},
                              {"truth_diagonal", r.truth_diagonal},
                              {"truth_max_extent", r.truth_max_extent},
                              {"samples", r.samples},
                              {"truth_is", r.truth_points ? "points" : "surface"},
                              {"other_is", r.other_points ? "points" : "surface"},
                              {"truth_to_other", side(r.truth_to_other)},
                              {"other_to_truth", side(r.other_to_truth)}};
  return j.dump(2) + "\n";
}

}  // namespace anthesis::eval
