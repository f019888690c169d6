#include "solid/inflate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/mesh_edges.h"

namespace anthesis::solid {

core::TriangleMesh inflate_sheet(const core::TriangleMesh& sheet, const InflateOptions& opt) {
  if (!(opt.ratio >= 0.0) || !std::isfinite(opt.ratio)) throw InputError("inflate: ratio must be >= 0");
  if (!(opt.min_thickness >= 0.0) || !std::isfinite(opt.min_thickness)) throw InputError("inflate: min_thickness must be >= 0");
  core::TriangleMesh s;
  s.positions = sheet.positions;
  s.triangles = sheet.triangles;
  s.weld_exact();
  std::erase_if(s.triangles, [&](const core::Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; });
  s.remove_unused_vertices();
  if (s.empty()) throw InputError("inflate: the sheet has no triangles");
  s.compute_normals();
  const size_t n = s.positions.size();
  const std::vector<bool> boundary = core::boundary_vertices(s.triangles, n);
  if (std::none_of(boundary.begin(), boundary.end(), [](bool b) { return b; })) return s;

  // Distance to the boundary along the edges (multi-source Dijkstra).
  std::vector<int> sources;
  for (size_t i = 0; i < n; ++i)
    if (boundary[i]) sources.push_back(static_cast<int>(i));
  const std::vector<double> d =
      core::shortest_edge_paths(s.triangles, n, sources, [&](int a, int b) { return (s.positions[a] - s.positions[b]).norm(); }).distance;
  std::vector<std::vector<int>> adj(n);
  for (const core::Triangle& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      adj[t[k]].push_back(t[(k + 1) % 3]);
      adj[t[(k + 1) % 3]].push_back(t[k]);
    }
  double dmax = 0.0;
  for (double x : d)
    if (std::isfinite(x)) dmax = std::max(dmax, x);
  const double max_diff = s.bounds().diagonal() / 40.0 * opt.ratio;
  std::vector<double> dis(n, 0.0);
  for (size_t i = 0; i < n; ++i) dis[i] = dmax > 0.0 && std::isfinite(d[i]) ? max_diff * d[i] / dmax : 0.0;
  // The paper smooths the control nets of both faces with the boundary fixed; smoothing the
  // offset itself does the same to the two faces of an already smooth sheet, without shrinking
  // the sheet.
  for (int it = 0; it < opt.smooth_iterations; ++it) {
    std::vector<double> next = dis;
    for (size_t i = 0; i < n; ++i) {
      if (boundary[i] || adj[i].empty()) continue;
      double sum = 0.0;
      for (int w : adj[i]) sum += dis[w];
      next[i] = 0.5 * dis[i] + 0.5 * sum / static_cast<double>(adj[i].size());
    }
    dis = std::move(next);
  }
  const double half_min = 0.5 * opt.min_thickness;
  for (double& x : dis) x = std::max(x, half_min);

  std::vector<core::Vec3> dir = s.normals;
  for (int it = 0; it < opt.normal_smoothing; ++it) {
    std::vector<core::Vec3> next = dir;
    for (size_t i = 0; i < n; ++i) {
      core::Vec3 sum = dir[i];
      for (int w : adj[i]) sum += dir[w];
      if (sum.norm() > 0.0) next[i] = sum.normalized();
    }
    dir = std::move(next);
  }

  core::TriangleMesh out;
  std::vector<int> top(n), bottom(n);
  for (size_t i = 0; i < n; ++i) top[i] = out.add_vertex(s.positions[i] + dis[i] * dir[i]);
  for (size_t i = 0; i < n; ++i) bottom[i] = dis[i] > 0.0 ? out.add_vertex(s.positions[i] - dis[i] * dir[i]) : top[i];
  for (const core::Triangle& t : s.triangles) {
    out.add_triangle(top[t[0]], top[t[1]], top[t[2]]);
    out.add_triangle(bottom[t[0]], bottom[t[2]], bottom[t[1]]);
  }
  if (half_min > 0.0) {
    // A rim strip along every boundary edge a -> b (in its triangle's winding).
    for (const core::Edge& e : core::mesh_edges(s)) {
      if (!e.is_boundary()) continue;
      const int a = e.forward_uses == 1 ? e.a : e.b, b = e.forward_uses == 1 ? e.b : e.a;
      out.add_triangle(top[b], top[a], bottom[a]);
      out.add_triangle(top[b], bottom[a], bottom[b]);
    }
  }
  if (out.volume() < 0.0) out.flip_orientation();
  out.compute_normals();
  return out;
}

}  // namespace anthesis::solid
