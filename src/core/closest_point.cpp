// Closest points by CGAL's AABB tree, with the tree's projection onto a triangle replaced by
// closest_point_on_triangle: CGAL's own (projection onto the plane, then onto the edges) rounds
// differently, and eval's distances must equal a brute-force search over the same formula.
#include "core/closest_point.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.h"

namespace anthesis::core {

TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Voronoi regions of the corners, then of the edges, then the face.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, Vec3(1, 0, 0)};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, Vec3(0, 1, 0)};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, Vec3(1 - v, v, 0)};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, Vec3(0, 0, 1)};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, Vec3(1 - w, 0, w)};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), Vec3(0, 1 - w, w)};
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) {  // degenerate triangle: nearest of its edges, the first on ties
    auto seg = [&](const Vec3& x, const Vec3& y) {
      const Vec3 d = y - x;
      const double l = d.squaredNorm();
      const double t = l > 0 ? std::clamp((p - x).dot(d) / l, 0.0, 1.0) : 0.0;
      return std::pair<Vec3, double>(x + t * d, t);
    };
    const auto [pab, tab] = seg(a, b);
    const auto [pbc, tbc] = seg(b, c);
    const auto [pca, tca] = seg(c, a);
    const double dab = (p - pab).norm(), dbc = (p - pbc).norm(), dca = (p - pca).norm();
    if (dab <= dbc && dab <= dca) return {pab, Vec3(1 - tab, tab, 0)};
    if (dbc <= dca) return {pbc, Vec3(0, 1 - tbc, tbc)};
    return {pca, Vec3(tca, 0, 1 - tca)};
  }
  const double v = vb / denom, w = vc / denom;
  return {a + ab * v + ac * w, Vec3(1 - v - w, v, w)};
}

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using BaseTraits = CGAL::AABB_traits<K, Primitive>;

Vec3 to_vec(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }
K::Point_3 to_point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

/// The tree's traits with closest_point_on_triangle as the projection onto a primitive; the
/// candidates are still compared with CGAL's exact predicate, and boxes pruned as before.
struct Traits : BaseTraits {
  class Closest_point {
   public:
    K::Point_3 operator()(const K::Point_3& p, const Primitive& pr, const K::Point_3& bound) const {
      const K::Triangle_3& t = *pr.id();
      const K::Point_3 q = to_point(closest_point_on_triangle(to_vec(p), to_vec(t[0]), to_vec(t[1]), to_vec(t[2])).point);
      return K().compare_distance_3_object()(p, q, bound) == CGAL::LARGER ? bound : q;
    }
  };
  Closest_point closest_point_object() const { return {}; }
};

using Tree = CGAL::AABB_tree<Traits>;

}  // namespace

struct SurfaceQuery::Impl {
  Triangles triangles;
  Tree tree;
};

SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.empty()) throw InputError("surface query: the mesh has no triangles");
  const int nv = mesh.vertex_count();
  impl_->triangles.reserve(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<K::Point_3, 3> corner;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      if (v < 0 || v >= nv)
        throw InputError("surface query: triangle " + std::to_string(t) + " has vertex index " + std::to_string(v) +
                         " outside [0, " + std::to_string(nv - 1) + "]");
      if (!mesh.positions[v].allFinite()) throw InputError("surface query: vertex " + std::to_string(v) + " is not finite");
      corner[k] = to_point(mesh.positions[v]);
    }
    impl_->triangles.emplace_back(corner[0], corner[1], corner[2]);
  }
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  impl_->tree.build();
  // Built now rather than lazily under a lock by the first query of many threads.
  impl_->tree.accelerate_distance_queries();
}

SurfaceQuery::~SurfaceQuery() = default;
SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

int SurfaceQuery::triangle_count() const { return static_cast<int>(impl_->triangles.size()); }

ClosestPoint SurfaceQuery::closest(const Vec3& p) const {
  const auto [q, id] = impl_->tree.closest_point_and_primitive(to_point(p));
  ClosestPoint out;
  out.triangle = static_cast<int>(id - impl_->triangles.cbegin());
  const K::Triangle_3& t = *id;
  // Recomputed on the winning triangle for its barycentrics: the same point as the search's,
  // unless the search's first guess (corner 0 of a triangle) was never beaten.
  const TrianglePoint tp = closest_point_on_triangle(p, to_vec(t[0]), to_vec(t[1]), to_vec(t[2]));
  out.point = to_vec(q);
  out.barycentric = to_point(tp.point) == q ? tp.barycentric : Vec3(1, 0, 0);
  out.distance = (p - out.point).norm();
  return out;
}

std::vector<ClosestPoint> SurfaceQuery::closest_points(const std::vector<Vec3>& points) const {
  std::vector<ClosestPoint> out(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) out[i] = closest(points[i]);
  });
  return out;
}

std::vector<double> SurfaceQuery::distances(const std::vector<Vec3>& points) const {
  std::vector<double> out(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) out[i] = closest(points[i]).distance;
  });
  return out;
}

}  // namespace anthesis::core
