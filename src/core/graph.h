#pragma once
/// Graphs in compressed sparse row form and Dijkstra's shortest paths over them, or over a
/// graph that exists only as a neighbour callback (a voxel grid's 26 neighbours need no list).
#include <functional>
#include <limits>
#include <queue>
#include <span>
#include <utility>
#include <vector>

#include "core/error.h"

namespace anthesis::core {

/// Compressed sparse row adjacency: the arcs leaving v are targets[offsets[v] .. offsets[v + 1]).
struct CsrGraph {
  std::vector<int> offsets{0};  ///< vertex_count() + 1 entries, non-decreasing, from 0
  std::vector<int> targets;     ///< arc heads, for each vertex in the order its edges were given

  int vertex_count() const { return static_cast<int>(offsets.size()) - 1; }
  int arc_count() const { return static_cast<int>(targets.size()); }
  int degree(int v) const { return offsets[v + 1] - offsets[v]; }
  std::span<const int> neighbours(int v) const { return {targets.data() + offsets[v], targets.data() + offsets[v + 1]}; }
};

enum class Direction {
  directed,   ///< edge (a, b) is the arc a -> b
  undirected  ///< edge (a, b) is the arcs a -> b and b -> a
};

/// The graph of `edges` on vertices [0, vertex_count); each vertex lists its arcs in the order of
/// the edges that make them. Throws InputError when an edge names a vertex outside the range.
CsrGraph csr_graph(int vertex_count, const std::vector<std::pair<int, int>>& edges, Direction direction);

struct DijkstraOptions {
  std::vector<int> targets;          ///< vertices to stop at; empty: search everything reachable
  bool stop_at_first_target = false; ///< stop when one target is settled, not when all are
  double max_distance = std::numeric_limits<double>::infinity();  ///< vertices farther are not reached (cost units)
};

/// Shortest distances and the tree that realises them.
struct ShortestPaths {
  std::vector<double> distance;  ///< cost units; infinity where not reached
  std::vector<int> previous;     ///< the vertex before each on its path; -1 at sources and where not reached
  /// Distances below this are exact, and so are those of the targets settled; a vertex reached at
  /// or beyond it holds an upper bound. Infinity unless the search stopped early at its targets.
  double exact_below = std::numeric_limits<double>::infinity();
  int settled = 0;               ///< vertices taken from the queue (a measure of the work done)
  bool stopped_early = false;    ///< the search stopped at its targets, not when the queue ran dry

  /// The vertices from a source to `target` along `previous`; empty when `target` was not
  /// reached. Throws InputError when `target` is not a vertex.
  std::vector<int> path_to(int target) const;
};

/// Cost of the arc from -> to: >= 0, or infinity for an arc that must not be used.
using ArcCost = std::function<double(int from, int to)>;

/// Dijkstra from `sources` (each at distance 0) over `graph`. Vertices leave the queue in
/// (distance, index) order and a distance is replaced only by a strictly smaller one, so of
/// equal paths a vertex keeps the predecessor that left the queue first, whatever the order of
/// the arcs. Throws InputError for a source outside the graph or a negative cost; a NaN cost
/// leaves its arc unused.
ShortestPaths dijkstra(const CsrGraph& graph, const std::vector<int>& sources, const ArcCost& cost,
                       const DijkstraOptions& opt = {});

namespace detail {
/// Checks the sources and targets and sets up the result and the target marks.
void dijkstra_start(int vertex_count, const std::vector<int>& sources, const DijkstraOptions& opt, ShortestPaths& r,
                    std::vector<char>& is_target);
[[noreturn]] void negative_cost(int from, int to, double cost);
}  // namespace detail

/// Dijkstra over a graph given by `neighbours(v, emit)`, which calls `emit(w, cost)` for each arc
/// v -> w in a fixed order. Same rules and result as `dijkstra` above; the template lets the
/// compiler inline both callbacks, which is what a search over millions of voxels wants.
template <typename Neighbours>
ShortestPaths dijkstra_implicit(int vertex_count, const std::vector<int>& sources, Neighbours&& neighbours,
                                const DijkstraOptions& opt = {}) {
  ShortestPaths r;
  std::vector<char> is_target;
  detail::dijkstra_start(vertex_count, sources, opt, r, is_target);
  // One target (a path's end, the common case) is compared, not marked in a vertex-sized array.
  const int single = opt.targets.size() == 1 ? opt.targets[0] : -1;
  size_t targets_left = single >= 0 ? 1 : 0;
  if (single < 0)
    for (char t : is_target) targets_left += t != 0;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (int s : sources)
    if (r.distance[s] != 0.0) {  // a repeated source is queued once: its second pop changes nothing
      r.distance[s] = 0.0;
      q.emplace(0.0, s);
    }
  while (!q.empty()) {
    const double d = q.top().first;
    const int v = q.top().second;
    q.pop();
    if (d > r.distance[v]) continue;  // stale: v was reached again by a shorter path
    ++r.settled;
    if (targets_left > 0 && (single >= 0 ? v == single : is_target[v] != 0)) {
      if (single < 0) is_target[v] = 0;
      if (--targets_left == 0 || opt.stop_at_first_target) {
        r.exact_below = d;
        r.stopped_early = true;
        return r;
      }
    }
    neighbours(v, [&](int w, double c) {
      if (c < 0.0) detail::negative_cost(v, w, c);
      const double nd = d + c;
      if (nd < r.distance[w] && nd <= opt.max_distance) {
        r.distance[w] = nd;
        r.previous[w] = v;
        q.emplace(nd, w);
      }
    });
  }
  return r;
}

/// A* from `source` to `target` over the same implicit graph: vertices leave the queue by
/// distance plus `heuristic(v)`, a lower bound of v's remaining cost to the target that must be
/// consistent (h(v) <= cost(v, w) + h(w), h(target) = 0), so the path found is a shortest one.
/// Of equal keys the vertex farther from the source leaves first, which keeps a search among
/// many equal paths (a grid's) from widening. The target's distance is exact; other vertices hold
/// upper bounds. Equal-cost paths may differ from Dijkstra's.
template <typename Neighbours, typename Heuristic>
ShortestPaths astar_implicit(int vertex_count, int source, int target, Neighbours&& neighbours, Heuristic&& heuristic) {
  ShortestPaths r;
  std::vector<char> unused;  // no target marks: the one target is compared
  if (target < 0 || target >= vertex_count)
    throw InputError("astar target = " + std::to_string(target) + " is outside [0, " + std::to_string(vertex_count - 1) + "]");
  detail::dijkstra_start(vertex_count, {source}, {}, r, unused);
  struct Item {
    double key, g;
    int v;
    bool operator>(const Item& o) const { return key > o.key || (key == o.key && (g < o.g || (g == o.g && v > o.v))); }
  };
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  r.distance[source] = 0.0;
  q.push({heuristic(source), 0.0, source});
  while (!q.empty()) {
    const Item top = q.top();
    q.pop();
    if (top.g > r.distance[top.v]) continue;  // stale
    ++r.settled;
    if (top.v == target) {
      r.exact_below = 0.0;  // only the target's distance is known exact
      r.stopped_early = true;
      return r;
    }
    neighbours(top.v, [&](int w, double c) {
      if (c < 0.0) detail::negative_cost(top.v, w, c);
      const double nd = top.g + c;
      if (nd < r.distance[w]) {
        r.distance[w] = nd;
        r.previous[w] = top.v;
        q.push({nd + heuristic(w), nd, w});
      }
    });
  }
  return r;
}

}  // namespace anthesis::core
