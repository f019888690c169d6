#include "core/point_cloud.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <queue>
#include <string>
#include <tuple>

#include "core/error.h"

namespace anthesis::core {

namespace {

/// nanoflann's view of the tree's points.
struct CloudAdaptor {
  std::vector<Vec3> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};

using NanoTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>, CloudAdaptor, 3, unsigned>;
constexpr size_t kLeafSize = 16;

/// Flips v so that its component of largest magnitude is positive: the eigen-solver's sign is
/// arbitrary, the axes should not be.
Vec3 canonical_sign(const Vec3& v) {
  int i = 0;
  v.cwiseAbs().maxCoeff(&i);
  return v[i] < 0 ? Vec3(-v) : v;
}

}  // namespace

struct KdTree::Impl {
  CloudAdaptor cloud;
  NanoTree tree;
  explicit Impl(std::vector<Vec3> points)
      : cloud{std::move(points)}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {
    if (!cloud.pts.empty()) tree.buildIndex();
  }
};

KdTree::KdTree(std::vector<Vec3> points) {
  for (size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw InputError("kd-tree: point " + std::to_string(i) + " is not finite");
  if (points.size() >= static_cast<size_t>(std::numeric_limits<int>::max()))
    throw InputError("kd-tree: " + std::to_string(points.size()) + " points are too many");
  impl_ = std::make_unique<Impl>(std::move(points));
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

const std::vector<Vec3>& KdTree::points() const { return impl_->cloud.pts; }
int KdTree::size() const { return static_cast<int>(impl_->cloud.pts.size()); }

Neighbor KdTree::nearest(const Vec3& p) const {
  if (impl_->cloud.pts.empty()) return {-1, std::numeric_limits<double>::infinity()};
  unsigned idx = 0;
  double d2 = 0.0;
  impl_->tree.knnSearch(p.data(), 1, &idx, &d2);
  return {static_cast<int>(idx), std::sqrt(d2)};
}

std::vector<Neighbor> KdTree::knn(const Vec3& p, int k) const {
  const size_t want = std::min(static_cast<size_t>(std::max(k, 0)), impl_->cloud.pts.size());
  if (want == 0) return {};
  std::vector<unsigned> idx(want);
  std::vector<double> d2(want);
  const size_t found = impl_->tree.knnSearch(p.data(), want, idx.data(), d2.data());
  std::vector<Neighbor> out(found);
  for (size_t i = 0; i < found; ++i) out[i] = {static_cast<int>(idx[i]), std::sqrt(d2[i])};
  return out;
}

std::vector<Neighbor> KdTree::radius(const Vec3& p, double r) const {
  if (impl_->cloud.pts.empty() || !(r > 0.0)) return {};
  std::vector<std::pair<unsigned, double>> hits;
  impl_->tree.radiusSearch(p.data(), r * r, hits, nanoflann::SearchParams(32, 0.0f, true));
  std::vector<Neighbor> out(hits.size());
  for (size_t i = 0; i < hits.size(); ++i) out[i] = {static_cast<int>(hits[i].first), std::sqrt(hits[i].second)};
  return out;
}

PrincipalAxes principal_axes(const std::vector<Vec3>& points) {
  if (points.empty()) throw InputError("principal axes: no points");
  PrincipalAxes a;
  for (const Vec3& p : points) a.centroid += p;
  a.centroid /= static_cast<double>(points.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : points) {
    const Vec3 d = p - a.centroid;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Mat3> es(cov);  // ascending eigenvalues
  const Vec3 e0 = canonical_sign(es.eigenvectors().col(2)), e1 = canonical_sign(es.eigenvectors().col(1));
  a.axes.col(0) = e0;
  a.axes.col(1) = e1;
  a.axes.col(2) = e0.cross(e1).normalized();
  for (int i = 0; i < 3; ++i) a.eigenvalues[i] = std::max(0.0, es.eigenvalues()[2 - i]);
  return a;
}

namespace {

/// Hoppe et al. 1992: normals flipped to agree along a minimum spanning tree of the
/// symmetric neighbour graph (`graph` holds k neighbours a point, -1 for none), weighted
/// 1 - |n_i . n_j| so that the propagation crosses flat regions first; each connected part
/// starts at its point farthest from its centroid, facing away from it. Returns the parts.
int orient_consistently(const std::vector<Vec3>& points, const std::vector<int>& graph, size_t k, std::vector<Vec3>& normals) {
  const size_t n = points.size();
  int components = 0;
  // The symmetric neighbour graph, as sorted adjacency lists.
  std::vector<std::vector<int>> adj(n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < k; ++j) {
      const int q = graph[i * k + j];
      if (q < 0 || static_cast<size_t>(q) == i) continue;
      adj[i].push_back(q);
      adj[static_cast<size_t>(q)].push_back(static_cast<int>(i));
    }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  std::vector<int> component(n, -1);
  std::vector<bool> visited(n, false);
  for (size_t first = 0; first < n; ++first) {
    if (component[first] >= 0) continue;
    // The connected part of `first`, breadth first.
    const int id = components++;
    std::vector<int> members = {static_cast<int>(first)};
    component[first] = id;
    for (size_t h = 0; h < members.size(); ++h)
      for (int q : adj[static_cast<size_t>(members[h])])
        if (component[static_cast<size_t>(q)] < 0) {
          component[static_cast<size_t>(q)] = id;
          members.push_back(q);
        }
    Vec3 c = Vec3::Zero();
    for (int m : members) c += points[static_cast<size_t>(m)];
    c /= static_cast<double>(members.size());
    size_t seed = first;
    double far = -1.0;
    for (int m : members) {
      const double d = (points[static_cast<size_t>(m)] - c).squaredNorm();
      if (d > far || (d == far && static_cast<size_t>(m) < seed)) far = d, seed = static_cast<size_t>(m);
    }
    if (normals[seed].dot(points[seed] - c) < 0.0) normals[seed] = -normals[seed];
    // Prim's algorithm from the seed; ties broken by indices, so the tree is reproducible.
    using Edge = std::tuple<double, int, int>;  // weight, to, from
    std::priority_queue<Edge, std::vector<Edge>, std::greater<Edge>> heap;
    auto push_from = [&](size_t i) {
      visited[i] = true;
      for (int q : adj[i])
        if (!visited[static_cast<size_t>(q)])
          heap.emplace(1.0 - std::abs(normals[i].dot(normals[static_cast<size_t>(q)])), q, static_cast<int>(i));
    };
    push_from(seed);
    while (!heap.empty()) {
      const auto [w, to, from] = heap.top();
      heap.pop();
      const auto t = static_cast<size_t>(to);
      if (visited[t]) continue;
      if (normals[static_cast<size_t>(from)].dot(normals[t]) < 0.0) normals[t] = -normals[t];
      push_from(t);
    }
  }
  return components;
}

}  // namespace

NormalEstimate estimate_normals(const std::vector<Vec3>& points, const NormalOptions& opt) {
  if (opt.neighbours < 3) throw InputError("normals: neighbours = " + std::to_string(opt.neighbours) + " is below 3");
  if (points.size() < static_cast<size_t>(opt.neighbours))
    throw InputError("normals: " + std::to_string(points.size()) + " points are fewer than neighbours = " + std::to_string(opt.neighbours));
  if (opt.orientation == NormalOrientation::TowardViewpoint && !opt.viewpoint.allFinite())
    throw InputError("normals: the viewpoint is not finite");
  const size_t n = points.size(), k = static_cast<size_t>(opt.neighbours);
  const KdTree tree(points);
  NormalEstimate out;
  out.normals.assign(n, Vec3::UnitY());
  out.variation.assign(n, 0.0);
  std::vector<int> graph(n * k, -1);  // each point's neighbours, for the spanning tree
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const std::vector<Neighbor> nb = tree.knn(points[i], opt.neighbours);
      Vec3 c = Vec3::Zero();
      for (const Neighbor& q : nb) c += points[static_cast<size_t>(q.index)];
      c /= static_cast<double>(nb.size());
      Mat3 cov = Mat3::Zero();
      for (size_t j = 0; j < nb.size(); ++j) {
        const Vec3 d = points[static_cast<size_t>(nb[j].index)] - c;
        cov += d * d.transpose();
        graph[i * k + j] = nb[j].index;
      }
      const Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
      const double total = es.eigenvalues().sum();
      if (total > 0.0) {
        out.normals[i] = es.eigenvectors().col(0).normalized();
        out.variation[i] = std::max(0.0, es.eigenvalues()[0]) / total;
      }
    }
  });
  const std::vector<Vec3> raw = out.normals;

  if (opt.orientation == NormalOrientation::TowardViewpoint) {
    for (size_t i = 0; i < n; ++i)
      if (out.normals[i].dot(opt.viewpoint - points[i]) < 0.0) out.normals[i] = -out.normals[i];
  } else if (opt.orientation == NormalOrientation::Consistent) {
    out.components = orient_consistently(points, graph, k, out.normals);
  }
  for (size_t i = 0; i < n; ++i) out.flipped += out.normals[i].dot(raw[i]) < 0.0;
  return out;
}

}  // namespace anthesis::core
