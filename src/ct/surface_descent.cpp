// The active surface's energy and descent (paper 000, Eq. 13-14) with the edge flips of Sec. 5.2.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ct/sheet.h"

namespace anthesis::ct {
namespace {

/// The one-ring neighbours of every vertex (sorted, each once) and the triangle corners at it
/// (3 f + k), in compressed rows.
struct Adjacency {
  std::vector<int> ring_begin, ring;
  std::vector<int> corner_begin, corners;
};

Adjacency adjacency(const core::TriangleMesh& m) {
  const size_t n = m.positions.size();
  std::vector<std::vector<int>> r(n);
  Adjacency a;
  a.corner_begin.assign(n + 1, 0);
  for (const core::Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int u = t[k], v = t[(k + 1) % 3];
      r[static_cast<size_t>(u)].push_back(v);
      r[static_cast<size_t>(v)].push_back(u);
      ++a.corner_begin[static_cast<size_t>(u) + 1];
    }
  a.ring_begin.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    std::sort(r[i].begin(), r[i].end());
    r[i].erase(std::unique(r[i].begin(), r[i].end()), r[i].end());
    a.ring_begin[i + 1] = a.ring_begin[i] + static_cast<int>(r[i].size());
    a.ring.insert(a.ring.end(), r[i].begin(), r[i].end());
    a.corner_begin[i + 1] += a.corner_begin[i];
  }
  a.corners.resize(3 * m.triangles.size());
  std::vector<int> fill(a.corner_begin.begin(), a.corner_begin.end() - 1);
  for (size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      a.corners[static_cast<size_t>(fill[static_cast<size_t>(m.triangles[f][k])]++)] = static_cast<int>(3 * f) + k;
  return a;
}

/// L_s(v_i) = v_i - the mean of its ring, of positions (or of their Laplacians); zero at fixed
/// vertices (the boundary condition) and at a vertex with no ring.
Vec3 ring_mean_offset(const std::vector<Vec3>& x, const Adjacency& a, const std::vector<char>& fixed, size_t i) {
  const int b = a.ring_begin[i], e = a.ring_begin[i + 1];
  if (fixed[i] || b == e) return Vec3::Zero();
  Vec3 s = Vec3::Zero();
  for (int q = b; q < e; ++q) s += x[static_cast<size_t>(a.ring[static_cast<size_t>(q)])];
  return x[i] - s / static_cast<double>(e - b);
}

/// The triangle's area term |B e1 x B e2| with B = D diag(1, a, a) U^T at its centroid's voxel,
/// written as D^2 |W (e1 x e2)| with W = diag(a^2, a, a) U^T (the cofactor of B).
struct AreaTerm {
  double d = 0.0;   ///< D at the centroid (0 near the receptacle)
  Mat3 w = Mat3::Zero();  ///< diag(a^2, a, a) U^T
};

AreaTerm area_term(const Metric& m, const Vec3& centroid) {
  const int64_t v = m.voxel_of(centroid);
  AreaTerm t;
  if (m.surface_off(v)) return t;  // B = 0 near the receptacle
  t.d = m.pre().centeredness.data[static_cast<size_t>(v)];
  const double a = m.a();
  t.w = Vec3(a * a, a, a).asDiagonal() * m.pre().tensor_at(v).frame().transpose();
  return t;
}

double triangle_energy(const Metric& m, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const AreaTerm t = area_term(m, (p0 + p1 + p2) / 3.0);
  if (t.d <= 0.0) return 0.0;
  return t.d * t.d * (t.w * (p1 - p0).cross(p2 - p0)).norm();
}

/// An interior edge whose opposite diagonal is shorter is flipped, when the flip keeps both
/// triangles facing as before and makes no edge that exists. One pass, over the edges in order of
/// their vertices; the edges are those at the pass's start.
int flip_edges(core::TriangleMesh& m, const std::vector<char>& fixed) {
  // Every triangle side as (edge key, face), sorted: a face pair a row of equal keys.
  const auto key = [](int a, int b) { return (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b)); };
  std::vector<std::pair<uint64_t, int>> sides;
  sides.reserve(3 * m.triangles.size());
  for (int f = 0; f < static_cast<int>(m.triangles.size()); ++f)
    for (int k = 0; k < 3; ++k) sides.emplace_back(key(m.triangles[static_cast<size_t>(f)][k], m.triangles[static_cast<size_t>(f)][(k + 1) % 3]), f);
  std::sort(sides.begin(), sides.end());
  const auto exists = [&](uint64_t e) {
    const auto it = std::lower_bound(sides.begin(), sides.end(), std::pair<uint64_t, int>(e, -1));
    return it != sides.end() && it->first == e;
  };
  std::vector<char> touched(m.triangles.size(), 0);
  int flips = 0;
  auto opposite = [&](int f, int a, int b) {
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[static_cast<size_t>(f)][k];
      if (v != a && v != b) return v;
    }
    return -1;
  };
  for (size_t r = 0; r < sides.size();) {
    size_t end = r + 1;
    while (end < sides.size() && sides[end].first == sides[r].first) ++end;
    const size_t row = r, count = end - r;
    r = end;
    if (count != 2) continue;
    const int fs[2] = {sides[row].second, sides[row + 1].second};
    if (touched[static_cast<size_t>(fs[0])] || touched[static_cast<size_t>(fs[1])]) continue;
    const int a = static_cast<int>(sides[row].first >> 32), b = static_cast<int>(sides[row].first & 0xffffffffu);
    if (fixed[static_cast<size_t>(a)] && fixed[static_cast<size_t>(b)]) continue;  // a network edge stays
    const int c = opposite(fs[0], a, b), d = opposite(fs[1], a, b);
    if (c < 0 || d < 0 || c == d || exists(key(c, d))) continue;
    const Vec3 &pa = m.positions[static_cast<size_t>(a)], &pb = m.positions[static_cast<size_t>(b)];
    const Vec3 &pc = m.positions[static_cast<size_t>(c)], &pd = m.positions[static_cast<size_t>(d)];
    if ((pc - pd).norm() >= (pa - pb).norm()) continue;
    // Keep each triangle's turning: f0 runs a -> b -> c or b -> a -> c.
    const core::Triangle t0 = m.triangles[static_cast<size_t>(fs[0])];
    bool ab_in_f0 = false;
    for (int k = 0; k < 3; ++k) ab_in_f0 |= t0[k] == a && t0[(k + 1) % 3] == b;
    const int from = ab_in_f0 ? a : b, to = ab_in_f0 ? b : a;  // f0 = (from, to, c), f1 = (to, from, d)
    const Vec3 n = (m.positions[static_cast<size_t>(to)] - m.positions[static_cast<size_t>(from)]).cross(pc - m.positions[static_cast<size_t>(from)]) +
                   (m.positions[static_cast<size_t>(from)] - m.positions[static_cast<size_t>(to)]).cross(pd - m.positions[static_cast<size_t>(to)]);
    const core::Triangle n0{c, d, to}, n1{d, c, from};
    const auto normal = [&](const core::Triangle& t) {
      return Vec3((m.positions[static_cast<size_t>(t[1])] - m.positions[static_cast<size_t>(t[0])])
                      .cross(m.positions[static_cast<size_t>(t[2])] - m.positions[static_cast<size_t>(t[0])]));
    };
    if (normal(n0).dot(n) <= 0.0 || normal(n1).dot(n) <= 0.0) continue;  // the quad is not convex there
    m.triangles[static_cast<size_t>(fs[0])] = n0;
    m.triangles[static_cast<size_t>(fs[1])] = n1;
    touched[static_cast<size_t>(fs[0])] = touched[static_cast<size_t>(fs[1])] = 1;
    ++flips;
  }
  return flips;
}

}  // namespace

