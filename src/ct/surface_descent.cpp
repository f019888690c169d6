// The active surface's energy and descent (paper 000, Eq. 13-14) with the edge flips of Sec. 5.2.
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "ct/sheet.h"

namespace anthesis::ct {
namespace {

/// One-ring neighbours of every vertex.
std::vector<std::vector<int>> rings(const core::TriangleMesh& m) {
  std::vector<std::vector<int>> r(m.positions.size());
  for (const core::Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      r[static_cast<size_t>(a)].push_back(b);
      r[static_cast<size_t>(b)].push_back(a);
    }
  for (auto& n : r) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return r;
}

/// L_s(v) = v - the mean of its ring; zero at fixed vertices (the boundary condition).
std::vector<Vec3> umbrella(const core::TriangleMesh& m, const std::vector<std::vector<int>>& ring, const std::vector<char>& fixed) {
  std::vector<Vec3> l(m.positions.size(), Vec3::Zero());
  for (size_t i = 0; i < l.size(); ++i) {
    if (fixed[i] || ring[i].empty()) continue;
    Vec3 s = Vec3::Zero();
    for (const int j : ring[i]) s += m.positions[static_cast<size_t>(j)];
    l[i] = m.positions[i] - s / static_cast<double>(ring[i].size());
  }
  return l;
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
/// triangles facing as before and makes no edge that exists. One pass.
int flip_edges(core::TriangleMesh& m, const std::vector<char>& fixed) {
  std::map<std::pair<int, int>, std::vector<int>> faces;
  for (int f = 0; f < static_cast<int>(m.triangles.size()); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[static_cast<size_t>(f)][k], b = m.triangles[static_cast<size_t>(f)][(k + 1) % 3];
      faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<char> touched(m.triangles.size(), 0);
  int flips = 0;
  auto opposite = [&](int f, int a, int b) {
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[static_cast<size_t>(f)][k];
      if (v != a && v != b) return v;
    }
    return -1;
  };
  for (const auto& [edge, fs] : faces) {
    if (fs.size() != 2 || touched[static_cast<size_t>(fs[0])] || touched[static_cast<size_t>(fs[1])]) continue;
    const auto [a, b] = edge;
    if (fixed[static_cast<size_t>(a)] && fixed[static_cast<size_t>(b)]) continue;  // a network edge stays
    const int c = opposite(fs[0], a, b), d = opposite(fs[1], a, b);
    if (c < 0 || d < 0 || c == d || faces.count({std::min(c, d), std::max(c, d)})) continue;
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
  const auto ring = rings(mesh);
  const std::vector<Vec3> l = umbrella(mesh, ring, fixed);
  double e = 0.0;
  for (const Vec3& x : l) e += 0.5 * x.squaredNorm();
  for (const core::Triangle& t : mesh.triangles)
    e += beta * triangle_energy(m, mesh.positions[static_cast<size_t>(t[0])], mesh.positions[static_cast<size_t>(t[1])],
                                mesh.positions[static_cast<size_t>(t[2])]);
  return e;
}

int descend_surface(const Metric& m, core::TriangleMesh& mesh, const std::vector<char>& fixed, const SheetOptions& opt, bool& converged) {
  converged = false;
  const size_t n = mesh.positions.size();
  auto ring = rings(mesh);
  const Preprocessed& pre = m.pre();
  struct CentroidTerms {
    int64_t voxel = -1;
    AreaTerm area;
    Vec3 dgrad = Vec3::Zero();
  };
  std::vector<CentroidTerms> cache(mesh.triangles.size());
  int it = 0;
  for (; it < opt.max_iterations; ++it) {
    const std::vector<Vec3> l = umbrella(mesh, ring, fixed);
    std::vector<Vec3> grad(n, Vec3::Zero());
    // The smoothness part: L_s(L_s(v_i)) (the paper's form of the bi-Laplacian's gradient).
    for (size_t i = 0; i < n; ++i) {
      if (fixed[i] || ring[i].empty()) continue;
      Vec3 s = Vec3::Zero();
      for (const int j : ring[i]) s += l[static_cast<size_t>(j)];
      grad[i] = l[i] - s / static_cast<double>(ring[i].size());
    }
    // The area part, triangle by triangle: with B held at the centroid's voxel, the gradient of
    // D^2 |W n| (n = e1 x e2) is analytic; D's change across the grid (which draws the sheet
    // towards the bright centre of the petal) is a central difference of one voxel, as the
    // paper estimates the whole term. All of what the voxel gives (D, W, the difference) is kept
    // a triangle and looked up again only when its centroid moves into another voxel.
    for (size_t f = 0; f < mesh.triangles.size(); ++f) {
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
      const AreaTerm& a = ct.area;
      if (a.d <= 0.0) continue;
      const Vec3 nrm = (p1 - p0).cross(p2 - p0);
      const Vec3 wn = a.w * nrm;
      const double len = wn.norm();
      if (len < 1e-12) continue;
      const Vec3 g = a.d * a.d * (a.w.transpose() * wn) / len;  // d|W n| / dn, times D^2
      const Vec3 gd[3] = {g.cross(p2 - p1), g.cross(p0 - p2), g.cross(p1 - p0)};  // dn/dp_k contracted
      for (int k = 0; k < 3; ++k) grad[static_cast<size_t>(t[k])] += opt.beta * (gd[k] + ct.dgrad * len / 3.0);
    }
    double moved = 0.0;
    int movable = 0;
    for (size_t i = 0; i < n; ++i) {
      if (fixed[i]) continue;
      const Vec3 step = opt.epsilon * grad[i];
      Vec3 q = mesh.positions[i] - step;
      if (!pre.in_foreground(m.voxel_of(q)) && pre.in_foreground(m.voxel_of(mesh.positions[i]))) q = mesh.positions[i];  // stays in V_f
      moved += (q - mesh.positions[i]).norm();
      ++movable;
      mesh.positions[i] = q;
    }
    if (opt.flip_every > 0 && (it + 1) % opt.flip_every == 0 && flip_edges(mesh, fixed) > 0) {
      ring = rings(mesh);
      cache.assign(mesh.triangles.size(), CentroidTerms{});  // flipped triangles have new centroids
    }
    if (movable == 0 || moved / movable < opt.tolerance) {
      converged = true;
      ++it;
      break;
    }
  }
  return it;
}

}  // namespace anthesis::ct
