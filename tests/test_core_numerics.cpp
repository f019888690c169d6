// Shared numerics of core: graphs and Dijkstra, the sparse symmetric solver, the optimisers and
// the rigid fits, each against brute force or an analytic case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/graph.h"
#include "core/laplacian.h"
#include "core/mesh_edges.h"
#include "core/optimize.h"
#include "core/random.h"
#include "core/rigid_fit.h"
#include "core/shapes.h"
#include "core/sparse_solve.h"

using namespace anthesis;
using namespace anthesis::core;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct RandomGraph {
  int n = 0;
  std::vector<std::pair<int, int>> edges;
  std::vector<double> cost;  // one an edge; the same both ways on an undirected graph
  Direction direction = Direction::directed;
};

// Bellman-Ford over the edge list: the independent answer for Dijkstra.
std::vector<double> bellman_ford(const RandomGraph& g, const std::vector<int>& sources) {
  std::vector<double> d(g.n, kInf);
  for (int s : sources) d[s] = 0.0;
  for (int round = 0; round < g.n; ++round) {
    bool changed = false;
    for (size_t e = 0; e < g.edges.size(); ++e) {
      const auto [a, b] = g.edges[e];
      const auto relax = [&](int u, int v) {
        if (d[u] + g.cost[e] < d[v]) d[v] = d[u] + g.cost[e], changed = true;
      };
      relax(a, b);
      if (g.direction == Direction::undirected) relax(b, a);
    }
    if (!changed) break;
  }
  return d;
}

// The cost of arc u -> v: the cheapest edge between them (parallel edges are allowed).
double arc_cost(const RandomGraph& g, int u, int v) {
  double c = kInf;
  for (size_t e = 0; e < g.edges.size(); ++e) {
    const auto [a, b] = g.edges[e];
    if ((a == u && b == v) || (g.direction == Direction::undirected && a == v && b == u)) c = std::min(c, g.cost[e]);
  }
  return c;
}

RandomGraph random_graph(Random& rng, bool integer_costs) {
  RandomGraph g;
  g.n = rng.range(1, 30);
  g.direction = rng.uniform() < 0.5 ? Direction::directed : Direction::undirected;
  // Sparse enough that some vertices are unreachable, dense enough for many ties.
  const int m = rng.range(0, 2 * g.n);
  for (int i = 0; i < m; ++i) {
    g.edges.emplace_back(rng.range(0, g.n - 1), rng.range(0, g.n - 1));
    g.cost.push_back(integer_costs ? rng.range(0, 4) : rng.uniform(0.0, 2.0));
  }
  return g;
}

// The cost callback of a random graph: arc costs from the cheapest parallel edge.
ArcCost cost_of(const RandomGraph& g) {
  return [&g](int u, int v) { return arc_cost(g, u, v); };
}

// The implementation of shortest_edge_paths before it moved onto core::dijkstra, kept verbatim
// as the reference its results must match bit for bit.
EdgePaths former_shortest_edge_paths(const std::vector<Triangle>& triangles, size_t n, const std::vector<int>& sources,
                                     const std::function<double(int, int)>& length) {
  std::vector<std::vector<int>> adj(n);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) {
      adj[t[k]].push_back(t[(k + 1) % 3]);
      adj[t[(k + 1) % 3]].push_back(t[k]);
    }
  EdgePaths r;
  r.distance.assign(n, std::numeric_limits<double>::infinity());
  r.previous.assign(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (int s : sources)
    if (s >= 0 && static_cast<size_t>(s) < n) {
      r.distance[s] = 0.0;
      q.emplace(0.0, s);
    }
  while (!q.empty()) {
    const auto [d, v] = q.top();
    q.pop();
    if (d > r.distance[v]) continue;
    for (int w : adj[v]) {
      const double nd = d + length(v, w);
      if (nd < r.distance[w]) {
        r.distance[w] = nd;
        r.previous[w] = v;
        q.emplace(nd, w);
      }
    }
  }
  return r;
}

TriangleMesh grid_mesh(int nx, int ny, double h) {
  TriangleMesh m;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) m.positions.emplace_back(i * h, j * h, 0.0);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      m.add_triangle(a, b, d);
      m.add_triangle(a, d, c);
    }
  return m;
}

}  // namespace

// ---- graphs -------------------------------------------------------------------------------

TEST(Graph, CsrKeepsTheEdgeOrderOfEachVertex) {
  const std::vector<std::pair<int, int>> edges{{0, 2}, {1, 0}, {0, 1}, {2, 2}};
  const CsrGraph d = csr_graph(4, edges, Direction::directed);
  EXPECT_EQ(d.offsets, (std::vector<int>{0, 2, 3, 4, 4}));
  EXPECT_EQ(d.targets, (std::vector<int>{2, 1, 0, 2}));
  EXPECT_EQ(d.arc_count(), 4);
  EXPECT_EQ(d.degree(3), 0);
  const CsrGraph u = csr_graph(4, edges, Direction::undirected);
  EXPECT_EQ(u.offsets, (std::vector<int>{0, 3, 5, 8, 8}));
  EXPECT_EQ(u.targets, (std::vector<int>{2, 1, 1, 0, 0, 0, 2, 2}));
  const auto n0 = u.neighbours(0);
  EXPECT_EQ(std::vector<int>(n0.begin(), n0.end()), (std::vector<int>{2, 1, 1}));
  EXPECT_THROW(csr_graph(3, {{0, 3}}, Direction::directed), InputError);
  EXPECT_THROW(csr_graph(3, {{-1, 0}}, Direction::undirected), InputError);
  EXPECT_EQ(csr_graph(0, {}, Direction::directed).vertex_count(), 0);
}

