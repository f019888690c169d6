// Corefinement unions with CGAL. Unions run on exact constructions (Epeck) from the leaves to
// the root of the union tree, so no rounded intersection point can make a later step's input
// self-intersect (with inexact constructions a cascade of unions crashes CGAL's coplanar
// code); checks of the double-precision inputs use exact predicates only (Epick).
#include "solid/boolean.h"

#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_filter.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <tbb/parallel_for.h>

#ifndef CGAL_HAS_THREADS
#error "exact_union_grouped unites groups in parallel: CGAL must be built with thread support"
#endif
#include <map>

#include "core/self_intersection.h"

namespace anthesis::solid {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<EK::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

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
core::Vec3 settled_point(const EK::Point_3& p, double step) {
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
void canonical_order(core::TriangleMesh& m) {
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
bool same_box(const core::Bounds& a, const core::Bounds& b, double d) {
  return (a.min - b.min).cwiseAbs().maxCoeff() <= d && (a.max - b.max).cwiseAbs().maxCoeff() <= d;
}

/// `part` added to `to` as a further component; moved where `to` is still empty (copying a
/// flower's exact mesh costs about 0.3 us a triangle).
void append_mesh(ExactMesh& to, ExactMesh&& part) {
  if (to.is_empty())
    to = std::move(part);
  else
    to += part;
}

bool boxes_overlap(const core::Bounds& a, const core::Bounds& b) {
  return (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

/// An exact mesh with its box (in doubles, grown by a hair) and its volume (in doubles).
struct Node {
  ExactMesh mesh;
  core::Bounds box;
  double volume = 0.0;
};

/// The enclosed volume, the box and the face count; of an exact mesh from the points' double
/// approximations (the intervals' middles: no lazy number is made or evaluated).
struct Measure {
  double volume = 0.0;
  core::Bounds box;
  size_t faces = 0;
};
core::Vec3 approx_point(const EK::Point_3& p) {
  const auto& a = p.approx();
  return 0.5 * core::Vec3(a.x().inf() + a.x().sup(), a.y().inf() + a.y().sup(), a.z().inf() + a.z().sup());
}
core::Vec3 approx_point(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }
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
Measure measure(const core::TriangleMesh& m) { return {m.volume(), m.bounds(), m.triangles.size()}; }

/// Whether a mending step kept the solid: the same box and volume, within kMendChange of its
/// size. CGAL's repairs work on a few slivers or crossings, yet can delete a whole part they
/// judge degenerate (a stem whose corners rounding merged): such a result is refused.
bool keeps_shape(const Measure& before, const Measure& after) {
  if (after.faces == 0 || !same_box(before.box, after.box, kMendChange * before.box.diagonal())) return false;
  return std::abs(before.volume - after.volume) <= kMendChange * std::abs(before.volume);
}
bool keeps_shape(const core::TriangleMesh& before, const core::TriangleMesh& after) { return keeps_shape(measure(before), measure(after)); }

/// `a` united with `b` into `out` (which may be `a` or `b`: CGAL unites in place; both
/// operands' volumes and boxes are read first). A union holds each operand and no more
/// than both, and its box is both boxes': a result whose volume or box says otherwise (an
/// operand lost, which corefinement can do on inputs it misjudges) is refused like a failed one.
bool exact_union_into(Node& a, Node& b, Node& out) {
  const double va = a.volume, vb = b.volume;
  core::Bounds box = a.box;  // padded by a hair
  box.add(b.box);
  bool ok = false;
  try {
    ok = PMP::corefine_and_compute_union(a.mesh, b.mesh, out.mesh);
  } catch (const std::exception&) {  // CGAL throws on inputs that break its preconditions
    return false;
  }
  if (!ok) return false;
  const Measure got = measure(out.mesh);
  out.volume = got.volume;
  const double slack = 1e-6 * (std::abs(va) + std::abs(vb));
  return same_box(got.box, box, 1e-6 * box.diagonal()) && out.volume >= std::max(va, vb) - slack && out.volume <= va + vb + slack;
}
}  // namespace

bool is_boolean_operand(const core::TriangleMesh& mesh, std::string* why) {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (mesh.empty()) return fail("empty");
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return fail("not manifold");
  if (!CGAL::is_closed(sm)) return fail("not closed");
  for (Mesh::Face_index f : sm.faces())
    if (PMP::is_degenerate_triangle_face(f, sm)) return fail("degenerate (a triangle of collinear corners)");
  if (PMP::does_self_intersect(sm)) return fail("self-intersecting");
  if (!PMP::does_bound_a_volume(sm)) return fail("does not bound a volume");
  return true;
}

double operand_grid(const core::Bounds& box) {
  constexpr int kGridBits = 24;
  const double reach = std::max(box.min.cwiseAbs().maxCoeff(), box.max.cwiseAbs().maxCoeff());
  if (!(reach > 0.0) || !std::isfinite(reach)) return 0.0;
  return std::ldexp(1.0, std::ilogb(reach) + 1 - kGridBits);
}

void snap_to_grid(core::TriangleMesh& mesh, double grid) {
  if (!(grid > 0.0)) return;
  for (core::Vec3& p : mesh.positions) p = (p / grid).array().round().matrix() * grid;
}

std::optional<core::TriangleMesh> exact_union(const core::TriangleMesh& a, const core::TriangleMesh& b) {
  return exact_union_all({a, b});
}

namespace {

/// The part's box grown by a hair, so that rounding cannot hide a touch.
core::Bounds padded_bounds(const core::TriangleMesh& part) {
  core::Bounds b = part.bounds();
  const double hair = 1e-9 * std::max(1.0, b.diagonal());
  b.min.array() -= hair;
  b.max.array() += hair;
  return b;
}

std::optional<Node> to_node(const core::TriangleMesh& part) {
  Node n;
  if (!to_surface_mesh(part, n.mesh) || !CGAL::is_closed(n.mesh)) return std::nullopt;
  n.box = padded_bounds(part);
  n.volume = part.volume();
  return n;
}

/// Balanced tree of pairwise unions; disjoint boxes are concatenated.
std::optional<Node> union_nodes(std::vector<Node> nodes) {
  if (nodes.empty()) return Node{};
  while (nodes.size() > 1) {
    std::vector<Node> next;
    for (size_t i = 0; i + 1 < nodes.size(); i += 2) {
      Node& a = nodes[i];
      Node& b = nodes[i + 1];
      // Into the larger of the two, in place: CGAL then copies only the smaller one's patches
      // (the panicle's last union, 5.6k triangles of stems with 124k of flowers, took 338 ms
      // into a new mesh and 225 ms in place).
      Node& big = a.mesh.number_of_faces() >= b.mesh.number_of_faces() ? a : b;
      const Node& small = &big == &a ? b : a;
      core::Bounds box = a.box;
      box.add(b.box);
      if (!boxes_overlap(a.box, b.box)) {
        big.mesh += small.mesh;  // disjoint: the union is both
        big.volume += small.volume;
      } else if (!exact_union_into(a, b, big)) {
        return std::nullopt;
      }
      big.box = box;
      next.push_back(std::move(big));
    }
    if (nodes.size() % 2) next.push_back(std::move(nodes.back()));
    nodes = std::move(next);
  }
  return std::move(nodes.front());
}

bool contains(const core::Bounds& outer, const core::Bounds& inner) {
  return (outer.min.array() <= inner.min.array()).all() && (inner.max.array() <= outer.max.array()).all();
}

/// For each part, the parts it cannot share a layer with: their surfaces meet, or one's box
/// holds the other's (it may lie inside without a crossing).
std::vector<std::vector<int>> conflicts(const std::vector<core::TriangleMesh>& parts, const std::vector<core::Bounds>& box) {
  const size_t n = parts.size();
  std::vector<std::vector<int>> later(n);  // j > i only; made symmetric below
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    for (size_t j = i + 1; j < n; ++j)
      if (boxes_overlap(box[i], box[j]) &&
          (contains(box[i], box[j]) || contains(box[j], box[i]) || core::meshes_intersect(parts[i], parts[j])))
        later[i].push_back(static_cast<int>(j));
  });
  std::vector<std::vector<int>> with(n);
  for (size_t i = 0; i < n; ++i)
    for (int j : later[i]) {
      with[i].push_back(j);
      with[static_cast<size_t>(j)].push_back(static_cast<int>(i));
    }
  return with;
}

/// First-fit colouring: each item of `order`, in turn, takes the lowest colour (from 0) that
/// none of its neighbours in `with` has yet; items not in `order` stay -1 and do not count.
std::vector<int> first_fit(size_t n, const std::vector<size_t>& order, const std::vector<std::vector<int>>& with) {
  std::vector<int> colour(n, -1);
  for (size_t i : order) {
    std::vector<char> taken(with[i].size() + 1, 0);
    for (int j : with[i]) {
      const int c = colour[static_cast<size_t>(j)];
      if (c >= 0 && static_cast<size_t>(c) < taken.size()) taken[static_cast<size_t>(c)] = 1;
    }
    int c = 0;
    while (taken[static_cast<size_t>(c)]) ++c;
    colour[i] = c;
  }
  return colour;
}

/// The parts as a balanced tree of unions.
std::optional<Node> union_tree(const std::vector<core::TriangleMesh>& parts) {
  std::vector<Node> nodes;
  for (const auto& p : parts) {
    std::optional<Node> node = to_node(p);
    if (!node) return std::nullopt;
    nodes.push_back(std::move(*node));
  }
  return union_nodes(std::move(nodes));
}

/// The union of closed parts folded into the one that meets most others (a flower's
/// receptacle): the others are sorted into layers of parts that do not meet each other, each
/// layer concatenated and united with the growing result in place. Against a balanced tree,
/// an organ's base inside the receptacle is never intersected with another organ's, since the
/// receptacle has already removed it, and the large result is corefined once a layer instead
/// of once a level. When a layer's union fails, the whole set is united again as a tree.
/// With `crowded`, parts of which one meets more than that many others besides the hub are
/// united as a balanced tree instead (see exact_union_grouped).
std::optional<Node> union_layered(const std::vector<core::TriangleMesh>& parts,
                                  size_t crowded = std::numeric_limits<size_t>::max()) {
  auto tree = [&] { return union_tree(parts); };
  const size_t n = parts.size();
  if (n < 3) return tree();
  std::vector<core::Bounds> box(n);
  for (size_t i = 0; i < n; ++i) box[i] = padded_bounds(parts[i]);
  const std::vector<std::vector<int>> with = conflicts(parts, box);
  size_t hub = 0;
  for (size_t i = 1; i < n; ++i)
    if (with[i].size() > with[hub].size()) hub = i;
  auto others_met = [&](size_t i) {  // besides the hub
    return static_cast<size_t>(std::count_if(with[i].begin(), with[i].end(), [&](int j) { return static_cast<size_t>(j) != hub; }));
  };
  for (size_t i = 0; i < n; ++i)
    if (i != hub && others_met(i) > crowded) return tree();
  std::vector<size_t> order;
  for (size_t i = 0; i < n; ++i)
    if (i != hub) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return with[a].size() > with[b].size(); });
  // Greedy colouring, most conflicted first; the hub is layer 0 and meets every layer.
  std::vector<int> layer_of = first_fit(n, order, with);
  int layers = 1;
  for (size_t i = 0; i < n; ++i) {
    layer_of[i] = i == hub ? 0 : layer_of[i] + 1;
    layers = std::max(layers, layer_of[i] + 1);
  }
  // The first colour is filled first by the greedy colouring, so it mostly holds the most
  // parts, and they meet mostly the hub: it is united first, while the result is small. The
  // other layers meet earlier ones' organs; each union costs more as the result grows, so they follow smallest first. (Against the colours in order, this
  // took 4% less time over the default, tulip, rose and sketched lily.)
  std::vector<size_t> layer_faces(static_cast<size_t>(layers), 0);
  for (size_t i = 0; i < n; ++i) layer_faces[static_cast<size_t>(layer_of[i])] += parts[i].triangles.size();
  std::vector<int> fold;
  for (int c = 2; c < layers; ++c) fold.push_back(c);
  std::stable_sort(fold.begin(), fold.end(), [&](int a, int b) { return layer_faces[static_cast<size_t>(a)] < layer_faces[static_cast<size_t>(b)]; });
  if (layers > 1) fold.insert(fold.begin(), 1);
  std::optional<Node> result = to_node(parts[hub]);
  if (!result) return tree();
  for (int c : fold) {
    Node layer;
    for (size_t i = 0; i < n; ++i)
      if (layer_of[i] == c) {
        std::optional<Node> node = to_node(parts[i]);
        if (!node) return tree();
        append_mesh(layer.mesh, std::move(node->mesh));
        layer.box.add(node->box);
        layer.volume += node->volume;
      }
    if (!boxes_overlap(result->box, layer.box)) {
      result->mesh += layer.mesh;  // disjoint: the union is both
      result->volume += layer.volume;
    } else if (!exact_union_into(*result, layer, *result)) {
      return tree();
    }
    result->box.add(layer.box);
  }
  return result;
}

}  // namespace

