// Corefinement unions with CGAL. Unions run on exact constructions (Epeck) from the leaves to
// the root of the union tree, so no rounded intersection point can make a later step's input
// self-intersect (with inexact constructions a cascade of unions crashes CGAL's coplanar
// code); checks of the double-precision inputs use exact predicates only (Epick).
#include "solid/boolean.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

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
#include "solid/cgal_mesh.h"

namespace anthesis::solid {

namespace {
using cgal::ExactMesh;
using cgal::K;
using cgal::Mesh;
using cgal::boxes_overlap;
using cgal::from_surface_mesh;
using cgal::measure;
using cgal::Measure;
using cgal::same_box;
using cgal::to_surface_mesh;
namespace PMP = CGAL::Polygon_mesh_processing;

/// `part` added to `to` as a further component; moved where `to` is still empty (copying a
/// flower's exact mesh costs about 0.3 us a triangle).
void append_mesh(ExactMesh& to, ExactMesh&& part) {
  if (to.is_empty())
    to = std::move(part);
  else
    to += part;
}

/// An exact mesh with its box (in doubles, grown by a hair) and its volume (in doubles).
struct Node {
  ExactMesh mesh;
  core::Bounds box;
  double volume = 0.0;
};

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

core::Problems operand_problems(const core::TriangleMesh& mesh) {
  using core::Problem;
  if (mesh.empty()) return Problem::Empty;
  Mesh sm;
  if (!to_surface_mesh(mesh, sm)) return Problem::NonManifoldEdge;
  if (!CGAL::is_closed(sm)) return Problem::NotClosed;
  for (Mesh::Face_index f : sm.faces())
    if (PMP::is_degenerate_triangle_face(f, sm)) return Problem::Degenerate;
  if (PMP::does_self_intersect(sm)) return Problem::SelfIntersecting;
  if (!PMP::does_bound_a_volume(sm)) return Problem::InsideOut;
  return {};
}

std::string operand_problem_text(core::Problems p) {
  using core::Problem;
  if (p.has(Problem::Empty)) return "empty";
  if (p.has(Problem::NonManifoldEdge)) return "not manifold";
  if (p.has(Problem::NotClosed)) return "not closed";
  if (p.has(Problem::Degenerate)) return "degenerate (a triangle of collinear corners)";
  if (p.has(Problem::SelfIntersecting)) return "self-intersecting";
  if (p.has(Problem::InsideOut)) return "does not bound a volume";
  return "";
}

bool is_boolean_operand(const core::TriangleMesh& mesh, std::string* why) {
  const core::Problems p = operand_problems(mesh);
  if (why) *why = operand_problem_text(p);
  return p.none();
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

}  // namespace anthesis::solid