TEST(Graph, DijkstraEqualsBellmanFordOnRandomGraphs) {
  Random rng(20240611);
  int unreachable = 0, multi_source = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const bool integer = trial % 2 == 0;  // integer costs: exact sums and many equal paths
    const RandomGraph g = random_graph(rng, integer);
    std::vector<int> sources;
    const int ns = rng.range(0, 3);
    for (int i = 0; i < ns; ++i) sources.push_back(rng.range(0, g.n - 1));
    multi_source += ns > 1;
    const CsrGraph csr = csr_graph(g.n, g.edges, g.direction);
    const ArcCost cost = cost_of(g);
    const ShortestPaths p = dijkstra(csr, sources, cost);
    const std::vector<double> truth = bellman_ford(g, sources);
    ASSERT_EQ(p.distance.size(), static_cast<size_t>(g.n));
    EXPECT_FALSE(p.stopped_early);
    for (int v = 0; v < g.n; ++v) {
      if (truth[v] == kInf) {
        ++unreachable;
        EXPECT_EQ(p.distance[v], kInf) << "trial " << trial << " vertex " << v;
        EXPECT_EQ(p.previous[v], -1);
        EXPECT_TRUE(p.path_to(v).empty());
        continue;
      }
      if (integer)
        EXPECT_EQ(p.distance[v], truth[v]) << "trial " << trial << " vertex " << v;
      else
        EXPECT_NEAR(p.distance[v], truth[v], 1e-12) << "trial " << trial << " vertex " << v;
      // The path along `previous` starts at a source and costs the distance found.
      const std::vector<int> path = p.path_to(v);
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.back(), v);
      EXPECT_NE(std::find(sources.begin(), sources.end(), path.front()), sources.end());
      double along = 0.0;
      for (size_t i = 1; i < path.size(); ++i) along += arc_cost(g, path[i - 1], path[i]);
      EXPECT_NEAR(along, p.distance[v], 1e-12);
    }
  }
  EXPECT_GT(unreachable, 100);  // the random graphs do exercise unreachable vertices
  EXPECT_GT(multi_source, 50);
}

TEST(Graph, DijkstraStopsAtTargetsWithTheirExactDistances) {
  Random rng(77);
  int stopped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const RandomGraph g = random_graph(rng, trial % 2 == 0);
    const CsrGraph csr = csr_graph(g.n, g.edges, g.direction);
    const ArcCost cost = cost_of(g);
    const std::vector<int> sources{rng.range(0, g.n - 1)};
    const ShortestPaths full = dijkstra(csr, sources, cost);
    DijkstraOptions opt;
    for (int i = rng.range(1, 3); i > 0; --i) opt.targets.push_back(rng.range(0, g.n - 1));
    const ShortestPaths part = dijkstra(csr, sources, cost, opt);
    stopped += part.stopped_early;
    EXPECT_LE(part.settled, full.settled);
    for (int t : opt.targets) EXPECT_EQ(part.distance[t], full.distance[t]) << "trial " << trial;
    for (int v = 0; v < g.n; ++v) {
      if (part.distance[v] < part.exact_below) {
        EXPECT_EQ(part.distance[v], full.distance[v]);
      }
      EXPECT_GE(part.distance[v], full.distance[v]);  // elsewhere an upper bound
    }
    // The first target settled is a nearest one.
    opt.stop_at_first_target = true;
    const ShortestPaths first = dijkstra(csr, sources, cost, opt);
    double nearest = kInf;
    for (int t : opt.targets) nearest = std::min(nearest, full.distance[t]);
    double found = kInf;
    for (int t : opt.targets) found = std::min(found, first.distance[t]);
    EXPECT_EQ(found, nearest);
    if (first.stopped_early) {
      EXPECT_EQ(first.exact_below, nearest);
    }
  }
  EXPECT_GT(stopped, 100);
}

TEST(Graph, DijkstraMaxDistanceAndSeveralSources) {
  // A path 0 - 1 - ... - 9 of unit edges, sources at both ends.
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i + 1 < 10; ++i) edges.emplace_back(i, i + 1);
  const CsrGraph g = csr_graph(10, edges, Direction::undirected);
  const ArcCost unit = [](int, int) { return 1.0; };
  const ShortestPaths p = dijkstra(g, {0, 9, 0}, unit);
  for (int v = 0; v < 10; ++v) EXPECT_EQ(p.distance[v], std::min(v, 9 - v));
  EXPECT_EQ(p.path_to(3), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(p.path_to(7), (std::vector<int>{9, 8, 7}));
  EXPECT_EQ(p.path_to(9), (std::vector<int>{9}));
  DijkstraOptions opt;
  opt.max_distance = 2.0;
  const ShortestPaths near = dijkstra(g, {0}, unit, opt);
  for (int v = 0; v < 10; ++v) EXPECT_EQ(near.distance[v], v <= 2 ? v : kInf);
  EXPECT_EQ(near.previous[3], -1);
  // No sources: nothing is reached.
  const ShortestPaths none = dijkstra(g, {}, unit);
  EXPECT_EQ(std::count(none.distance.begin(), none.distance.end(), kInf), 10);
  // A NaN cost leaves its arc unused; an infinite one too.
  const ShortestPaths cut = dijkstra(g, {0}, [](int a, int b) { return std::min(a, b) == 4 ? std::nan("") : 1.0; });
  EXPECT_EQ(cut.distance[4], 4.0);
  EXPECT_EQ(cut.distance[5], kInf);
  EXPECT_THROW(dijkstra(g, {10}, unit), InputError);
  EXPECT_THROW(dijkstra(g, {-1}, unit), InputError);
  EXPECT_THROW(dijkstra(g, {0}, [](int, int) { return -1.0; }), InputError);
  opt.max_distance = -1.0;
  EXPECT_THROW(dijkstra(g, {0}, unit, opt), InputError);
  EXPECT_THROW(p.path_to(10), InputError);
}