std::optional<core::TriangleMesh> exact_union_all(std::vector<core::TriangleMesh> parts) {
  return exact_union_grouped(std::move(parts), {});
}

std::optional<core::TriangleMesh> exact_union_grouped(std::vector<core::TriangleMesh> parts, const std::vector<int>& groups) {
  std::vector<int> g = groups;
  g.resize(parts.size(), -1);
  // One flower: its stem and struts unite with it, all into the receptacle.
  std::vector<int> ids;
  for (int id : g)
    if (id >= 0 && std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  if (ids.size() == 1) std::fill(g.begin(), g.end(), ids.front());
  std::map<int, std::vector<core::TriangleMesh>> grouped;
  std::vector<core::TriangleMesh> rest;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].empty()) continue;
    // A part that is not closed and manifold fails in to_node, inside union_layered.
    (g[i] >= 0 ? grouped[g[i]] : rest).push_back(std::move(parts[i]));
  }
  parts.clear();
  if (grouped.empty() && rest.empty()) return core::TriangleMesh{};
  // Each group (a flower) on its own: small unions, near each other.
  // Groups are independent meshes: united in parallel (CGAL's lazy exact kernel is thread
  // safe with CGAL_HAS_THREADS; no mesh is shared between tasks).
  std::vector<std::vector<core::TriangleMesh>*> work;
  for (auto& [id, members] : grouped) work.push_back(&members);
  std::vector<std::optional<Node>> results(work.size());
  tbb::parallel_for(size_t{0}, work.size(), [&](size_t k) { results[k] = union_layered(*work[k]); });
  std::vector<Node> united;
  for (auto& u : results) {
    if (!u) return std::nullopt;
    united.push_back(std::move(*u));
  }
  // Groups that do not meet share a layer, concatenated: the union with the rest then handles
  // each large mesh once instead of once a layer (a union costs about 2 us a triangle of its
  // operands besides its crossings: the panicle's second layer of flowers took 240 ms). Two
  // groups meet when their surfaces cross or a part's box of one holds a part's box of the
  // other: a group may be in pieces (an organ's separate components), and a piece that lies
  // inside a part of another group without crossing it lies inside that part's box, not
  // necessarily inside the other group's box. Boxes of whole groups alone put flowers whose
  // boxes overlap but which do not touch in separate layers.
  const size_t ng = work.size();
  std::vector<core::TriangleMesh> flat(ng);
  std::vector<std::vector<core::Bounds>> part_box(ng);
  for (size_t k = 0; k < ng; ++k)
    for (const core::TriangleMesh& p : *work[k]) {
      flat[k].append(p);
      part_box[k].push_back(padded_bounds(p));
    }
  auto nested = [&](size_t a, size_t b) {
    for (const core::Bounds& x : part_box[a])
      for (const core::Bounds& y : part_box[b])
        if (contains(x, y) || contains(y, x)) return true;
    return false;
  };
  std::vector<std::vector<int>> later(ng);  // b > a only; made symmetric below
  tbb::parallel_for(size_t{0}, ng, [&](size_t a) {
    for (size_t b = a + 1; b < ng; ++b)
      if (boxes_overlap(united[a].box, united[b].box) && (nested(a, b) || core::meshes_intersect(flat[a], flat[b])))
        later[a].push_back(static_cast<int>(b));
  });
  flat.clear();
  std::vector<std::vector<int>> meets(ng);
  for (size_t a = 0; a < ng; ++a)
    for (int b : later[a]) {
      meets[a].push_back(b);
      meets[static_cast<size_t>(b)].push_back(static_cast<int>(a));
    }
  std::vector<size_t> by_size(united.size());
  for (size_t k = 0; k < by_size.size(); ++k) by_size[k] = k;
  std::stable_sort(by_size.begin(), by_size.end(), [&](size_t a, size_t b) { return united[a].box.diagonal() > united[b].box.diagonal(); });
  const std::vector<int> layer_of = first_fit(ng, by_size, meets);
  std::vector<std::vector<size_t>> layers;
  for (size_t k : by_size) {
    const size_t c = static_cast<size_t>(layer_of[k]);
    if (c >= layers.size()) layers.resize(c + 1);
    layers[c].push_back(k);
  }
  std::vector<Node> top;
  if (!rest.empty()) {
    // Stems and branches fold into the main stem, but where many meet at one node (an
    // umbel's rays) the fold takes them one a layer, each layer's crossing points built on the
    // last one's (lazy exact numbers nested as deep as there are rays, half the time in GMP's
    // gcd): such stems are united as a balanced tree, which nests them log2 deep (the umbel's
    // solid took 20 s, now 4 s). A flower's organs meet many others too, but there the fold's
    // hub swallows their bases first and is faster.
    constexpr size_t kCrowdedNode = 6;
    std::optional<Node> r = union_layered(rest, kCrowdedNode);
    if (!r) return std::nullopt;
    top.push_back(std::move(*r));
  }
  for (auto& layer : layers) {
    Node l;
    for (size_t k : layer) {
      append_mesh(l.mesh, std::move(united[k].mesh));
      l.box.add(united[k].box);
      l.volume += united[k].volume;
    }
    top.push_back(std::move(l));
  }
  std::optional<Node> all = union_nodes(std::move(top));
  if (!all) return std::nullopt;
  return from_surface_mesh(all->mesh);
}

