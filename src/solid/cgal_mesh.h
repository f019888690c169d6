#pragma once
// Private to src/solid: CGAL's surface meshes and the conversions, measures and guards the
// exact unions and the mesh cleanups share. Included only by .cpp files of this module.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "core/mesh.h"

namespace anthesis::solid::cgal {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<EK::Point_3>;

// How much of the solid's size (box and volume) a mending step may change: slivers and
// crossing patches are a few triangles; deleting a stem changes the box by half.
constexpr double kMendChange = 1e-3;

template <class SM>
bool to_surface_mesh(const core::TriangleMesh& m, SM& out) {
  using P = typename SM::Point;
  out.clear();
  std::vector<typename SM::Vertex_index> v;
  v.reserve(m.positions.size());
  for (const core::Vec3& p : m.positions) v.push_back(out.add_vertex(P(p.x(), p.y(), p.z())));
  for (const core::Triangle& t : m.triangles)
    if (out.add_face(v[t[0]], v[t[1]], v[t[2]]) == SM::null_face()) return false;  // not manifold
  return true;
}

/// The spacing to which a union's coordinates are settled: 2^-36 of the power of two above the
/// largest coordinate's magnitude (2^-28 = 3.7e-9 mm at 128-256 mm), 2^12 times finer than the
/// float32 the solid is written in and far coarser than the width of CGAL's intervals. It
/// divides operand_grid's step (2^-24 of the same power of two, or of a larger one), so corners
/// on that grid do not move.
constexpr int kSettleBits = 36;

/// The coordinates of an exact mesh's corner as doubles that do not depend on the order CGAL
/// evaluated things in. A constructed coordinate's double approximation is an interval, and
/// how tight it is depends on whether an earlier test needed its exact value (that replaces the
/// interval by the exact value's tightest one); that depends on the order of the box filter's
/// reports, which follows heap addresses, which the threads of earlier steps vary. Its middle
/// so varied in the last bits from run to run, and the rounding and mending after the union
/// then made solids of different triangle counts. Every coordinate is rounded to the grid
/// `step` instead: from the interval when both its ends round to the same grid point, since
/// then so do the true value and both doubles next to it; else from the exact value's double,
/// one of those two doubles, which any interval holding the value holds too. So every run gives
/// the grid point of the true value's double neighbours. (+0.0 is added so that a coordinate
/// rounded from a negative interval end is never -0.0, which float32 keeps.)
inline core::Vec3 settled_point(const EK::Point_3& p, double step) {
  const auto& a = p.approx();
  const std::array<CGAL::Interval_nt<false>, 3> iv = {a.x(), a.y(), a.z()};
  core::Vec3 out;
  bool exact_needed = false;
  for (int k = 0; k < 3; ++k) {
    const double r = std::nearbyint(iv[static_cast<size_t>(k)].inf() / step), s = std::nearbyint(iv[static_cast<size_t>(k)].sup() / step);
    out[k] = r * step + 0.0;
    exact_needed = exact_needed || r != s;
  }
  if (exact_needed) {
    const auto& e = p.exact();
    for (int k = 0; k < 3; ++k) out[k] = std::nearbyint(CGAL::to_double(e[k]) / step) * step + 0.0;
  }
  return out;
}

/// The mesh's corners sorted by their coordinates and its triangles (each starting at its least
/// corner, turning as before) by their corners. CGAL lists a union's corners and faces in the
/// order its box filter reported crossings, which follows heap addresses: sorted, the same
/// solid comes out the same whatever the run.
inline void canonical_order(core::TriangleMesh& m) {
  std::vector<int> order(m.positions.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto key = [&](int i) {
    const core::Vec3& p = m.positions[static_cast<size_t>(i)];
    return std::array<double, 3>{p.x(), p.y(), p.z()};
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<int> to(order.size());
  std::vector<core::Vec3> positions(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    to[static_cast<size_t>(order[k])] = static_cast<int>(k);
    positions[k] = m.positions[static_cast<size_t>(order[k])];
  }
  m.positions = std::move(positions);
  for (core::Triangle& t : m.triangles) {
    for (int& v : t) v = to[static_cast<size_t>(v)];
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  }
  std::sort(m.triangles.begin(), m.triangles.end());
}

template <class SM>
core::TriangleMesh from_surface_mesh(const SM& sm) {
  core::TriangleMesh m;
  std::vector<int> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), -1);
  constexpr bool exact = std::is_same_v<SM, ExactMesh>;
  double step = 0.0;  // an exact mesh's settling grid (see settled_point)
  if constexpr (exact) {
    double reach = 0.0;
    for (typename SM::Vertex_index v : sm.vertices()) {
      const auto& a = sm.point(v).approx();
      reach = std::max({reach, std::abs(a.x().inf()), std::abs(a.x().sup()), std::abs(a.y().inf()), std::abs(a.y().sup()),
                        std::abs(a.z().inf()), std::abs(a.z().sup())});
    }
    if (reach > 0.0 && std::isfinite(reach)) step = std::ldexp(1.0, std::ilogb(reach) + 1 - kSettleBits);
  }
  for (typename SM::Vertex_index v : sm.vertices()) {
    const auto& p = sm.point(v);
    index[v.idx()] = m.add_vertex([&] {
      if constexpr (exact)
        if (step > 0.0) return settled_point(p, step);
      return core::Vec3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    }());
  }
  for (typename SM::Face_index f : sm.faces()) {
    core::Triangle t{};
    int k = 0;
    for (typename SM::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) t[k] = index[v.idx()];
      ++k;
    }
    if (k == 3) m.triangles.push_back(t);
  }
  if constexpr (exact) canonical_order(m);
  return m;
}