TEST(Graph, ImplicitVoxelGridMatchesCsrAndTheOctileDistance) {
  // A 26-neighbour grid given only by a callback, against the same grid built as a CsrGraph,
  // and against the closed form of the shortest 26-connected path with Euclidean steps:
  // with sorted offsets a >= b >= c, c sqrt(3) + (b - c) sqrt(2) + (a - b).
  const int nx = 9, ny = 7, nz = 6, n = nx * ny * nz;
  const auto id = [&](int x, int y, int z) { return (z * ny + y) * nx + x; };
  const auto neighbours = [&](int v, auto&& emit) {
    const int x = v % nx, y = (v / nx) % ny, z = v / (nx * ny);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const int X = x + dx, Y = y + dy, Z = z + dz;
          if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz) continue;
          emit(id(X, Y, Z), std::sqrt(double(dx * dx + dy * dy + dz * dz)));
        }
  };
  const ShortestPaths implicit = dijkstra_implicit(n, {id(0, 0, 0)}, neighbours);
  std::vector<std::pair<int, int>> arcs;
  for (int v = 0; v < n; ++v) neighbours(v, [&](int w, double) { arcs.emplace_back(v, w); });
  const CsrGraph g = csr_graph(n, arcs, Direction::directed);
  const ShortestPaths csr = dijkstra(g, {id(0, 0, 0)}, [&](int a, int b) {
    const int d = std::abs(a % nx - b % nx) + std::abs((a / nx) % ny - (b / nx) % ny) + std::abs(a / (nx * ny) - b / (nx * ny));
    return std::sqrt(double(d));
  });
  EXPECT_EQ(implicit.distance, csr.distance);
  EXPECT_EQ(implicit.previous, csr.previous);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        int s[3] = {x, y, z};
        std::sort(s, s + 3, std::greater<>());
        const double octile = s[2] * std::sqrt(3.0) + (s[1] - s[2]) * std::sqrt(2.0) + (s[0] - s[1]);
        EXPECT_NEAR(implicit.distance[id(x, y, z)], octile, 1e-12);
      }
  // Early stop at the far corner settles fewer voxels than the whole grid.
  DijkstraOptions opt;
  opt.targets = {id(4, 3, 2)};
  const ShortestPaths part = dijkstra_implicit(n, {id(0, 0, 0)}, neighbours, opt);
  EXPECT_TRUE(part.stopped_early);
  EXPECT_LT(part.settled, implicit.settled / 2);
  EXPECT_EQ(part.distance[id(4, 3, 2)], implicit.distance[id(4, 3, 2)]);
  EXPECT_EQ(part.path_to(id(4, 3, 2)), implicit.path_to(id(4, 3, 2)));
}

