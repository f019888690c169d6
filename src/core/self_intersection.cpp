// Self-intersection test of a triangle soup with CGAL's box intersection and exact predicates.
// CGAL 5.5's PMP::does_self_intersect needs a valid face graph; validate must also judge
// non-manifold soups, so this follows the same rules on raw triangles.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <atomic>
#include <limits>

#include <tbb/parallel_invoke.h>

#include "core/self_intersection.h"

namespace anthesis::core {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Tri = K::Triangle_3;
using Seg = K::Segment_3;
using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, const int*, CGAL::Box_intersection_d::ID_FROM_HANDLE>;

struct Finished {};

// Below this many boxes CGAL's box intersection scans instead of splitting further. Its default
// (10) splits so finely that sorting dominates: on a 129k-triangle solid 2000 took the test
// from 426 to 262 ms (100: 322, 500: 278, 10000: 309).
constexpr std::ptrdiff_t kBoxCutoff = 2000;

// Runs one box intersection, `run(report)`, keeping into `out` the pairs of distinct
// triangles that `test` accepts; `found` counts the pairs of all the searches running at once,
// and every search stops once it reaches `limit`.
template <typename Run, typename Test>
void collect_pairs(Run&& run, const Test& test, std::vector<std::pair<int, int>>& out, std::atomic<size_t>& found, size_t limit) {
  try {
    run([&](const Box& x, const Box& y) {
      if (found.load(std::memory_order_relaxed) >= limit) throw Finished{};
      const int tx = *x.handle(), ty = *y.handle();
      if (tx == ty || !test(tx, ty)) return;
      out.emplace_back(std::min(tx, ty), std::max(tx, ty));
      if (found.fetch_add(1, std::memory_order_relaxed) + 1 >= limit) throw Finished{};
    });
  } catch (const Finished&) {
  }
}

// Every pair of overlapping boxes in [b, e) that `test` accepts, into `out`. Large ranges are
// split at the median of the boxes' low x: each half against itself, in parallel, and the few
// boxes of the lower half that reach past the split against the upper half's boxes they can
// reach. `found` counts the pairs of all the parallel searches: once it reaches `limit`, all
// of them stop.
template <typename Test>
void self_pairs(Box* b, Box* e, const Test& test, std::vector<std::pair<int, int>>& out, std::atomic<size_t>& found, size_t limit,
                int depth) {
  const std::ptrdiff_t n = e - b;
  auto scan = [&](auto&& run) { collect_pairs(run, test, out, found, limit); };
  if (depth == 0 || n < 8 * kBoxCutoff) {
    scan([&](auto&& report) { CGAL::box_self_intersection_d(b, e, report, kBoxCutoff); });
    return;
  }
  Box* mid = b + n / 2;
  std::nth_element(b, mid, e, [](const Box& p, const Box& q) { return p.min_coord(0) < q.min_coord(0); });
  const double split = mid->min_coord(0);  // lower half: low x <= split; upper half: low x >= split
  std::vector<Box> reaching, reached;
  double reach = -std::numeric_limits<double>::infinity();
  for (Box* x = b; x != mid; ++x)
    if (x->max_coord(0) >= split) {
      reaching.push_back(*x);
      reach = std::max(reach, x->max_coord(0));
    }
  for (Box* x = mid; x != e; ++x)
    if (x->min_coord(0) <= reach) reached.push_back(*x);
  std::vector<std::pair<int, int>> lower, upper;
  tbb::parallel_invoke([&] { self_pairs(b, mid, test, lower, found, limit, depth - 1); },
                       [&] { self_pairs(mid, e, test, upper, found, limit, depth - 1); },
                       [&] {
                         scan([&](auto&& report) {
                           CGAL::box_intersection_d(reaching.begin(), reaching.end(), reached.begin(), reached.end(), report, kBoxCutoff);
                         });
                       });
  out.insert(out.end(), lower.begin(), lower.end());
  out.insert(out.end(), upper.begin(), upper.end());
}
}  // namespace

std::vector<std::pair<int, int>> self_intersecting_pairs(const TriangleMesh& mesh, size_t limit) {
  return self_intersecting_pairs_of(mesh, {}, limit);
}

