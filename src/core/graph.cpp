#include "core/graph.h"

#include <algorithm>
#include <limits>
#include <string>

#include "core/error.h"

namespace anthesis::core {

CsrGraph csr_graph(int vertex_count, const std::vector<std::pair<int, int>>& edges, Direction direction) {
  if (vertex_count < 0) throw InputError("graph vertex_count = " + std::to_string(vertex_count) + " is negative");
  const bool both = direction == Direction::undirected;
  if (edges.size() * (both ? 2 : 1) > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw InputError("graph of " + std::to_string(edges.size()) + " edges has more arcs than an int counts");
  CsrGraph g;
  g.offsets.assign(static_cast<size_t>(vertex_count) + 1, 0);
  for (size_t i = 0; i < edges.size(); ++i) {
    const auto [a, b] = edges[i];
    if (a < 0 || a >= vertex_count || b < 0 || b >= vertex_count)
      throw InputError("graph edge " + std::to_string(i) + " = (" + std::to_string(a) + ", " + std::to_string(b) +
                       ") has a vertex outside [0, " + std::to_string(vertex_count - 1) + "]");
    ++g.offsets[a + 1];
    if (both) ++g.offsets[b + 1];
  }
  for (int v = 0; v < vertex_count; ++v) g.offsets[v + 1] += g.offsets[v];
  // A counting sort that keeps the edge order within each vertex, which is what fixes the ties.
  g.targets.resize(static_cast<size_t>(g.offsets.back()));
  std::vector<int> cursor(g.offsets.begin(), g.offsets.end() - 1);
  for (const auto& [a, b] : edges) {
    g.targets[cursor[a]++] = b;
    if (both) g.targets[cursor[b]++] = a;
  }
  return g;
}

std::vector<int> ShortestPaths::path_to(int target) const {
  if (target < 0 || static_cast<size_t>(target) >= distance.size())
    throw InputError("path target = " + std::to_string(target) + " is outside [0, " + std::to_string(static_cast<long>(distance.size()) - 1) + "]");
  std::vector<int> path;
  if (!(distance[target] < std::numeric_limits<double>::infinity())) return path;
  for (int v = target; v >= 0; v = previous[v]) path.push_back(v);
  std::reverse(path.begin(), path.end());
  return path;
}

ShortestPaths dijkstra(const CsrGraph& graph, const std::vector<int>& sources, const ArcCost& cost, const DijkstraOptions& opt) {
  if (!cost) throw InputError("dijkstra: the arc cost callback is empty");
  return dijkstra_implicit(graph.vertex_count(), sources,
                           [&](int v, auto&& emit) {
                             for (int a = graph.offsets[v]; a < graph.offsets[v + 1]; ++a) {
                               const int w = graph.targets[a];
                               emit(w, cost(v, w));
                             }
                           },
                           opt);
}

namespace detail {

void dijkstra_start(int n, const std::vector<int>& sources, const DijkstraOptions& opt, ShortestPaths& r, std::vector<char>& is_target) {
  if (n < 0) throw InputError("dijkstra vertex_count = " + std::to_string(n) + " is negative");
  const auto check = [n](const char* what, size_t i, int v) {
    if (v < 0 || v >= n)
      throw InputError(std::string("dijkstra ") + what + "[" + std::to_string(i) + "] = " + std::to_string(v) + " is outside [0, " +
                       std::to_string(n - 1) + "]");
  };
  for (size_t i = 0; i < sources.size(); ++i) check("sources", i, sources[i]);
  for (size_t i = 0; i < opt.targets.size(); ++i) check("targets", i, opt.targets[i]);
  if (!(opt.max_distance >= 0.0))
    throw InputError("dijkstra max_distance = " + std::to_string(opt.max_distance) + " is not >= 0");
  r.distance.assign(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  r.previous.assign(static_cast<size_t>(n), -1);
  if (opt.targets.size() > 1) {  // one target is compared instead (dijkstra_implicit)
    is_target.assign(static_cast<size_t>(n), 0);
    for (int t : opt.targets) is_target[t] = 1;
  }
}

void negative_cost(int from, int to, double cost) {
  throw InputError("dijkstra cost(" + std::to_string(from) + ", " + std::to_string(to) + ") = " + std::to_string(cost) +
                   " is negative");
}

}  // namespace detail

}  // namespace anthesis::core