// A* with the straight-line distance (consistent for Euclidean steps) on a grid with a wall and
// random obstacles: the same distance to every target as Dijkstra, a valid path of that cost,
// and fewer vertices settled.
TEST(Graph, AStarFindsDijkstrasDistanceSettlingFewer) {
  const int nx = 24, ny = 20, nz = 8, n = nx * ny * nz;
  const auto id = [&](int x, int y, int z) { return (z * ny + y) * nx + x; };
  std::vector<char> blocked(static_cast<size_t>(n), 0);
  Random rng(7);
  for (int v = 0; v < n; ++v) blocked[static_cast<size_t>(v)] = rng.uniform(0, 1) < 0.2;
  for (int y = 0; y < ny - 3; ++y)
    for (int z = 0; z < nz; ++z) blocked[static_cast<size_t>(id(12, y, z))] = 1;  // a wall with a gap at the far side
  const auto pos = [&](int v) { return Vec3(v % nx, (v / nx) % ny, v / (nx * ny)); };
  const auto neighbours = [&](int v, auto&& emit) {
    const int x = v % nx, y = (v / nx) % ny, z = v / (nx * ny);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int X = x + dx, Y = y + dy, Z = z + dz;
          if ((!dx && !dy && !dz) || X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz || blocked[static_cast<size_t>(id(X, Y, Z))]) continue;
          emit(id(X, Y, Z), std::sqrt(double(dx * dx + dy * dy + dz * dz)));
        }
  };
  const int source = id(1, 1, 1);
  blocked[static_cast<size_t>(source)] = 0;
  const ShortestPaths all = dijkstra_implicit(n, {source}, neighbours);
  int checked = 0;
  for (const int target : {id(22, 2, 6), id(20, 18, 3), id(5, 17, 7), id(23, 0, 0)}) {
    if (blocked[static_cast<size_t>(target)] || std::isinf(all.distance[static_cast<size_t>(target)])) continue;
    const Vec3 goal = pos(target);
    const ShortestPaths a = astar_implicit(n, source, target, neighbours, [&](int v) { return (pos(v) - goal).norm(); });
    EXPECT_NEAR(a.distance[static_cast<size_t>(target)], all.distance[static_cast<size_t>(target)], 1e-9);
    const std::vector<int> path = a.path_to(target);
    ASSERT_GE(path.size(), 2u);
    EXPECT_EQ(path.front(), source);
    double length = 0;
    for (size_t i = 1; i < path.size(); ++i) {
      EXPECT_FALSE(blocked[static_cast<size_t>(path[i])]);
      EXPECT_LT((pos(path[i]) - pos(path[i - 1])).lpNorm<Eigen::Infinity>(), 1.5) << "a grid step";
      length += (pos(path[i]) - pos(path[i - 1])).norm();
    }
    EXPECT_NEAR(length, all.distance[static_cast<size_t>(target)], 1e-9);
    EXPECT_LT(a.settled, all.settled);
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST(Graph, ShortestEdgePathsUnchangedBitForBit) {
  // Unit lengths make nearly every vertex a tie between several predecessors: `previous` shows
  // whether the neighbour order and the queue order were kept.
  const TriangleMesh sphere = icosphere(1.0, 3);
  const TriangleMesh grid = grid_mesh(23, 17, 0.01);
  Random rng(5);
  for (const TriangleMesh* m : {&sphere, &grid}) {
    const auto euclid = [m](int a, int b) { return (m->positions[a] - m->positions[b]).norm(); };
    const auto unit = [](int, int) { return 1.0; };
    // Lengths rounded to a few values: ties between unequal paths too.
    const auto bumpy = [m](int a, int b) { return std::round(8.0 * (m->positions[a] - m->positions[b]).norm() / 0.01); };
    const std::vector<std::vector<int>> source_sets{{0},
                                                    {m->vertex_count() - 1, 3, 3},
                                                    {-4, 7, m->vertex_count() + 2, 11},
                                                    {rng.range(0, m->vertex_count() - 1), rng.range(0, m->vertex_count() - 1)},
                                                    {}};
    for (const auto& sources : source_sets)
      for (const std::function<double(int, int)>& length : {std::function<double(int, int)>(euclid), std::function<double(int, int)>(unit),
                                                            std::function<double(int, int)>(bumpy)}) {
        const EdgePaths now = shortest_edge_paths(m->triangles, m->positions.size(), sources, length);
        const EdgePaths before = former_shortest_edge_paths(m->triangles, m->positions.size(), sources, length);
        EXPECT_EQ(now.distance, before.distance);
        EXPECT_EQ(now.previous, before.previous);
      }
  }
}

// ---- sparse symmetric solve ---------------------------------------------------------------

TEST(SparseSolve, LaplacianPlusMassResidualWithManyRightHandSidesAndReuse) {
  // 2562 vertices on a unit sphere. The residual reached is about the machine epsilon times the
  // condition number, so the shifts keep that near 1e4-1e5: L + eps M with eps = 1e-3 on a sphere
  // of 5 cm has a condition number near 1e9 and a residual near 1e-9.
  const TriangleMesh m = icosphere(1.0, 4);
  const SparseMatrix L = cotangent_laplacian(m), M = mass_matrix(m);
  Random rng(3);
  Eigen::MatrixXd b(m.vertex_count(), 5);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = rng.uniform(-1.0, 1.0);
  SymmetricSolver solver;
  EXPECT_FALSE(solver.ok());
  const double t = 6e-3;  // heat-method time step, m^2: the mean edge length squared (Crane et al. 2013)
  const SparseMatrix a = M + t * L;
  const FactorReport rep = solver.factor(a);
  ASSERT_TRUE(rep.ok()) << rep.message;
  EXPECT_EQ(rep.size, m.vertex_count());
  EXPECT_FALSE(rep.reused_analysis);
  EXPECT_EQ(rep.negative_pivots, 0);
  EXPECT_GT(rep.factor_nonzeros, rep.matrix_nonzeros / 2);
  const Eigen::MatrixXd x = solver.solve(b);
  for (int j = 0; j < b.cols(); ++j) EXPECT_LT((a * x.col(j) - b.col(j)).norm() / b.col(j).norm(), 1e-10) << "column " << j;
  const Eigen::VectorXd x0 = solver.solve(Eigen::VectorXd(b.col(0)));
  EXPECT_LT((x0 - x.col(0)).norm(), 1e-14 * x.col(0).norm());
  // Same pattern, new values: the ordering is kept and the answer is that of the new matrix.
  const SparseMatrix a2 = L + 0.1 * M;
  const FactorReport rep2 = solver.factor(a2);
  ASSERT_TRUE(rep2.ok()) << rep2.message;
  EXPECT_TRUE(rep2.reused_analysis);
  const Eigen::MatrixXd x2 = solver.solve(b);
  for (int j = 0; j < b.cols(); ++j) EXPECT_LT((a2 * x2.col(j) - b.col(j)).norm() / b.col(j).norm(), 1e-10) << "column " << j;
  // Constants are the null space of L: (L + eps M) 1 = eps M 1.
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(m.vertex_count());
  EXPECT_LT((solver.solve(0.1 * (M * ones)) - ones).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(SparseSolve, SingularAndIndefiniteAreReported) {
  const TriangleMesh m = icosphere(1.0, 3);
  const SparseMatrix L = cotangent_laplacian(m), M = mass_matrix(m);
  SymmetricSolver solver;
  const FactorReport singular = solver.factor(L);  // constants in its null space
  EXPECT_EQ(singular.status, FactorStatus::singular) << singular.message << " min pivot " << singular.min_pivot;
  EXPECT_FALSE(singular.message.empty());
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Ones(m.vertex_count())), InputError);
  const SparseMatrix u = uniform_laplacian(m);
  EXPECT_EQ(solver.factor(u).status, FactorStatus::singular);
  // Indefinite: L shifted down past its smallest nonzero eigenvalue.
  const FactorReport indefinite = solver.factor(SparseMatrix(L - 2.0 * M));
  EXPECT_EQ(indefinite.status, FactorStatus::not_positive_definite) << indefinite.message;
  EXPECT_GT(indefinite.negative_pivots, 0);
  EXPECT_EQ(solver.factor(SparseMatrix(-(L + 1e-2 * M))).status, FactorStatus::not_positive_definite);
  // An exactly zero pivot.
  SparseMatrix z(2, 2);
  z.insert(0, 0) = 0.0;
  z.insert(1, 1) = 1.0;
  EXPECT_EQ(solver.factor(z).status, FactorStatus::singular);
  // A small positive definite matrix after all that: the solver recovers.
  SparseMatrix s(2, 2);
  s.insert(0, 0) = 4.0;
  s.insert(0, 1) = 1.0;
  s.insert(1, 0) = 1.0;
  s.insert(1, 1) = 3.0;
  ASSERT_TRUE(solver.factor(s).ok());
  const Eigen::VectorXd x = solver.solve(Eigen::Vector2d(1.0, 2.0).eval());
  EXPECT_NEAR(x(0), 1.0 / 11.0, 1e-15);
  EXPECT_NEAR(x(1), 7.0 / 11.0, 1e-15);
  // The smallest pivot of L + t M stays clear of the tolerance for small t.
  for (double t : {1e-2, 1e-4, 1e-6, 1e-8}) {
    const FactorReport r = solver.factor(SparseMatrix(L + t * M));
    EXPECT_TRUE(r.ok()) << "t = " << t << ": " << r.message;
    EXPECT_GT(r.min_pivot / r.max_pivot, 1e-10) << "t = " << t;
  }
}

TEST(SparseSolve, BadInputThrows) {
  SymmetricSolver solver;
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Ones(2)), InputError);  // not factored
  EXPECT_THROW(solver.factor(SparseMatrix(2, 3)), InputError);
  SparseMatrix asym(2, 2);
  asym.insert(0, 0) = 2.0;
  asym.insert(0, 1) = 1.0;
  asym.insert(1, 1) = 2.0;
  EXPECT_THROW(solver.factor(asym), InputError);
  SparseMatrix nan(2, 2);
  nan.insert(0, 0) = std::nan("");
  nan.insert(1, 1) = 1.0;
  EXPECT_THROW(solver.factor(nan), InputError);
  SparseMatrix id(3, 3);
  id.setIdentity();
  ASSERT_TRUE(solver.factor(id).ok());
  EXPECT_THROW(solver.solve(Eigen::VectorXd::Ones(2)), InputError);
  EXPECT_THROW(solver.solve(Eigen::MatrixXd::Ones(4, 2)), InputError);
  EXPECT_THROW(solver.solve(Eigen::Vector3d(1.0, kInf, 0.0).eval()), InputError);
  const SymmetricSolver moved = std::move(solver);
  EXPECT_TRUE(moved.ok());
  EXPECT_EQ(moved.solve(Eigen::Vector3d(1.0, 2.0, 3.0).eval()), Eigen::Vector3d(1.0, 2.0, 3.0));
}

