#include "solid/joins.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "core/closest_point.h"
#include "core/mesh_edges.h"
#include "core/polyline.h"
#include "core/random.h"
#include "core/shapes.h"
#include "solid/boolean.h"

namespace anthesis::solid::detail {

using core::TriangleMesh;
using core::Vec3;

/// A capped cylinder of radius r from a (on the organ) to b (on its parent), reaching 1.5 r
/// back into the organ and 0.75 r on into the parent. Struts of neighbouring organs converge
/// inside the parent: reaching 1.5 r into it, the default flower's six petal struts crossed each
/// other and the pistil, and each took a layer of the union of its own (4,477 crossing
/// triangle pairs and 7 unions; now 4,020 and 6).
TriangleMesh strut(const Vec3& a, const Vec3& b, double r) {
  Vec3 dir = b - a;
  if (dir.norm() < 1e-12) dir = Vec3::UnitY();
  dir.normalize();
  core::Polyline axis;
  axis.points = {a - 1.5 * r * dir, b + 0.75 * r * dir};
  TriangleMesh m = core::sweep_tube(axis, {r}, {.segments = 12});
  TriangleMesh out;
  out.positions = m.positions;
  out.triangles = m.triangles;
  out.weld_exact();
  out.remove_unused_vertices();
  return out;
}

/// Struts that join every component of `m` but the largest to the nearest point of the
/// largest: the joins a person would make to keep a print in one piece.
std::vector<TriangleMesh> join_components(const TriangleMesh& m, double r) {
  std::vector<TriangleMesh> comps = core::split_components(m);
  if (comps.size() < 2) return {};
  std::vector<std::pair<double, size_t>> by_volume;
  for (size_t i = 0; i < comps.size(); ++i) by_volume.emplace_back(-std::abs(comps[i].volume()), i);
  std::sort(by_volume.begin(), by_volume.end());
  std::swap(comps[0], comps[by_volume.front().second]);  // the largest first
  std::vector<Vec3> queries;
  std::vector<size_t> owner;
  for (size_t i = 1; i < comps.size(); ++i) {
    const size_t step = std::max<size_t>(1, comps[i].positions.size() / 64);  // a sample of its vertices
    for (size_t v = 0; v < comps[i].positions.size(); v += step) {
      queries.push_back(comps[i].positions[v]);
      owner.push_back(i);
    }
  }
  std::vector<Vec3> near;
  for (const core::ClosestPoint& c : core::SurfaceQuery(comps.front()).closest_points(queries)) near.push_back(c.point);
  std::vector<double> best(comps.size(), std::numeric_limits<double>::infinity());
  std::vector<std::pair<Vec3, Vec3>> ends(comps.size());
  for (size_t q = 0; q < queries.size(); ++q) {
    const double d = (near[q] - queries[q]).norm();
    if (d < best[owner[q]]) best[owner[q]] = d, ends[owner[q]] = {queries[q], near[q]};
  }
  std::vector<TriangleMesh> out;
  for (size_t i = 1; i < comps.size(); ++i) out.push_back(strut(ends[i].first, ends[i].second, r));
  return out;
}

/// A small ball about a contact point, turned and shifted by a hair (seeded by `salt`) so that
/// none of its faces lines up with the surfaces it joins.
TriangleMesh contact_ball(const Vec3& c, double r, size_t salt) {
  core::Random rng(0x5eed + salt);
  const core::Quat q = core::Quat(Eigen::AngleAxisd(rng.uniform(0.0, 6.28), Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1.0).normalized()));
  const Vec3 shift = 1e-3 * r * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  TriangleMesh b = core::icosphere(r, 1);
  for (Vec3& p : b.positions) p = c + shift + q * p;
  return b;
}