double surface_energy(const Metric& m, const core::TriangleMesh& mesh, const std::vector<char>& fixed, double beta) {
  const Adjacency adj = adjacency(mesh);
  double e = 0.0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) e += 0.5 * ring_mean_offset(mesh.positions, adj, fixed, i).squaredNorm();
  for (const core::Triangle& t : mesh.triangles)
    e += beta * triangle_energy(m, mesh.positions[static_cast<size_t>(t[0])], mesh.positions[static_cast<size_t>(t[1])],
                                mesh.positions[static_cast<size_t>(t[2])]);
  return e;
}

int descend_surface(const Metric& m, core::TriangleMesh& mesh, const std::vector<char>& fixed, const SheetOptions& opt, bool& converged) {
  converged = false;
  const size_t n = mesh.positions.size();
  Adjacency adj = adjacency(mesh);
  const Preprocessed& pre = m.pre();
  struct CentroidTerms {
    int64_t voxel = -1;
    AreaTerm area;
    Vec3 dgrad = Vec3::Zero();
  };
  std::vector<CentroidTerms> cache(mesh.triangles.size());
  std::vector<Vec3> l(n, Vec3::Zero()), next(n, Vec3::Zero()), corner(3 * mesh.triangles.size(), Vec3::Zero());
  std::vector<double> moved(n, 0.0);
  // Each pass runs over vertices or triangles whose items write only their own slots, so it
  // runs in parallel and gives the same bits on any number of threads.
  const auto each = [](size_t count, const auto& body) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  };
  int it = 0;
  for (; it < opt.max_iterations; ++it) {
    each(n, [&](size_t i) { l[i] = ring_mean_offset(mesh.positions, adj, fixed, i); });
    // The area part, triangle by triangle: with B held at the centroid's voxel, the gradient of
    // D^2 |W n| (n = e1 x e2) is analytic; D's change across the grid (which draws the sheet
    // towards the bright centre of the petal) is a central difference of one voxel, as the
    // paper estimates the whole term. All of what the voxel gives (D, W, the difference) is kept
    // a triangle and looked up again only when its centroid moves into another voxel.
    each(mesh.triangles.size(), [&](size_t f) {
      const core::Triangle& t = mesh.triangles[f];
      const Vec3 &p0 = mesh.positions[static_cast<size_t>(t[0])], &p1 = mesh.positions[static_cast<size_t>(t[1])],
                 &p2 = mesh.positions[static_cast<size_t>(t[2])];
      const Vec3 c = (p0 + p1 + p2) / 3.0;
      CentroidTerms& ct = cache[f];
      const int64_t voxel = m.voxel_of(c);
      if (voxel != ct.voxel) {
        ct.voxel = voxel;
        ct.area = area_term(m, c);
        for (int axis = 0; axis < 3; ++axis) {
          Vec3 e = Vec3::Zero();
          e[axis] = 1.0;
          const double dp = pre.centeredness.data[static_cast<size_t>(m.voxel_of(c + e))];
          const double dm = pre.centeredness.data[static_cast<size_t>(m.voxel_of(c - e))];
          ct.dgrad[axis] = (dp * dp - dm * dm) / 2.0;  // d(D^2)/dc
        }
      }
      Vec3* out = &corner[3 * f];
      out[0] = out[1] = out[2] = Vec3::Zero();
      const AreaTerm& a = ct.area;
      if (a.d <= 0.0) return;
      const Vec3 nrm = (p1 - p0).cross(p2 - p0);
      const Vec3 wn = a.w * nrm;
      const double len = wn.norm();
      if (len < 1e-12) return;
      const Vec3 g = a.d * a.d * (a.w.transpose() * wn) / len;  // d|W n| / dn, times D^2
      const Vec3 shift = ct.dgrad * len / 3.0;
      out[0] = opt.beta * (g.cross(p2 - p1) + shift);  // dn/dp_k contracted
      out[1] = opt.beta * (g.cross(p0 - p2) + shift);
      out[2] = opt.beta * (g.cross(p1 - p0) + shift);
    });
    // The gradient: the smoothness part L_s(L_s(v_i)) (the paper's form of the bi-Laplacian's)
    // and the area part gathered from the vertex's corners; then the step of Eq. 14.
    each(n, [&](size_t i) {
      if (fixed[i]) return;
      Vec3 g = ring_mean_offset(l, adj, fixed, i);
      for (int c = adj.corner_begin[i]; c < adj.corner_begin[i + 1]; ++c) g += corner[static_cast<size_t>(adj.corners[static_cast<size_t>(c)])];
      next[i] = mesh.positions[i] - opt.epsilon * g;
    });
    each(n, [&](size_t i) {
      moved[i] = 0.0;
      if (fixed[i]) return;
      const Vec3& q = next[i];
      if (!pre.in_foreground(m.voxel_of(q)) && pre.in_foreground(m.voxel_of(mesh.positions[i]))) return;  // stays in V_f
      moved[i] = (q - mesh.positions[i]).norm();
      mesh.positions[i] = q;
    });
    double total = 0.0;
    int movable = 0;
    for (size_t i = 0; i < n; ++i)
      if (!fixed[i]) total += moved[i], ++movable;
    if (opt.flip_every > 0 && (it + 1) % opt.flip_every == 0 && flip_edges(mesh, fixed) > 0) {
      adj = adjacency(mesh);
      cache.assign(mesh.triangles.size(), CentroidTerms{});  // flipped triangles have new centroids
      corner.assign(3 * mesh.triangles.size(), Vec3::Zero());
    }
    if (movable == 0 || total / movable < opt.tolerance) {
      converged = true;
      ++it;
      break;
    }
  }
  return it;
}

}  // namespace anthesis::ct