// ---- optimisation -------------------------------------------------------------------------

namespace {

// The extended Rosenbrock function sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, minimum 0 at
// all ones (Nocedal and Wright, 2nd ed., Eq. 9.45 for n = 2).
double rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  double f = 0.0;
  g.setZero(x.size());
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double a = x(i + 1) - x(i) * x(i), b = 1.0 - x(i);
    f += 100.0 * a * a + b * b;
    g(i) += -400.0 * a * x(i) - 2.0 * b;
    g(i + 1) += 200.0 * a;
  }
  return f;
}

}  // namespace

TEST(Optimize, LbfgsFindsTheRosenbrockMinimum) {
  for (int n : {2, 10}) {
    Eigen::VectorXd x0(n);
    for (int i = 0; i < n; ++i) x0(i) = i % 2 == 0 ? -1.2 : 1.0;
    const MinimizeResult r = minimize_lbfgs(rosenbrock, x0);
    EXPECT_TRUE(r.converged) << "n = " << n << ": " << r.message << " after " << r.iterations << " iterations, gradient " << r.gradient_norm;
    EXPECT_LT((r.x - Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff(), 1e-6) << "n = " << n << ": " << r.x.transpose();
    EXPECT_LT(r.value, 1e-12);
    EXPECT_GT(r.initial_value, 1.0);
    EXPECT_GT(r.iterations, 5);
    EXPECT_GE(r.evaluations, r.iterations);
    EXPECT_LT(r.gradient_norm, 1e-6);
  }
}

TEST(Optimize, LbfgsCallbackStopsAndErrorsReachTheCaller) {
  Eigen::VectorXd x0(2);
  x0 << -1.2, 1.0;
  LbfgsOptions opt;
  int calls = 0;
  opt.callback = [&](int iteration, double) {
    ++calls;
    return iteration < 3;
  };
  const MinimizeResult r = minimize_lbfgs(rosenbrock, x0, opt);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.message, "stopped by the callback");
  EXPECT_LE(r.iterations, 3);
  EXPECT_GT(calls, 0);
  // An exception thrown by the objective stops the search and reaches the caller unchanged.
  int evaluations = 0;
  const ObjectiveFn throws = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    if (++evaluations == 4) throw std::domain_error("objective failed");
    return rosenbrock(x, g);
  };
  EXPECT_THROW(minimize_lbfgs(throws, x0), std::domain_error);
  // Not finite at x0: reported, not thrown.
  const MinimizeResult nan = minimize_lbfgs([](const Eigen::VectorXd&, Eigen::VectorXd&) { return std::nan(""); }, x0);
  EXPECT_FALSE(nan.converged);
  EXPECT_FALSE(nan.message.empty());
  EXPECT_THROW(minimize_lbfgs(rosenbrock, Eigen::VectorXd()), InputError);
  EXPECT_THROW(minimize_lbfgs(rosenbrock, Eigen::Vector2d(0.0, std::nan(""))), InputError);
  opt.memory = 0;
  EXPECT_THROW(minimize_lbfgs(rosenbrock, x0, opt), InputError);
}