std::vector<std::pair<int, int>> self_intersecting_pairs_of(const TriangleMesh& mesh, const std::vector<int>& only, size_t limit) {
  std::vector<Point> pts;
  pts.reserve(mesh.positions.size());
  for (const auto& p : mesh.positions) pts.emplace_back(p.x(), p.y(), p.z());
  std::vector<Box> boxes, chosen;
  std::vector<int> ids;
  ids.reserve(mesh.triangles.size());
  for (int t = 0; t < mesh.triangle_count(); ++t) ids.push_back(t);
  // With chosen triangles, only the triangles within their common box can meet them: the rest
  // are left out before the sort (a few suspects on a large mesh cost a tenth).
  CGAL::Bbox_3 reach;
  for (int t : only) {
    if (t < 0 || t >= mesh.triangle_count()) continue;
    const auto& f = mesh.triangles[t];
    const Tri tri(pts[f[0]], pts[f[1]], pts[f[2]]);
    if (tri.is_degenerate()) continue;
    chosen.emplace_back(tri.bbox(), &ids[t]);
    reach += tri.bbox();
  }
  if (!only.empty() && chosen.empty()) return {};
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const auto& f = mesh.triangles[t];
    const Tri tri(pts[f[0]], pts[f[1]], pts[f[2]]);
    if (!only.empty() && !CGAL::do_overlap(tri.bbox(), reach)) continue;
    if (tri.is_degenerate()) continue;
    boxes.emplace_back(tri.bbox(), &ids[t]);
  }
  std::vector<std::pair<int, int>> out;
  // Whether triangles ta and tb cross other than in what they share.
  auto test = [&](int ta, int tb) {
    const auto& fa = mesh.triangles[ta];
    const auto& fb = mesh.triangles[tb];
    int shared = 0, sa = -1, sb = -1;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (fa[i] == fb[j]) {
          ++shared;
          sa = i;
          sb = j;
        }
    const Tri A(pts[fa[0]], pts[fa[1]], pts[fa[2]]), B(pts[fb[0]], pts[fb[1]], pts[fb[2]]);
    bool hit = false;
    if (shared == 0) {
      hit = CGAL::do_intersect(A, B);
    } else if (shared == 1) {
      // Sharing one vertex: they cross iff the edge opposite it in one meets the other.
      const Seg ea(pts[fa[(sa + 1) % 3]], pts[fa[(sa + 2) % 3]]);
      const Seg eb(pts[fb[(sb + 1) % 3]], pts[fb[(sb + 2) % 3]]);
      hit = CGAL::do_intersect(ea, B) || CGAL::do_intersect(eb, A);
    } else if (shared == 2) {
      // Sharing an edge: they overlap iff coplanar with the far vertices on the same side.
      int oa = 0, ob = 0;
      for (int i = 0; i < 3; ++i) {
        if (std::find(fb.begin(), fb.end(), fa[i]) == fb.end()) oa = fa[i];
        if (std::find(fa.begin(), fa.end(), fb[i]) == fa.end()) ob = fb[i];
      }
      int e0 = -1, e1 = -1;
      for (int i = 0; i < 3; ++i)
        if (fa[i] != oa) (e0 < 0 ? e0 : e1) = fa[i];
      const Point &p0 = pts[e0], &p1 = pts[e1], &qa = pts[oa], &qb = pts[ob];
      if (CGAL::orientation(p0, p1, qa, qb) == CGAL::COPLANAR)
        hit = CGAL::coplanar_orientation(p0, p1, qa, qb) == CGAL::POSITIVE;
    } else {
      hit = true;  // the same three vertices twice: a duplicated face
    }
    return hit;
  };
  std::atomic<size_t> found{0};
  if (only.empty()) {
    self_pairs(boxes.data(), boxes.data() + boxes.size(), test, out, found, limit, 3);
  } else {
    // The chosen triangles against all: far cheaper than all against all when few are chosen.
    collect_pairs(
        [&](auto&& report) { CGAL::box_intersection_d(chosen.begin(), chosen.end(), boxes.begin(), boxes.end(), report, kBoxCutoff); },
        test, out, found, limit);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.size() > limit) out.resize(limit);
  return out;
}

bool meshes_intersect(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.empty() || b.empty()) return false;
  const Bounds ba = a.bounds(), bb = b.bounds();
  if ((ba.max.array() < bb.min.array()).any() || (bb.max.array() < ba.min.array()).any()) return false;
  // Triangles of a against triangles of b only (their own pairs are not asked), stopping at
  // the first crossing.
  struct Side {
    std::vector<Tri> tris;
    std::vector<int> ids;
    std::vector<Box> boxes;
  };
  auto side = [](const TriangleMesh& m, Side& s) {
    s.tris.reserve(m.triangles.size());
    for (const auto& f : m.triangles) {
      const auto& p0 = m.positions[static_cast<size_t>(f[0])];
      const auto& p1 = m.positions[static_cast<size_t>(f[1])];
      const auto& p2 = m.positions[static_cast<size_t>(f[2])];
      s.tris.emplace_back(Point(p0.x(), p0.y(), p0.z()), Point(p1.x(), p1.y(), p1.z()), Point(p2.x(), p2.y(), p2.z()));
    }
    s.ids.resize(s.tris.size());
    for (size_t t = 0; t < s.tris.size(); ++t) s.ids[t] = static_cast<int>(t);
    for (size_t t = 0; t < s.tris.size(); ++t)
      if (!s.tris[t].is_degenerate()) s.boxes.emplace_back(s.tris[t].bbox(), &s.ids[t]);
  };
  Side sa, sb;
  side(a, sa);
  side(b, sb);
  bool hit = false;
  try {
    CGAL::box_intersection_d(sa.boxes.begin(), sa.boxes.end(), sb.boxes.begin(), sb.boxes.end(), [&](const Box& x, const Box& y) {
      if (CGAL::do_intersect(sa.tris[static_cast<size_t>(*x.handle())], sb.tris[static_cast<size_t>(*y.handle())])) {
        hit = true;
        throw Finished{};
      }
    }, kBoxCutoff);
  } catch (const Finished&) {
  }
  return hit;
}

}  // namespace anthesis::core