std::optional<core::TriangleMesh> repair_operand(const core::TriangleMesh& mesh) {
  std::optional<core::TriangleMesh> out = remove_degenerate(mesh);
  if (!out || !is_boolean_operand(*out)) return std::nullopt;
  return out;
}

std::optional<core::TriangleMesh> remove_degenerate(const core::TriangleMesh& mesh) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return std::nullopt;
  try {
    PMP::remove_degenerate_faces(sm);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  sm.collect_garbage();
  core::TriangleMesh out = from_surface_mesh(sm);
  if (!keeps_shape(mesh, out)) return std::nullopt;
  return out;
}

std::optional<core::TriangleMesh> remove_self_intersections(const core::TriangleMesh& mesh,
                                                            const std::vector<std::pair<int, int>>* crossing) {
  // A few crossings: the triangles whose boxes meet a crossing pair's box grown by the pair's
  // own size (a few rings around it), the repair's working range. Its search for crossings
  // then runs over those alone; the caller checks the whole result anyway.
  std::vector<Mesh::Face_index> near;
  if (crossing) {
    if (crossing->empty() || crossing->size() > kMaxLocalRepairPairs) return std::nullopt;
    auto box_of = [&](int t) {
      core::Bounds b;
      for (int v : mesh.triangles[static_cast<size_t>(t)]) b.add(mesh.positions[static_cast<size_t>(v)]);
      return b;
    };
    std::vector<core::Bounds> regions;
    for (const auto& [a, b] : *crossing) {
      if (a < 0 || b < 0 || a >= mesh.triangle_count() || b >= mesh.triangle_count()) return std::nullopt;
      core::Bounds r = box_of(a);
      r.add(box_of(b));
      const core::Vec3 grow = r.extent();
      r.min -= grow;
      r.max += grow;
      regions.push_back(r);
    }
    for (int t = 0; t < mesh.triangle_count(); ++t) {
      const core::Bounds b = box_of(t);
      if (std::any_of(regions.begin(), regions.end(), [&](const core::Bounds& r) { return boxes_overlap(b, r); }))
        near.push_back(Mesh::Face_index(static_cast<Mesh::size_type>(t)));  // faces are added in the mesh's order
    }
  }
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return std::nullopt;
  try {
    if (!(crossing ? PMP::experimental::remove_self_intersections(near, sm) : PMP::experimental::remove_self_intersections(sm)))
      return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  sm.collect_garbage();
  core::TriangleMesh out = from_surface_mesh(sm);
  if (!keeps_shape(mesh, out)) return std::nullopt;
  return out;
}

namespace {
/// CGAL's almost-degenerate face removal on `sm` (see remove_slivers); false when it threw.
bool remove_slivers_in(Mesh& sm, double max_collapse) {
  try {
    PMP::experimental::remove_almost_degenerate_faces(sm, std::cos(179.0 * CGAL_PI / 180.0), 1000.0, max_collapse);
  } catch (const std::exception&) {
    return false;
  }
  sm.collect_garbage();
  return true;
}

/// CGAL's edge collapses of every edge of `sm` shorter than `min_edge` (see collapse_short_edges).
void collapse_short_edges_in(Mesh& sm, double min_edge) {
  namespace SMS = CGAL::Surface_mesh_simplification;
  SMS::Edge_length_stop_predicate<double> stop(min_edge);
  SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(SMS::Edge_length_cost<Mesh>()).get_placement(SMS::Midpoint_placement<Mesh>()));
  sm.collect_garbage();
}
}  // namespace