/// Whether the two boxes' corners are within `d` of each other, axis by axis.
inline bool same_box(const core::Bounds& a, const core::Bounds& b, double d) {
  return (a.min - b.min).cwiseAbs().maxCoeff() <= d && (a.max - b.max).cwiseAbs().maxCoeff() <= d;
}

inline bool boxes_overlap(const core::Bounds& a, const core::Bounds& b) {
  return (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

/// The enclosed volume, the box and the face count; of an exact mesh from the points' double
/// approximations (the intervals' middles: no lazy number is made or evaluated).
struct Measure {
  double volume = 0.0;
  core::Bounds box;
  size_t faces = 0;
};
inline core::Vec3 approx_point(const EK::Point_3& p) {
  const auto& a = p.approx();
  return 0.5 * core::Vec3(a.x().inf() + a.x().sup(), a.y().inf() + a.y().sup(), a.z().inf() + a.z().sup());
}
inline core::Vec3 approx_point(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }
template <class SM>
Measure measure(const SM& m) {
  Measure r;
  std::vector<core::Vec3> at(m.number_of_vertices() + m.number_of_removed_vertices(), core::Vec3::Zero());
  for (typename SM::Vertex_index u : m.vertices()) {
    at[u.idx()] = approx_point(m.point(u));
    r.box.add(at[u.idx()]);
  }
  const core::Vec3 o = r.box.center();  // tetrahedra about the centre, as TriangleMesh::volume
  for (typename SM::Face_index f : m.faces()) {
    std::array<core::Vec3, 3> p{};
    int k = 0;
    for (typename SM::Vertex_index u : CGAL::vertices_around_face(m.halfedge(f), m))
      if (k < 3) p[static_cast<size_t>(k++)] = at[u.idx()] - o;
    r.volume += p[0].dot(p[1].cross(p[2]));
  }
  r.volume /= 6.0;
  r.faces = m.number_of_faces();
  return r;
}
inline Measure measure(const core::TriangleMesh& m) { return {m.volume(), m.bounds(), m.triangles.size()}; }

/// Whether a mending step kept the solid: the same box and volume, within kMendChange of its
/// size. CGAL's repairs work on a few slivers or crossings, yet can delete a whole part they
/// judge degenerate (a stem whose corners rounding merged): such a result is refused.
inline bool keeps_shape(const Measure& before, const Measure& after) {
  if (after.faces == 0 || !same_box(before.box, after.box, kMendChange * before.box.diagonal())) return false;
  return std::abs(before.volume - after.volume) <= kMendChange * std::abs(before.volume);
}
inline bool keeps_shape(const core::TriangleMesh& before, const core::TriangleMesh& after) { return keeps_shape(measure(before), measure(after)); }

}  // namespace anthesis::solid::cgal