TEST(Optimize, LeastSquaresRecoversAnExponential) {
  // y = a exp(b t), noiseless: both parameters come back to round-off.
  const double a_true = 2.5, b_true = -1.3;
  std::vector<double> ts, ys;
  for (int i = 0; i < 30; ++i) {
    ts.push_back(0.1 * i);
    ys.push_back(a_true * std::exp(b_true * ts.back()));
  }
  for (Derivatives derivatives : {Derivatives::analytic, Derivatives::central_difference}) {
    double ab[2] = {1.0, 0.0};
    LeastSquaresProblem p;
    const int block = p.add_parameter_block(ab, 2);
    for (size_t i = 0; i < ts.size(); ++i) {
      const double t = ts[i], y = ys[i];
      p.add_residual_block(
          1, {block},
          [t, y](const double* const* q, double* r, double** j) {
            const double e = std::exp(q[0][1] * t);
            r[0] = q[0][0] * e - y;
            if (j && j[0]) {
              j[0][0] = e;
              j[0][1] = q[0][0] * t * e;
            }
            return true;
          },
          {}, derivatives);
    }
    const LeastSquaresResult r = p.solve();
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_NEAR(ab[0], a_true, 1e-8);
    EXPECT_NEAR(ab[1], b_true, 1e-8);
    EXPECT_LT(r.final_cost, 1e-20);
    EXPECT_GT(r.initial_cost, 1.0);
    EXPECT_EQ(r.residuals, 30);
    EXPECT_EQ(r.parameters, 2);
  }
}

TEST(Optimize, LeastSquaresCircleOverTwoBlocksAndARobustLossIgnoresOutliers) {
  // A circle of centre (1, -2) and radius 3 from 40 points on it: residual |p - c| - r over a
  // centre block and a radius block.
  const Vec2 c_true(1.0, -2.0);
  const double r_true = 3.0;
  std::vector<Vec2> points;
  for (int i = 0; i < 40; ++i) {
    const double a = 2.0 * kPi * i / 40.0 + 0.1;
    points.push_back(c_true + r_true * Vec2(std::cos(a), std::sin(a)));
  }
  // 8 gross outliers near the centre and beyond the circle.
  std::vector<Vec2> outliers{{1.5, -2.0}, {0.0, 0.0}, {6.0, 3.0}, {-4.0, -7.0}, {1.0, -1.0}, {2.0, -2.5}, {8.0, -2.0}, {1.0, 4.5}};
  const auto fit = [&](bool with_outliers, RobustLoss loss) {
    double centre[2] = {0.3, -1.5}, radius[1] = {1.0};
    LeastSquaresProblem p;
    const int bc = p.add_parameter_block(centre, 2), br = p.add_parameter_block(radius, 1);
    std::vector<Vec2> all = points;
    if (with_outliers) all.insert(all.end(), outliers.begin(), outliers.end());
    for (const Vec2& q : all)
      p.add_residual_block(
          1, {bc, br},
          [q](const double* const* x, double* res, double** j) {
            const Vec2 d = q - Vec2(x[0][0], x[0][1]);
            const double n = d.norm();
            res[0] = n - x[1][0];
            if (j) {
              if (j[0]) j[0][0] = -d.x() / n, j[0][1] = -d.y() / n;
              if (j[1]) j[1][0] = -1.0;
            }
            return n > 0.0;
          },
          loss);
    const LeastSquaresResult r = p.solve();
    EXPECT_TRUE(r.converged) << r.message;
    return Eigen::Vector3d(centre[0], centre[1], radius[0]);
  };
  const Eigen::Vector3d truth(c_true.x(), c_true.y(), r_true);
  EXPECT_LT((fit(false, {}) - truth).cwiseAbs().maxCoeff(), 1e-9);
  const double plain = (fit(true, {}) - truth).cwiseAbs().maxCoeff();
  const double cauchy = (fit(true, {RobustLoss::Kind::cauchy, 0.05}) - truth).cwiseAbs().maxCoeff();
  const double huber = (fit(true, {RobustLoss::Kind::huber, 0.05}) - truth).cwiseAbs().maxCoeff();
  EXPECT_GT(plain, 0.1);    // the outliers pull plain least squares off
  EXPECT_LT(cauchy, 2e-3);  // Cauchy leaves them almost no pull
  EXPECT_LT(huber, 0.1);    // Huber, linear tails: far less than plain
  EXPECT_LT(huber, plain / 3);
}