core::TriangleMesh remove_slivers(const core::TriangleMesh& mesh, double max_collapse) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm) || !remove_slivers_in(sm, max_collapse)) return mesh;
  return keeps_shape(measure(mesh), measure(sm)) ? from_surface_mesh(sm) : mesh;
}

core::TriangleMesh collapse_short_edges(const core::TriangleMesh& mesh, double min_edge) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return mesh;
  collapse_short_edges_in(sm, min_edge);
  return keeps_shape(measure(mesh), measure(sm)) ? from_surface_mesh(sm) : mesh;
}

core::TriangleMesh tidy_for_float32(const core::TriangleMesh& mesh, double min_edge, double max_collapse) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return mesh;
  const Measure before = measure(sm);
  collapse_short_edges_in(sm, min_edge);
  const Measure collapsed = measure(sm);
  // A step that does not keep the shape is left out, as the two functions alone leave it; the
  // rare ways back convert the mesh again.
  if (!keeps_shape(before, collapsed)) return remove_slivers(mesh, max_collapse);
  if (!remove_slivers_in(sm, max_collapse) || !keeps_shape(collapsed, measure(sm))) return collapse_short_edges(mesh, min_edge);
  return from_surface_mesh(sm);
}

std::optional<core::TriangleMesh> simplify_closed(const core::TriangleMesh& mesh, size_t target) {
  Mesh sm;
  if (!to_surface_mesh(mesh, sm) || !CGAL::is_closed(sm)) return std::nullopt;
  if (sm.number_of_faces() <= target) return mesh;
  namespace SMS = CGAL::Surface_mesh_simplification;
  // A closed triangle mesh has 3/2 edges a face; each collapse removes two faces.
  SMS::Count_stop_predicate<Mesh> stop(3 * target / 2);
  SMS::GarlandHeckbert_plane_policies<Mesh, K> quadrics(sm);
  SMS::Bounded_normal_change_filter<> no_flips;
  try {
    SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(quadrics.get_cost()).get_placement(quadrics.get_placement()).filter(no_flips));
  } catch (const std::exception&) {
    return std::nullopt;
  }
  sm.collect_garbage();
  return from_surface_mesh(sm);
}