/// Positions that vertices of two different parts share: where the parts would only touch.
std::vector<Vec3> shared_positions(const std::vector<TriangleMesh>& parts) {
  std::vector<std::pair<std::array<double, 3>, size_t>> keys;
  for (size_t i = 0; i < parts.size(); ++i)
    for (const Vec3& p : parts[i].positions) keys.push_back({{p.x(), p.y(), p.z()}, i});
  std::sort(keys.begin(), keys.end());
  std::vector<Vec3> out;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first && keys[i].second != keys[i - 1].second) {
      const Vec3 p(keys[i].first[0], keys[i].first[1], keys[i].first[2]);
      if (out.empty() || out.back() != p) out.push_back(p);
    }
  return out;
}

/// Positions held by more than one vertex of the mesh.
std::vector<Vec3> coincident_vertices(const TriangleMesh& m) {
  std::vector<std::pair<std::array<double, 3>, int>> keys(m.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) keys[i] = {{m.positions[i].x(), m.positions[i].y(), m.positions[i].z()}, static_cast<int>(i)};
  std::sort(keys.begin(), keys.end());
  std::vector<Vec3> out;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first && (out.empty() || (out.back() - m.positions[keys[i].second]).norm() > 0.0))
      out.push_back(m.positions[keys[i].second]);
  return out;
}

std::vector<std::optional<TriangleMesh>> organ_struts(const flower::Plant& plant, const std::vector<TriangleMesh>& joined,
                                                       const core::Mat4& to_mm, double wall) {
  const size_t n = plant.organs.size();
  std::vector<char> apart(n, 0);  // organs that do not touch their parent
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    const int p = plant.organs[i].parent;
    if (p < 0 || joined[i].empty() || joined[p].empty()) return;
    apart[i] = solids_touch(joined[i], joined[p]) ? 0 : 1;
  });
  // One query a parent, however many of its organs stand apart (a receptacle's petals).
  std::vector<char> is_parent(n, 0);
  for (size_t i = 0; i < n; ++i)
    if (apart[i]) is_parent[static_cast<size_t>(plant.organs[i].parent)] = 1;
  std::vector<std::unique_ptr<core::SurfaceQuery>> query(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t p) {
    if (is_parent[p]) query[p] = std::make_unique<core::SurfaceQuery>(joined[p]);
  });
  std::vector<std::optional<TriangleMesh>> strut_of(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    if (!apart[i]) return;
    const Vec3 origin = (to_mm * plant.world_matrix(static_cast<int>(i)) * core::Vec4(0, 0, 0, 1)).head<3>();
    const Vec3 b = query[static_cast<size_t>(plant.organs[i].parent)]->closest(origin).point;
    const Vec3 a = core::SurfaceQuery(joined[i]).closest(b).point;
    strut_of[i] = strut(a, b, std::max(0.75 * wall, 0.04 * joined[i].bounds().diagonal()));
  });
  return strut_of;
}

// A receptacle in no named flower roots one of its own: a plant read from a glTF names no
// flowers, and a scene may join such a plant to generated ones. A flower's organs hang from
// its receptacle; in no flower, its dozens of organs counted as crowded stems and were united
// as a balanced tree, at twice the time of the fold into the receptacle. (Parents come before
// their children, so one pass reaches every organ.)
std::vector<int> flower_groups(const flower::Plant& plant) {
  const size_t n = plant.organs.size();
  std::vector<int> flower_of(n, -1);
  int flowers = 0;
  for (const flower::FlowerUnit& f : plant.inflorescence.flowers) {
    if (f.root >= 0 && f.root < static_cast<int>(n)) flower_of[static_cast<size_t>(f.root)] = flowers;
    ++flowers;
  }
  for (size_t i = 0; i < n; ++i) {
    if (flower_of[i] >= 0) continue;
    const int parent = plant.organs[i].parent;
    if (parent >= 0) flower_of[i] = flower_of[static_cast<size_t>(parent)];
    if (flower_of[i] < 0 && plant.organs[i].kind == flower::OrganKind::Receptacle) flower_of[i] = flowers++;
  }
  return flower_of;
}

}  // namespace anthesis::solid::detail