TEST(Optimize, SparseLeastSquaresEqualsTheNormalEquations) {
  // 1500 unknowns in blocks of one: data terms x_i = d_i and smoothness terms
  // sqrt(lambda) (x_{i+1} - x_i). Linear, so the minimum solves (I + lambda D^T D) x = d, which
  // SymmetricSolver gives independently. Above 200 unknowns the sparse Cholesky path runs.
  const int n = 1500;
  const double lambda = 30.0, w = std::sqrt(lambda);
  Random rng(11);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = std::sin(0.01 * i) + rng.uniform(-0.2, 0.2);
  std::vector<double> x(n, 0.0);
  LeastSquaresProblem p;
  for (int i = 0; i < n; ++i) p.add_parameter_block(&x[i], 1);
  for (int i = 0; i < n; ++i) {
    const double di = d(i);
    p.add_residual_block(1, {i}, [di](const double* const* q, double* r, double** j) {
      r[0] = q[0][0] - di;
      if (j && j[0]) j[0][0] = 1.0;
      return true;
    });
  }
  for (int i = 0; i + 1 < n; ++i)
    p.add_residual_block(1, {i, i + 1}, [w](const double* const* q, double* r, double** j) {
      r[0] = w * (q[1][0] - q[0][0]);
      if (j) {
        if (j[0]) j[0][0] = -w;
        if (j[1]) j[1][0] = w;
      }
      return true;
    });
  const LeastSquaresResult r = p.solve();
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.parameters, n);
  SparseMatrix a(n, n);
  std::vector<Eigen::Triplet<double>> ts;
  for (int i = 0; i < n; ++i) ts.emplace_back(i, i, 1.0);
  for (int i = 0; i + 1 < n; ++i) {
    ts.emplace_back(i, i, lambda);
    ts.emplace_back(i + 1, i + 1, lambda);
    ts.emplace_back(i, i + 1, -lambda);
    ts.emplace_back(i + 1, i, -lambda);
  }
  a.setFromTriplets(ts.begin(), ts.end());
  SymmetricSolver solver;
  ASSERT_TRUE(solver.factor(a).ok());
  const Eigen::VectorXd expect = solver.solve(d);
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(x.data(), n) - expect).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Optimize, LeastSquaresBoundsConstantsAndBadInput) {
  // min (x - 3)^2 + (y - x)^2 with x <= 1 and y held: x stops at its bound.
  double x[1] = {0.0}, y[1] = {5.0};
  LeastSquaresProblem p;
  const int bx = p.add_parameter_block(x, 1), by = p.add_parameter_block(y, 1);
  EXPECT_EQ(p.add_parameter_block(x, 1), bx);  // the same array again is the same block
  p.set_bounds(bx, 0, -kInf, 1.0);
  p.set_constant(by);
  p.add_residual_block(1, {bx}, [](const double* const* q, double* r, double**) {
    r[0] = q[0][0] - 3.0;
    return true;
  }, {}, Derivatives::central_difference);
  p.add_residual_block(1, {bx, by}, [](const double* const* q, double* r, double**) {
    r[0] = q[1][0] - q[0][0];
    return true;
  }, {}, Derivatives::central_difference);
  const LeastSquaresResult r = p.solve();
  EXPECT_NEAR(x[0], 1.0, 1e-9) << r.message;
  EXPECT_EQ(y[0], 5.0);
  EXPECT_EQ(r.parameters, 1);

  double v[4] = {0, 0, 0, 0};
  LeastSquaresProblem q;
  const int b0 = q.add_parameter_block(v, 2);
  EXPECT_THROW(q.add_parameter_block(v + 1, 2), InputError);  // overlaps
  EXPECT_THROW(q.add_parameter_block(v, 3), InputError);
  EXPECT_THROW(q.add_parameter_block(nullptr, 1), InputError);
  EXPECT_THROW(q.add_parameter_block(v + 2, 0), InputError);
  const int b1 = q.add_parameter_block(v + 2, 2);
  const ResidualFn zero = [](const double* const*, double* res, double**) {
    res[0] = 0.0;
    return true;
  };
  EXPECT_THROW(q.add_residual_block(1, {b0, b0}, zero), InputError);
  EXPECT_THROW(q.add_residual_block(1, {b0, 7}, zero), InputError);
  EXPECT_THROW(q.add_residual_block(0, {b0}, zero), InputError);
  EXPECT_THROW(q.add_residual_block(1, {}, zero), InputError);
  EXPECT_THROW(q.add_residual_block(1, {b1}, ResidualFn()), InputError);
  EXPECT_THROW(q.add_residual_block(1, {b1}, zero, {RobustLoss::Kind::huber, 0.0}), InputError);
  EXPECT_THROW(q.set_bounds(b1, 2, 0.0, 1.0), InputError);
  EXPECT_THROW(q.set_bounds(b1, 0, 1.0, 0.0), InputError);
  EXPECT_THROW(q.set_constant(5), InputError);
  q.add_residual_block(1, {b0, b1}, zero);
  v[3] = std::nan("");
  EXPECT_THROW(q.solve(), InputError);
  v[3] = 0.0;
  q.set_bounds(b1, 0, 1.0, 2.0);  // v[2] = 0 is outside
  EXPECT_THROW(q.solve(), InputError);
  // A residual callback that throws stops the solve and reaches the caller.
  double z[1] = {1.0};
  LeastSquaresProblem t;
  t.add_parameter_block(z, 1);
  t.add_residual_block(1, {0}, [](const double* const*, double*, double**) -> bool { throw std::domain_error("residual failed"); });
  EXPECT_THROW(t.solve(), std::domain_error);
}

TEST(Optimize, CeresSaysNothingOnStderr) {
  // A residual that turns NaN past x = 3 makes Ceres reject steps, which it reports through glog
  // on stderr unless optimize.cpp has silenced it; the result carries what it would have said.
  testing::internal::CaptureStderr();
  double x[1] = {0.0};
  LeastSquaresProblem p;
  p.add_parameter_block(x, 1);
  p.add_residual_block(1, {0}, [](const double* const* q, double* r, double** j) {
    r[0] = q[0][0] > 3.0 ? std::nan("") : q[0][0] - 5.0;
    if (j && j[0]) j[0][0] = 1.0;
    return true;
  });
  const LeastSquaresResult r = p.solve();
  const MinimizeResult m = minimize_lbfgs(
      [](const Eigen::VectorXd& v, Eigen::VectorXd& g) {
        g(0) = v(0) > 3.0 ? std::nan("") : 2.0 * (v(0) - 5.0);
        return v(0) > 3.0 ? std::nan("") : (v(0) - 5.0) * (v(0) - 5.0);
      },
      Eigen::VectorXd::Zero(1));
  const std::string said = testing::internal::GetCapturedStderr();
  EXPECT_EQ(said, "");
  EXPECT_LE(x[0], 3.0);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LE(m.x(0), 3.0);
}

// ---- rigid fits ---------------------------------------------------------------------------

namespace {

Mat3 random_rotation(Random& rng) {
  const Quat q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  return q.normalized().toRotationMatrix();
}

}  // namespace

