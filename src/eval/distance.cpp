#include "eval/distance.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/kd_tree.h"

namespace anthesis::eval {

SurfaceSamples sample_surface(const core::TriangleMesh& mesh, int count, core::Random& rng) {
  if (mesh.empty()) throw InputError("sample_surface: the mesh has no triangles");
  if (count < 1) throw InputError("sample_surface: count = " + std::to_string(count) + " is below 1");
  std::vector<double> cdf(mesh.triangles.size());
  double acc = 0.0;
  for (int t = 0; t < mesh.triangle_count(); ++t) cdf[t] = acc += mesh.triangle_area(t);
  if (!(acc > 0.0)) throw InputError("sample_surface: the mesh has zero area");
  SurfaceSamples s;
  s.points.reserve(count);
  s.triangles.reserve(count);
  for (int i = 0; i < count; ++i) {
    const double r = rng.uniform() * acc;
    const int t = static_cast<int>(std::min<size_t>(std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin(), cdf.size() - 1));
    double u = rng.uniform(), v = rng.uniform();
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const auto& f = mesh.triangles[t];
    const Vec3& a = mesh.positions[f[0]];
    s.points.push_back(a + u * (mesh.positions[f[1]] - a) + v * (mesh.positions[f[2]] - a));
    s.triangles.push_back(t);
  }
  return s;
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (p - (a + v * ab)).norm();
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (p - (a + w * ac)).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (p - (b + w * (c - b))).norm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) {  // degenerate triangle: nearest of its edges
    auto seg = [&](const Vec3& x, const Vec3& y) {
      const Vec3 d = y - x;
      const double l = d.squaredNorm();
      const double t = l > 0 ? std::clamp((p - x).dot(d) / l, 0.0, 1.0) : 0.0;
      return (p - (x + t * d)).norm();
    };
    return std::min({seg(a, b), seg(b, c), seg(c, a)});
  }
  const double v = vb / denom, w = vc / denom;
  return (p - (a + ab * v + ac * w)).norm();
}

namespace {
using PointCloud = core::PointCloudAdaptor;
using KdTree = core::PointKdTree;
constexpr int kCandidates = 8;
constexpr int kMaxSubdivision = 32;  ///< a triangle gets at most 32^2 representatives
}  // namespace

struct SurfaceDistance::Impl {
  const core::TriangleMesh& mesh;
  PointCloud cloud;
  std::vector<int> tri;  ///< triangle of each representative
  double cover = 0.0;    ///< every point of a triangle is this close to one of its representatives
  KdTree tree;
  Impl(const core::TriangleMesh& m, PointCloud c, std::vector<int> t, double cov)
      : mesh(m), cloud(std::move(c)), tri(std::move(t)), cover(cov), tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

SurfaceDistance::SurfaceDistance(const core::TriangleMesh& mesh) : impl_(nullptr) {
  if (mesh.empty()) throw InputError("distance: the mesh has no triangles");
  const int nt = mesh.triangle_count();
  // Radius of each triangle about its centroid.
  std::vector<double> radius(nt);
  for (int t = 0; t < nt; ++t) {
    const auto& f = mesh.triangles[t];
    const Vec3 c = (mesh.positions[f[0]] + mesh.positions[f[1]] + mesh.positions[f[2]]) / 3.0;
    radius[t] = std::max({(mesh.positions[f[0]] - c).norm(), (mesh.positions[f[1]] - c).norm(), (mesh.positions[f[2]] - c).norm()});
  }
  // Large triangles are split so that the cover radius stays near twice the median size.
  std::vector<double> sorted = radius;
  std::nth_element(sorted.begin(), sorted.begin() + nt / 2, sorted.end());
  const double cap = std::max(2.0 * sorted[nt / 2], 1e-300);
  PointCloud cloud;
  std::vector<int> tri;
  double cover = 0.0;
  for (int t = 0; t < nt; ++t) {
    const auto& f = mesh.triangles[t];
    const Vec3 &a = mesh.positions[f[0]], &b = mesh.positions[f[1]], &c = mesh.positions[f[2]];
    const int m = std::clamp(static_cast<int>(std::ceil(radius[t] / cap)), 1, kMaxSubdivision);
    // Centroids of the m^2 sub-triangles of the regular subdivision.
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m - i; ++j) {
        for (int up = 0; up < (j < m - i - 1 ? 2 : 1); ++up) {
          const double u = (i + (up ? 2.0 : 1.0) / 3.0) / m, v = (j + (up ? 2.0 : 1.0) / 3.0) / m;
          cloud.pts.push_back(a + u * (b - a) + v * (c - a));
          tri.push_back(t);
        }
      }
    cover = std::max(cover, radius[t] / m);
  }
  impl_ = new Impl(mesh, std::move(cloud), std::move(tri), cover);
}