bool solids_touch(const core::TriangleMesh& a, const core::TriangleMesh& b) {
  if (!boxes_overlap(a.bounds(), b.bounds())) return false;
  Mesh A, B;
  if (!to_surface_mesh(a, A) || !to_surface_mesh(b, B)) return false;
  try {
    return PMP::do_intersect(A, B, CGAL::parameters::do_overlap_test_of_bounded_sides(true),
                             CGAL::parameters::do_overlap_test_of_bounded_sides(true));
  } catch (const std::exception&) {
    return false;
  }
}

core::Vec3 closest_point(const core::TriangleMesh& mesh, const core::Vec3& p) { return closest_points(mesh, {p}).front(); }

std::vector<core::Vec3> closest_points(const core::TriangleMesh& mesh, const std::vector<core::Vec3>& points) {
  if (mesh.empty()) return points;
  // A triangle soup, so that any mesh (manifold or not) can be asked.
  std::vector<K::Triangle_3> tris;
  tris.reserve(mesh.triangles.size());
  auto P = [&](int i) { return K::Point_3(mesh.positions[i].x(), mesh.positions[i].y(), mesh.positions[i].z()); };
  for (const core::Triangle& t : mesh.triangles) {
    K::Triangle_3 tri(P(t[0]), P(t[1]), P(t[2]));
    if (!tri.is_degenerate()) tris.push_back(tri);
  }
  if (tris.empty()) return points;
  using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<K::Triangle_3>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  std::vector<core::Vec3> out;
  out.reserve(points.size());
  for (const core::Vec3& p : points) {
    const K::Point_3 q = tree.closest_point(K::Point_3(p.x(), p.y(), p.z()));
    out.emplace_back(q.x(), q.y(), q.z());
  }
  return out;
}

}  // namespace anthesis::solid