TEST(RigidFit, RecoversRotationTranslationAndScale) {
  Random rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 R = random_rotation(rng);
    const Vec3 t(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double s = rng.uniform(0.2, 5.0);
    std::vector<Vec3> src, dst_rigid, dst_sim;
    const int n = rng.range(3, 40);
    for (int i = 0; i < n; ++i) {
      src.emplace_back(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      dst_rigid.push_back(R * src.back() + t);
      dst_sim.push_back(s * (R * src.back()) + t);
    }
    const RigidFit rigid = fit_rigid(src, dst_rigid);
    EXPECT_LT((rigid.rotation - R).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT((rigid.translation - t).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(rigid.scale, 1.0);
    EXPECT_LT(rigid.rms_error, 1e-9);
    EXPECT_LT(rigid.max_error, 1e-9);
    EXPECT_FALSE(rigid.degenerate);
    RigidFitOptions opt;
    opt.with_scale = true;
    const RigidFit sim = fit_rigid(src, dst_sim, opt);
    EXPECT_LT((sim.rotation - R).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT((sim.translation - t).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(sim.scale, s, 1e-9);
    EXPECT_LT(sim.max_error, 1e-9);
    Mat4 expect = Mat4::Identity();
    expect.topLeftCorner<3, 3>() = s * R;
    expect.topRightCorner<3, 1>() = t;
    EXPECT_LT((sim.matrix() - expect).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(RigidFit, MatchesEigenUmeyamaAndWeightsActAsRepeats) {
  Random rng(8);
  std::vector<Vec3> src, dst;
  for (int i = 0; i < 25; ++i) {
    src.push_back(rng.unit_vector() * rng.uniform(0.5, 1.0));
    dst.push_back(2.0 * src.back() + Vec3(0.3, -0.1, 0.2) + 0.05 * rng.unit_vector());  // noisy: the fit is not exact
  }
  Eigen::Matrix3Xd X(3, src.size()), Y(3, dst.size());
  for (size_t i = 0; i < src.size(); ++i) {
    X.col(i) = src[i];
    Y.col(i) = dst[i];
  }
  for (bool with_scale : {false, true}) {
    RigidFitOptions opt;
    opt.with_scale = with_scale;
    const RigidFit fit = fit_rigid(src, dst, opt);
    const Mat4 eigen = Eigen::umeyama(X, Y, with_scale);
    EXPECT_LT((fit.matrix() - eigen).cwiseAbs().maxCoeff(), 1e-12) << "with_scale " << with_scale;
    EXPECT_GT(fit.rms_error, 0.01);
    EXPECT_GE(fit.max_error, fit.rms_error);
    // Integer weights give the fit of the set with each pair repeated that many times.
    std::vector<double> w;
    std::vector<Vec3> src_rep, dst_rep;
    for (size_t i = 0; i < src.size(); ++i) {
      w.push_back(static_cast<double>(i % 3));
      for (size_t k = 0; k < i % 3; ++k) src_rep.push_back(src[i]), dst_rep.push_back(dst[i]);
    }
    const RigidFit weighted = fit_rigid(src, dst, w, opt);
    const RigidFit repeated = fit_rigid(src_rep, dst_rep, opt);
    EXPECT_LT((weighted.matrix() - repeated.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(weighted.rms_error, repeated.rms_error, 1e-12);
    EXPECT_NEAR(weighted.max_error, repeated.max_error, 1e-12);
  }
  // Zero weights on outliers: an exact fit of the rest.
  const Mat3 R = random_rotation(rng);
  const Vec3 t(0.5, 0.25, -1.0);
  std::vector<Vec3> a, b;
  std::vector<double> w;
  for (int i = 0; i < 20; ++i) {
    a.push_back(rng.unit_vector());
    const bool outlier = i % 5 == 0;
    b.push_back(R * a.back() + t + (outlier ? Vec3(3.0, 0.0, 0.0) : Vec3::Zero()));
    w.push_back(outlier ? 0.0 : 1.0);
  }
  const RigidFit fit = fit_rigid(a, b, w);
  EXPECT_LT((fit.rotation - R).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((fit.translation - t).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(fit.max_error, 1e-9);
}

TEST(RigidFit, NeverReflectsFlagsDegenerateAndRefusesBadInput) {
  Random rng(9);
  std::vector<Vec3> src, mirrored;
  for (int i = 0; i < 10; ++i) {
    src.push_back(rng.unit_vector());
    mirrored.push_back(Vec3(-src.back().x(), src.back().y(), src.back().z()));
  }
  const RigidFit m = fit_rigid(src, mirrored);
  EXPECT_NEAR(m.rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((m.rotation * m.rotation.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(m.rms_error, 0.01);
  // Collinear points: any rotation about the line fits; flagged, and still an exact fit.
  std::vector<Vec3> line, moved;
  const Mat3 R = random_rotation(rng);
  for (int i = 0; i < 5; ++i) {
    line.push_back(Vec3(0.1 * i, 0.2 * i, -0.05 * i));
    moved.push_back(R * line.back() + Vec3(1, 2, 3));
  }
  const RigidFit d = fit_rigid(line, moved);
  EXPECT_TRUE(d.degenerate);
  EXPECT_LT(d.max_error, 1e-9);

  const std::vector<Vec3> two{Vec3::Zero(), Vec3::UnitX()};
  EXPECT_THROW(fit_rigid(two, two), InputError);
  EXPECT_THROW(fit_rigid(src, line), InputError);
  std::vector<Vec3> bad = src;
  bad[3].y() = std::nan("");
  EXPECT_THROW(fit_rigid(bad, src), InputError);
  EXPECT_THROW(fit_rigid(src, bad), InputError);
  std::vector<double> w(src.size(), 1.0);
  w[2] = -1.0;
  EXPECT_THROW(fit_rigid(src, src, w), InputError);
  w[2] = kInf;
  EXPECT_THROW(fit_rigid(src, src, w), InputError);
  EXPECT_THROW(fit_rigid(src, src, std::vector<double>(3, 1.0)), InputError);
  std::vector<double> two_positive(src.size(), 0.0);
  two_positive[0] = two_positive[1] = 1.0;
  EXPECT_THROW(fit_rigid(src, src, two_positive), InputError);
}