SurfaceDistance::~SurfaceDistance() { delete impl_; }

double SurfaceDistance::distance(const Vec3& p) const {
  const auto& m = impl_->mesh;
  auto tri_dist = [&](int t) {
    const auto& f = m.triangles[t];
    return point_triangle_distance(p, m.positions[f[0]], m.positions[f[1]], m.positions[f[2]]);
  };
  unsigned idx[kCandidates];
  double d2[kCandidates];
  const double q[3] = {p.x(), p.y(), p.z()};
  const size_t found = impl_->tree.knnSearch(q, kCandidates, idx, d2);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < found; ++i) best = std::min(best, tri_dist(impl_->tri[idx[i]]));
  // Every triangle that could hold a nearer point has a representative within best + cover.
  const double r = best + impl_->cover;
  std::vector<std::pair<unsigned, double>> hits;
  impl_->tree.radiusSearch(q, r * r * (1.0 + 1e-12), hits, nanoflann::SearchParams(32, 0.0f, false));
  std::vector<int> tris;
  tris.reserve(hits.size());
  for (const auto& h : hits) tris.push_back(impl_->tri[h.first]);
  std::sort(tris.begin(), tris.end());
  tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
  for (int t : tris) best = std::min(best, tri_dist(t));
  return best;
}

namespace {
OneSided one_sided(const SurfaceSamples& from, const SurfaceDistance& to) {
  struct Acc {
    double sum = 0, sum2 = 0, max = 0;
  };
  const Acc total = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, from.points.size(), 1024), Acc{},
      [&](const tbb::blocked_range<size_t>& r, Acc a) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const double d = to.distance(from.points[i]);
          a.sum += d;
          a.sum2 += d * d;
          a.max = std::max(a.max, d);
        }
        return a;
      },
      [](Acc a, const Acc& b) {
        a.sum += b.sum;
        a.sum2 += b.sum2;
        a.max = std::max(a.max, b.max);
        return a;
      });
  const double n = static_cast<double>(from.points.size());
  return {total.sum / n, std::sqrt(total.sum2 / n), total.max};
}
}  // namespace

DistanceReport compare_meshes(const core::TriangleMesh& truth, const core::TriangleMesh& other, const DistanceOptions& opt) {
  if (truth.empty()) throw InputError("compare: the truth mesh has no triangles");
  if (other.empty()) throw InputError("compare: the other mesh has no triangles");
  if (opt.samples < 1) throw InputError("compare: samples = " + std::to_string(opt.samples) + " is below 1");
  truth.check("truth mesh");
  other.check("other mesh");
  core::Random rng_t(opt.seed, 1), rng_o(opt.seed, 2);
  const SurfaceSamples st = sample_surface(truth, opt.samples, rng_t);
  const SurfaceSamples so = sample_surface(other, opt.samples, rng_o);
  const SurfaceDistance dt(truth), dother(other);
  DistanceReport r;
  r.truth_to_other = one_sided(st, dother);
  r.other_to_truth = one_sided(so, dt);
  r.chamfer = 0.5 * (r.truth_to_other.mean + r.other_to_truth.mean);
  r.hausdorff = std::max(r.truth_to_other.max, r.other_to_truth.max);
  const core::Bounds b = truth.bounds();
  r.truth_diagonal = b.diagonal();
  r.truth_max_extent = b.max_extent();
  r.samples = opt.samples;
  return r;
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
                              {"truth_to_other", side(r.truth_to_other)},
                              {"other_to_truth", side(r.other_to_truth)}};
  return j.dump(2) + "\n";
}

}  // namespace anthesis::eval
