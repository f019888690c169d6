#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "core/closest_point.h"
#include "core/error.h"
#include "core/random.h"
#include "io/mesh_io.h"
#include "procedural/params.h"
#include "test_util.h"
#include "core/mesh_edges.h"
#include "core/self_intersection.h"
#include "core/progress.h"
#include "core/shapes.h"
#include "eval/distance.h"
#include "core/topology.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "solid/boolean.h"
#include "solid/cleanup.h"
#include "solid/inflate.h"
#include "solid/solid.h"
#include "solid/volumetric.h"
#include "structure/document.h"

using namespace anthesis;
using core::TriangleMesh;
using core::Vec3;

namespace {
/// A flat disk of radius R in the XZ plane facing +Y, fanned from rings.
TriangleMesh disk(double R, int rings = 12, int segments = 48) {
  TriangleMesh m;
  m.add_vertex(Vec3::Zero());
  for (int r = 1; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * core::kPi * s / segments;
      m.add_vertex(R * r / rings * Vec3(std::cos(a), 0.0, std::sin(a)));
    }
  auto id = [&](int r, int s) { return r == 0 ? 0 : 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) m.add_triangle(0, id(1, s + 1), id(1, s));
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      m.add_triangle(id(r, s), id(r, s + 1), id(r + 1, s + 1));
      m.add_triangle(id(r, s), id(r + 1, s + 1), id(r + 1, s));
    }
  return m;
}

void expect_clean_solid(const TriangleMesh& m, const std::string& what) {
  const core::TopologyReport r = core::analyze_topology(m);
  EXPECT_TRUE(r.is_solid()) << what << ": " << r.to_text();
  EXPECT_EQ(r.components, 1) << what;
  EXPECT_GT(r.volume, 0.0) << what;
}
}  // namespace

TEST(Inflate, Fig8ThicknessFollowsTheDistanceToTheBoundary) {
  const TriangleMesh d = disk(10.0);
  ASSERT_GT(d.triangle_normal(0).y(), 0.99);
  const double max_diff = d.bounds().diagonal() / 40.0;  // r = 1
  solid::InflateOptions o;
  o.smooth_iterations = 0;
  const TriangleMesh s = solid::inflate_sheet(d, o);
  expect_clean_solid(s, "knife-edged disk");
  // The centre is the farthest from the boundary: it moves by maxDiff to each side; the rim
  // stays where it was (shared by both faces).
  double top = -1e9, bottom = 1e9;
  for (const Vec3& p : s.positions) top = std::max(top, p.y()), bottom = std::min(bottom, p.y());
  EXPECT_NEAR(top, max_diff, 1e-9);
  EXPECT_NEAR(bottom, -max_diff, 1e-9);
  EXPECT_EQ(s.vertex_count(), 2 * d.vertex_count() - 48);  // the 48 rim vertices are shared
  // A cone on each side: volume 2 * (pi R^2 h / 3), within the polygon's shortfall.
  EXPECT_NEAR(s.volume(), 2.0 * core::kPi * 100.0 * max_diff / 3.0, 0.02 * s.volume());
  // r scales the thickness (Fig. 9).
  o.ratio = 3.0;
  const TriangleMesh fat = solid::inflate_sheet(d, o);
  EXPECT_NEAR(fat.volume(), 3.0 * s.volume(), 1e-6 * fat.volume());
}

TEST(Inflate, MinimumThicknessGivesARimAndAFloor) {
  const TriangleMesh d = disk(10.0);
  solid::InflateOptions o;
  o.min_thickness = 0.4;
  const TriangleMesh s = solid::inflate_sheet(d, o);
  expect_clean_solid(s, "disk with rim");
  EXPECT_EQ(s.vertex_count(), 2 * d.vertex_count());
  // Vertex i of the top and of the bottom are 2 dis apart: never below the floor.
  const int n = d.vertex_count();
  for (int i = 0; i < n; ++i) EXPECT_GE((s.positions[i] - s.positions[n + i]).norm(), 0.4 - 1e-9);
  EXPECT_THROW(solid::inflate_sheet(d, {.ratio = -1.0}), InputError);
  EXPECT_THROW(solid::inflate_sheet(TriangleMesh{}, {}), InputError);
}

TEST(Solid, CapHolesClosesATube) {
  core::Polyline axis;
  axis.points = {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0.2, 2, 0)};
  TriangleMesh tube = core::sweep_tube(axis, {0.1}, {.segments = 10, .cap_start = false, .cap_end = false});
  tube.weld_exact();
  EXPECT_EQ(core::boundary_loops(tube).size(), 2u);
  const TriangleMesh c = solid::cap_holes(tube);
  expect_clean_solid(c, "capped tube");
}

/// The exact volume of a union of axis-aligned boxes, by cutting space at every box face.
double union_volume_of_boxes(const std::vector<std::pair<Vec3, Vec3>>& boxes) {
  std::array<std::vector<double>, 3> cuts;
  for (const auto& [lo, hi] : boxes)
    for (int a = 0; a < 3; ++a) cuts[a].insert(cuts[a].end(), {lo[a], hi[a]});
  for (auto& c : cuts) std::sort(c.begin(), c.end());
  double v = 0.0;
  for (size_t i = 0; i + 1 < cuts[0].size(); ++i)
    for (size_t j = 0; j + 1 < cuts[1].size(); ++j)
      for (size_t k = 0; k + 1 < cuts[2].size(); ++k) {
        const Vec3 mid(0.5 * (cuts[0][i] + cuts[0][i + 1]), 0.5 * (cuts[1][j] + cuts[1][j + 1]), 0.5 * (cuts[2][k] + cuts[2][k + 1]));
        const bool inside = std::any_of(boxes.begin(), boxes.end(), [&](const auto& b) {
          return (b.first.array() < mid.array()).all() && (mid.array() < b.second.array()).all();
        });
        if (inside) v += (cuts[0][i + 1] - cuts[0][i]) * (cuts[1][j + 1] - cuts[1][j]) * (cuts[2][k + 1] - cuts[2][k]);
      }
  return v;
}

TEST(Boolean, OrgansFoldIntoTheirHubLayerByLayer) {
  // A receptacle (the hub) crossed by a row of "petals" that each overlap the next, so that
  // they fall into two layers; one part lies wholly inside the hub, one far from all.
  std::vector<std::pair<Vec3, Vec3>> boxes = {{Vec3(0, 0, 0), Vec3(10, 10, 10)}};
  for (int k = 0; k < 8; ++k)
    boxes.push_back({Vec3(0.5 + 1.1 * k + 0.01 * k, 2.1 + 0.03 * k, 9.5 + 0.02 * k), Vec3(1.9 + 1.1 * k + 0.013 * k, 3.3 + 0.05 * k, 11.2 + 0.03 * k)});
  boxes.push_back({Vec3(4.1, 4.3, 4.05), Vec3(5.2, 5.4, 5.15)});    // inside the hub
  boxes.push_back({Vec3(20.1, 0.2, 0.3), Vec3(21.3, 1.4, 1.6)});    // far from all
  std::vector<TriangleMesh> parts;
  for (const auto& [lo, hi] : boxes) parts.push_back(core::box(lo, hi));
  const auto u = solid::exact_union_all(parts);
  ASSERT_TRUE(u.has_value());
  const core::TopologyReport r = core::analyze_topology(*u);
  EXPECT_TRUE(r.is_solid()) << r.to_text();
  EXPECT_EQ(r.components, 2);  // the far box stays apart; the inner one is swallowed
  EXPECT_NEAR(u->volume(), union_volume_of_boxes(boxes), 1e-9);
  EXPECT_GT(union_volume_of_boxes(boxes), 1000.0 + 8 * 1.4 * 1.2 * 0.5);  // the petals stand out of the hub
}

TEST(Boolean, UnionOfTwoBoxesHasTheExactVolume) {
  const TriangleMesh a = core::box(Vec3(0, 0, 0), Vec3(2, 2, 2)), b = core::box(Vec3(1, 1, 1), Vec3(3, 3, 3));
  ASSERT_TRUE(solid::is_boolean_operand(a));
  const auto u = solid::exact_union(a, b);
  ASSERT_TRUE(u.has_value());
  expect_clean_solid(*u, "box union");
  EXPECT_NEAR(u->volume(), 8.0 + 8.0 - 1.0, 1e-9);
  // Disjoint parts are joined as they are; touching-at-a-distance parts are not "touching".
  const TriangleMesh far = core::box(Vec3(5, 0, 0), Vec3(6, 1, 1));
  const auto all = solid::exact_union_all({a, b, far});
  ASSERT_TRUE(all.has_value());
  EXPECT_NEAR(all->volume(), 16.0, 1e-9);
  EXPECT_TRUE(solid::solids_touch(a, b));
  EXPECT_FALSE(solid::solids_touch(a, far));
  EXPECT_TRUE(solid::solids_touch(core::box(Vec3(0, 0, 0), Vec3(4, 4, 4)), core::box(Vec3(1, 1, 1), Vec3(2, 2, 2))));  // inside
  EXPECT_NEAR((core::SurfaceQuery(a).closest(Vec3(1, 5, 1)).point - Vec3(1, 2, 1)).norm(), 0.0, 1e-12);
  std::string why;
  TriangleMesh open = a;
  open.triangles.pop_back();
  EXPECT_FALSE(solid::is_boolean_operand(open, &why));
  EXPECT_EQ(why, "not closed");
}

TEST(Boolean, AUnionsCornersAreSettledAndSorted) {
  // Two spheres a third apart: their crossing points are rationals no double holds, which
  // CGAL keeps as intervals whose width depended on the order of its evaluations. Each such
  // coordinate comes out on a grid of 2^-36 of the reach; corners sorted, triangles sorted.
  TriangleMesh a = core::icosphere(1.0, 3), b = core::icosphere(0.9, 3);
  for (Vec3& p : b.positions) p += Vec3(1.0 / 3.0, 0.2 / 3.0, 0.1 / 3.0);
  const auto u = solid::exact_union(a, b);
  ASSERT_TRUE(u.has_value());
  expect_clean_solid(*u, "sphere union");
  const double reach = std::max(u->bounds().max.cwiseAbs().maxCoeff(), u->bounds().min.cwiseAbs().maxCoeff());
  const double step = std::ldexp(1.0, std::ilogb(reach) + 1 - 36);
  auto is_input = [&](const Vec3& p) {  // within half a step of a sphere's corner
    for (const TriangleMesh* m : {&a, &b})
      for (const Vec3& q : m->positions)
        if ((p - q).cwiseAbs().maxCoeff() <= 0.5 * step) return true;
    return false;
  };
  // (The spheres' own corners are off the grid, and settle onto it by less than half a step.)
  int constructed = 0, off_grid = 0;
  for (const Vec3& p : u->positions) {
    if (!is_input(p)) ++constructed;
    for (int k = 0; k < 3; ++k) off_grid += std::fmod(p[k], step) != 0.0 || std::signbit(p[k]) != (p[k] < 0.0) ? 1 : 0;
  }
  EXPECT_GT(constructed, 100);
  EXPECT_EQ(off_grid, 0);
  auto less = [](const Vec3& x, const Vec3& y) { return std::array{x.x(), x.y(), x.z()} < std::array{y.x(), y.y(), y.z()}; };
  EXPECT_TRUE(std::is_sorted(u->positions.begin(), u->positions.end(), less));
  EXPECT_TRUE(std::is_sorted(u->triangles.begin(), u->triangles.end()));
  for (const core::Triangle& t : u->triangles) EXPECT_TRUE(t[0] < t[1] && t[0] < t[2]);
  // Again, after the heap has been stirred: the same bytes.
  std::vector<std::vector<double>> churn;
  for (int k = 0; k < 1000; ++k) churn.emplace_back(static_cast<size_t>(k % 97 + 1), 1.0);
  const auto again = solid::exact_union(a, b);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->positions, u->positions);
  EXPECT_EQ(again->triangles, u->triangles);
}

TEST(Boolean, SimplifyingAClosedSurfaceKeepsItAClosedOperand) {
  const TriangleMesh ball = core::icosphere(1.0, 4);
  ASSERT_EQ(ball.triangle_count(), 5120);
  const auto s = solid::simplify_closed(ball, 200);
  ASSERT_TRUE(s.has_value());
  EXPECT_LE(s->triangle_count(), 200);
  EXPECT_GE(s->triangle_count(), 196);
  EXPECT_TRUE(solid::is_boolean_operand(*s));
  expect_clean_solid(*s, "simplified ball");
  EXPECT_NEAR(s->volume(), ball.volume(), 0.05 * ball.volume());
  TriangleMesh open = ball;
  open.triangles.pop_back();
  EXPECT_FALSE(solid::simplify_closed(open, 200).has_value());
}

TEST(Boolean, TidyingForFloat32IsBothPassesOnOneConversion) {
  // A sphere with one edge shortened to 1e-7 (its two triangles become needles): the collapse
  // takes that edge and its two triangles; on one conversion the same triangles come out as
  // from the two passes one after the other.
  TriangleMesh m = core::icosphere(10.0, 2);
  const core::Triangle t0 = m.triangles.front();
  const Vec3 a = m.positions[static_cast<size_t>(t0[0])];
  m.positions[static_cast<size_t>(t0[1])] = a + 1e-7 * (m.positions[static_cast<size_t>(t0[1])] - a).normalized();
  ASSERT_TRUE(solid::is_boolean_operand(m));
  const TriangleMesh two = solid::remove_slivers(solid::collapse_short_edges(m, 1e-5), 1e-3);
  const TriangleMesh one = solid::tidy_for_float32(m, 1e-5, 1e-3);
  EXPECT_EQ(one.triangle_count(), m.triangle_count() - 2);
  auto corners = [](const TriangleMesh& x) {  // each triangle from its least corner, turning as before
    std::vector<std::array<std::array<double, 3>, 3>> out;
    for (const core::Triangle& t : x.triangles) {
      std::array<std::array<double, 3>, 3> c{};
      for (size_t k = 0; k < 3; ++k) {
        const Vec3& p = x.positions[static_cast<size_t>(t[k])];
        c[k] = {p.x(), p.y(), p.z()};
      }
      std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
      out.push_back(c);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(corners(one), corners(two));
  EXPECT_TRUE(solid::is_boolean_operand(one));
  // Every edge over the limit and no sliver: the mesh comes back as it was.
  const TriangleMesh sphere = core::icosphere(10.0, 2);
  EXPECT_EQ(corners(solid::tidy_for_float32(sphere, 1e-5, 1e-3)), corners(sphere));
}

TEST(Boolean, GroupsWhoseBoxesOverlapButDoNotTouchUniteInOneLayer) {
  // Group 0: two cubes apart (its box [0,3] x [0,3] x [0,1]); group 1: a cube whose box overlaps
  // that box but which touches neither cube; a bar of no group runs through the first cube and
  // group 1. The groups share one layer (concatenated): the union must still be exact.
  const TriangleMesh c0 = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1)), c1 = core::box(Vec3(2, 2, 0), Vec3(3, 3, 1));
  const TriangleMesh g1 = core::box(Vec3(2, 0, 0), Vec3(4, 1, 1));
  const TriangleMesh bar = core::box(Vec3(0.5, 0.4, 0.4), Vec3(3.5, 0.6, 0.6));
  const auto u = solid::exact_union_grouped({c0, c1, g1, bar}, {0, 0, 1, -1});
  ASSERT_TRUE(u.has_value());
  // 1 + 1 + 2 + 3 x 0.2 x 0.2, less the bar inside the first cube (0.5 long) and in group 1 (1.5).
  EXPECT_NEAR(u->volume(), 4.0 + 0.12 - 0.02 - 0.06, 1e-9);
  EXPECT_EQ(core::split_components(*u).size(), 2u);  // the lone cube of group 0 stays apart
}

TEST(Boolean, AGroupsPieceInsideAnothersPartIsNotConcatenated) {
  // Group 1's first cube lies inside group 0's large cube without crossing it, and neither
  // group's box holds the other's (each has a second cube far away). Concatenated as groups
  // that do not meet, the result would keep that cube as an inner shell (volume 67).
  const auto u = solid::exact_union_grouped({core::box(Vec3(0, 0, 0), Vec3(4, 4, 4)), core::box(Vec3(10, 0, 0), Vec3(11, 1, 1)),
                                             core::box(Vec3(1, 1, 1), Vec3(2, 2, 2)), core::box(Vec3(-3, 0, 0), Vec3(-2, 1, 1))},
                                            {0, 0, 1, 1});
  ASSERT_TRUE(u.has_value());
  EXPECT_NEAR(u->volume(), 64.0 + 1.0 + 1.0, 1e-9);
  EXPECT_EQ(core::split_components(*u).size(), 3u);
}

TEST(Boolean, OperandGridIsAFloatStepAtThePlantsReach) {
  core::Bounds b;
  b.add(Vec3(-1, 0, 0));
  b.add(Vec3(3, 200, 5));  // reach 200 mm: 2^7 <= 200 < 2^8, so 2^(8 - 24)
  EXPECT_EQ(solid::operand_grid(b), std::ldexp(1.0, -16));
  core::Bounds small;
  small.add(Vec3(-0.5, 0.25, 0.0));
  EXPECT_EQ(solid::operand_grid(small), std::ldexp(1.0, -24));
  EXPECT_EQ(solid::operand_grid(core::Bounds{}), 0.0);  // an empty box: no grid
  TriangleMesh m = core::box(Vec3(0.1, 0.2, 0.3), Vec3(150.7, 199.9, 3.3));
  const TriangleMesh before = m;
  const double g = solid::operand_grid(m.bounds());
  solid::snap_to_grid(m, g);
  for (size_t i = 0; i < m.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(m.positions[i][k] - before.positions[i][k]), 0.5 * g);
      EXPECT_EQ(std::fmod(m.positions[i][k], g), 0.0);  // a whole number of steps
    }
}

TEST(Boolean, RepairsThatDeleteASolidArePassedOver) {
  // A three-sided tube (six rings, capped) with two corners of its fourth ring in one place, as
  // rounding to float32 can leave them. CGAL's degenerate-face removal mends it by deleting a
  // third of the tube (52.0 mm^3 became 34.6, a clean operand); a mended mesh must keep the
  // solid's volume and box.
  TriangleMesh m;
  const int sides = 3, rings = 6;
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < sides; ++i) {
      const double a = 2.0 * core::kPi * i / sides;
      m.add_vertex(Vec3(std::cos(a), std::sin(a), 10.0 * k));
    }
  const int bottom = m.add_vertex(Vec3(0, 0, 0)), top = m.add_vertex(Vec3(0, 0, 10.0 * (rings - 1)));
  for (int k = 0; k + 1 < rings; ++k)
    for (int i = 0; i < sides; ++i) {
      const int a = k * sides + i, b = k * sides + (i + 1) % sides, c = a + sides, d = b + sides;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  for (int i = 0; i < sides; ++i) {
    m.triangles.push_back({bottom, (i + 1) % sides, i});
    m.triangles.push_back({top, (rings - 1) * sides + i, (rings - 1) * sides + (i + 1) % sides});
  }
  m.positions[3 * sides + 1] = m.positions[3 * sides];
  ASSERT_NEAR(m.volume(), 51.96, 0.01);
  std::string why;
  EXPECT_FALSE(solid::is_boolean_operand(m, &why));
  EXPECT_EQ(why, "degenerate (a triangle of collinear corners)");
  // Refused (nothing), or a mend that keeps the whole tube.
  const std::optional<TriangleMesh> fixed = solid::repair_operand(m);
  if (fixed) {
    EXPECT_NEAR(fixed->volume(), m.volume(), 1e-3 * m.volume());
    EXPECT_NEAR(fixed->bounds().extent().z(), 50.0, 0.05);
  }
  // Sliver removal, given leave to collapse long edges, gives the mesh back rather than less.
  const TriangleMesh slivers = solid::remove_slivers(m, 1.0);
  EXPECT_NEAR(slivers.volume(), m.volume(), 1e-3 * m.volume());
  EXPECT_NEAR(slivers.bounds().extent().z(), 50.0, 0.05);
}

TEST(Volumetric, UnionOfTwoSpheresIsWithinHalfAVoxel) {
  TriangleMesh a = core::icosphere(1.0, 4), b = core::icosphere(1.0, 4);
  for (Vec3& p : b.positions) p.x() += 1.0;
  const TriangleMesh u = solid::volumetric_union({a, b}, 0.05);
  expect_clean_solid(u, "sphere union");
  // Two unit spheres one radius apart: 2 * 4/3 pi - lens (5/12 pi).
  const double exact = 2.0 * 4.0 / 3.0 * core::kPi - 5.0 / 12.0 * core::kPi;
  EXPECT_NEAR(u.volume(), exact, 0.02 * exact);
  EXPECT_THROW(solid::volumetric_union({a}, 0.0), InputError);
  EXPECT_THROW(solid::volumetric_union({a}, 1e-5), InputError);  // far too many voxels
}

TEST(Volumetric, ASheetThatCrossesItselfThickensToOneCleanSolid) {
  // A flat disk thickened by h is the disk's parallel body (Steiner): 2 pi R^2 h + pi^2 R h^2 +
  // 4/3 pi h^3, 0.7312 for R = 1, h = 0.1.
  const double h = 0.1;
  const TriangleMesh flat = solid::thickened_sheet(disk(1.0), h, 0.03);
  expect_clean_solid(flat, "thickened disk");
  const double steiner = 2.0 * core::kPi * h + core::kPi * core::kPi * h * h + 4.0 / 3.0 * core::kPi * h * h * h;
  EXPECT_NEAR(flat.volume(), steiner, 0.03 * steiner);
  EXPECT_NEAR(flat.bounds().extent().y(), 2.0 * h, 0.03);
  EXPECT_TRUE(solid::is_boolean_operand(flat));
  // Two disks through each other as one sheet (a crumpled petal crosses itself so): one clean
  // solid, the two slabs less their shared cross.
  TriangleMesh crossed = disk(1.0);
  TriangleMesh upright = disk(1.0);
  for (Vec3& p : upright.positions) p = Vec3(p.x(), p.z(), p.y());
  crossed.append(upright);
  ASSERT_FALSE(core::self_intersecting_pairs(crossed).empty());
  const TriangleMesh both = solid::thickened_sheet(crossed, h, 0.03);
  expect_clean_solid(both, "thickened crossed disks");
  EXPECT_TRUE(solid::is_boolean_operand(both));
  EXPECT_NEAR(both.volume(), 2.0 * steiner - 2.0 * h * 2.0 * h * 2.0, 0.04 * steiner);
  // A closed sheet (a sphere) thickens to a ball of radius R + h: the pocket it encloses is
  // filled.
  const TriangleMesh ball = solid::thickened_sheet(core::icosphere(1.0, 4), h, 0.03);
  expect_clean_solid(ball, "thickened sphere");
  const double full = 4.0 / 3.0 * core::kPi * std::pow(1.0 + h, 3.0);
  EXPECT_NEAR(ball.volume(), full, 0.03 * full);
  EXPECT_THROW(solid::thickened_sheet(flat, 0.0, 0.03), InputError);
  EXPECT_THROW(solid::thickened_sheet(flat, h, 1e-6), InputError);
}

TEST(Solid, DefaultFlowerBecomesOneSolidCloseToItsOrgans) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"));
  const solid::SolidResult r = solid::make_solid(p);
  expect_clean_solid(r.mesh, "default flower");
  EXPECT_EQ(r.method, "exact") << r.fallback_reason;
  // Millimetres, life size: the flower's height in mm.
  const core::Bounds src = p.merged_mesh().bounds();
  EXPECT_NEAR(r.mesh.bounds().extent().y(), 1000.0 * src.extent().y(), 0.05 * 1000.0 * src.extent().y());
  // The solid stays near the organs: every point of the solid within a few wall thicknesses of
  // the source surface (struts and thickened filaments are the largest departures).
  TriangleMesh source = p.merged_mesh();
  source.transform(core::Mat4(core::Vec4(1000.0, 1000.0, 1000.0, 1.0).asDiagonal()));
  eval::DistanceOptions o;
  o.samples = 20000;
  const eval::DistanceReport c = eval::compare_meshes(source, r.mesh, o);
  EXPECT_LT(c.other_to_truth.max, 4.0) << "mm";
  EXPECT_LT(c.other_to_truth.mean, 0.5) << "mm";
}

namespace {
/// admesh's verdict on an STL, the independent check: parts, degenerate facets, edges it had to
/// fix, facets it removed, added or reversed, backwards edges, normals fixed.
struct Admesh {
  bool ran = false;
  std::map<std::string, double> stats;
};

Admesh admesh(const std::string& stl) {
  Admesh a;
  if (std::system("command -v admesh > /dev/null 2>&1") != 0) return a;
  const std::string out = stl + ".admesh.txt";
  if (std::system(("admesh '" + stl + "' > '" + out + "' 2>&1").c_str()) != 0) return a;
  a.ran = true;
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line))
    for (const char* key : {"Number of parts", "Degenerate facets", "Edges fixed", "Facets removed", "Facets added", "Facets reversed",
                            "Backwards edges", "Normals fixed"}) {
      const size_t at = line.find(key);
      if (at == std::string::npos) continue;
      const size_t colon = line.find(':', at);
      a.stats[key] = std::atof(line.c_str() + colon + 1);
    }
  return a;
}

/// With `exact`, the solid must come from the exact union, not the volumetric fallback.
void expect_printable(const flower::Plant& p, const std::string& what, const solid::SolidOptions& o = {}, bool exact = false) {
  solid::SolidResult r;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_NO_THROW(r = solid::make_solid(p, o)) << what;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "%-16s %-10s %7d triangles %4d parts %3d struts %8.0f ms%s%s\n", what.c_str(), r.method.c_str(),
               r.mesh.triangle_count(), r.parts, r.connectors, ms, r.fallback_reason.empty() ? "" : ": ", r.fallback_reason.c_str());
  expect_clean_solid(r.mesh, what);
  if (exact) {
    EXPECT_EQ(r.method, "exact") << what << ": " << r.fallback_reason;
  }
  // Merging keeps the flower's shape: the solid's surface lies on the organs, offset by the
  // inflation (Fig. 8: up to diagonal / 40 a side, about 1 mm for a 4 cm petal, at least half the
  // 0.8 mm wall), but for the seams, struts and thickened filaments; so its mean and RMS
  // distance to the zero-thickness organs stay about that offset.
  // The merge seams (struts and contact balls) are left out: they are compared with themselves.
  TriangleMesh source = p.merged_mesh();
  source.transform(core::Mat4(core::Vec4(1000.0 * o.scale, 1000.0 * o.scale, 1000.0 * o.scale, 1.0).asDiagonal()));
  source.append(r.joins);
  eval::DistanceOptions d;
  d.samples = 20000;
  const eval::DistanceReport c = eval::compare_meshes(source, r.mesh, d);
  EXPECT_LT(c.other_to_truth.mean, 0.8) << what << " (mm)";
  EXPECT_LT(c.other_to_truth.rms, 1.2) << what << " (mm)";
  // The independent tool reads what a printer gets: the binary STL.
  test::ScratchDir dir;
  const std::string stl = dir.file("solid.stl");
  io::write_stl(r.mesh, stl);
  const Admesh a = admesh(stl);
  if (!a.ran) {
    std::fprintf(stderr, "admesh is not installed: the independent check is skipped\n");
    return;
  }
  EXPECT_EQ(a.stats.at("Number of parts"), 1) << what;
  for (const char* key : {"Degenerate facets", "Edges fixed", "Facets removed", "Facets added", "Facets reversed", "Backwards edges"})
    EXPECT_EQ(a.stats.at(key), 0) << what << ": admesh " << key;
  // admesh recomputes every facet normal, rounding one product of each component to float: on
  // a needle (its edges from the first corner less than a thousandth of a radian apart) that
  // rounding alone turns the normal by more than admesh's 0.001 and it "fixes" the stored one,
  // which is the facet's own to float precision (Stl.FacetNormalIsTheStoredNeedlesOwn). Such
  // needles along boolean seams are allowed; slicers recompute normals anyway.
  int needles = 0;
  for (const core::Triangle& f : r.mesh.triangles) {
    const Vec3 p0 = r.mesh.positions[static_cast<size_t>(f[0])].cast<float>().cast<double>();
    const Vec3 e1 = r.mesh.positions[static_cast<size_t>(f[1])].cast<float>().cast<double>() - p0;
    const Vec3 e2 = r.mesh.positions[static_cast<size_t>(f[2])].cast<float>().cast<double>() - p0;
    if (e1.cross(e2).norm() < 1e-3 * e1.norm() * e2.norm()) ++needles;
  }
  EXPECT_LE(a.stats.at("Normals fixed"), needles + 1e-4 * r.mesh.triangle_count()) << what << " (" << needles << " needles)";
}
}  // namespace

TEST(Solid, AFlowerReadFromItsGltfUnitesLikeThePlant) {
  // What `anthesis solid flower.glb` gets: float32 corners, the stamen's filament and anther as
  // two organs, no flower named. Its filaments' cap centres lie a hair off their axes; pushed
  // out to the wall, they folded each cap through its tube (8 parts remeshed, 19.4k
  // triangles against 15.1k), and the organs, in no flower, were united as a balanced tree.
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"));
  const solid::SolidResult direct = solid::make_solid(p);
  test::ScratchDir dir;
  const std::string glb = dir.file("flower.glb");
  io::write_plant(p, glb);
  const flower::Plant back = io::read_plant(glb);
  ASSERT_TRUE(back.inflorescence.flowers.empty());
  const solid::SolidResult r = solid::make_solid(back);
  expect_clean_solid(r.mesh, "default flower from its glTF");
  EXPECT_EQ(r.method, "exact") << r.fallback_reason;
  EXPECT_EQ(r.repaired, 0);
  EXPECT_NEAR(r.mesh.triangle_count(), direct.mesh.triangle_count(), 0.03 * direct.mesh.triangle_count());
  EXPECT_NEAR(r.mesh.volume(), direct.mesh.volume(), 1e-3 * direct.mesh.volume());
}

// Three presets in `make test` (a plain flower, long filaments, a spiral of thick petals);
// every preset in `make test-long`.
TEST(Solid, ThreePresetsBecomeOneSolid) {
  for (const std::string name : {"default", "lily", "plumeria"}) {
    if (test::kSanitized && name != "plumeria") continue;  // the print tests unite the default flower there
    expect_printable(procedural::generate_flower(procedural::preset_params(name)), name);
  }
}

TEST(SolidLong, EveryPresetBecomesOneSolid) {
  for (const procedural::Preset& pr : procedural::presets())
    expect_printable(procedural::generate_flower(procedural::preset_params(pr.name)), pr.name);
}

/// 100 random parameter sets in 10 shards (one ctest each, so they run side by side): a third
/// of a preset's petal, leaf and stamen values drawn anew, as the generator's own tests do.
/// Shards 0 and 1 run in `make test` (under the sanitizers one set each), the rest in
/// `make test-long`.
/// The sunflower and gerbera (hundreds of florets, 3-40 s a solid) are left to EveryPreset.
class RandomSolid : public ::testing::TestWithParam<int> {};

TEST_P(RandomSolid, BecomesOneSolid) {
  const int shard = GetParam();
  // The bud (petals pressed together, 0.4-70 s a random set) is left to EveryPreset.
  const std::vector<std::string> names = {"default", "tulip", "poppy", "camellia", "cosmos", "lily", "magnolia", "plumeria", "rose", "daisy"};
#if defined(ANTHESIS_SANITIZED)
  const int count = 1;  // ten times slower: one set a shard there
#else
  const int count = 10;
#endif
  // ANTHESIS_RANDOM_SET=N runs set N alone (in its shard), to look at one case.
  const char* only = std::getenv("ANTHESIS_RANDOM_SET");
  for (int k = 0; k < count; ++k) {
    const int index = shard * 10 + k;
    if (only && std::atoi(only) != index) continue;
    core::Random rng(1000 + static_cast<uint64_t>(index));
    const std::string& name = names[static_cast<size_t>(index) % names.size()];
    procedural::ParamSet p = procedural::preset_params(name);
    for (const procedural::ParamSpec& spec : procedural::parameter_schema()) {
      if (rng.uniform() > 0.3 || spec.type != procedural::ParamType::Float) continue;
      if (spec.name.rfind("petal", 0) != 0 && spec.name.rfind("leaves", 0) != 0 && spec.name.rfind("stamen", 0) != 0) continue;
      p.set(spec.name, std::vector<double>(spec.def.size(), rng.uniform(spec.min, spec.max)));
    }
    expect_printable(procedural::generate_flower(p, static_cast<uint64_t>(index) + 1), name + " random " + std::to_string(index));
  }
}

INSTANTIATE_TEST_SUITE_P(Sets, RandomSolid, ::testing::Range(0, 2));
INSTANTIATE_TEST_SUITE_P(LongSets, RandomSolid, ::testing::Range(2, 10));

// All exact: the bellflower raceme's rounded union had two needles whose flips crossed a
// neighbour, and it went down the volumetric path (984k triangles against 190k).
TEST(Solid, SketchedLilyBecomesOneSolid) {
  expect_printable(structure::build_plant(structure::example_sketch("lily")), "sketch lily", {}, true);
}

TEST(SolidLong, SketchedFlowersBecomeOneSolid) {
  for (const std::string& name : structure::example_sketch_names())
    expect_printable(structure::build_plant(structure::example_sketch(name)), "sketch " + name, {}, true);
}

/// Every inflorescence type, basic and derived, carrying a sketched bell of five petals and a
/// pistil (the full bellflower, stamens and calyx too, is in SketchedFlowers; 80 of them on a
/// compound umbel take a minute and a half).
class InflorescenceSolid : public ::testing::TestWithParam<std::string> {};

TEST_P(InflorescenceSolid, BecomesOneSolid) {
#if defined(ANTHESIS_SANITIZED)
  if (GetParam() != "cincinnus") GTEST_SKIP() << "one type under the sanitizers, the quickest";
#endif
  structure::SketchDocument doc = structure::example_sketch("bellflower-raceme");
  doc.floral.whorls = {doc.floral.whorls[1]};  // the petals
  doc.inflorescence = structure::named_inflorescence(GetParam());
  const flower::Plant p = structure::build_plant(doc);
  expect_printable(p, GetParam());
}

// The compounds (each many flowers, 7-25 s a solid) run with `make test-long`; the basic and
// derived types with `make test`.
std::vector<std::string> inflorescence_types(bool compound) {
  std::vector<std::string> out;
  for (const std::string& n : structure::inflorescence_names())
    if (!structure::named_inflorescence(n).grafts.empty() == compound) out.push_back(n);
  return out;
}
std::string inflorescence_test_name(const ::testing::TestParamInfo<std::string>& i) {
  std::string n = i.param;
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}
INSTANTIATE_TEST_SUITE_P(Types, InflorescenceSolid, ::testing::ValuesIn(inflorescence_types(false)), inflorescence_test_name);
INSTANTIATE_TEST_SUITE_P(LongTypes, InflorescenceSolid, ::testing::ValuesIn(inflorescence_types(true)), inflorescence_test_name);

TEST(Solid, ScaleThicknessAndErrors) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"));
  const solid::SolidResult one = solid::make_solid(p), two = solid::make_solid(p, {.scale = 2.0});
  // Twice the print scale: twice the size, about eight times the volume (walls have a floor).
  EXPECT_NEAR(two.mesh.bounds().extent().y(), 2.0 * one.mesh.bounds().extent().y(), 0.01 * two.mesh.bounds().extent().y());
  EXPECT_NEAR(two.mesh.volume() / one.mesh.volume(), 8.0, 1.5);
  EXPECT_THROW(solid::make_solid(p, {.scale = 0.0}), InputError);
  EXPECT_THROW(solid::make_solid(p, {.min_thickness = -1.0}), InputError);
  EXPECT_THROW(solid::make_solid(p, {.inflation = std::nan("")}), InputError);
  EXPECT_THROW(solid::make_solid(flower::Plant{}), InputError);
}

TEST(Solid, VolumetricPathGivesTheSameFlowerWithinVoxels) {
  // Under the sanitizers the plumeria (11 organs) instead of the tulip (33): the same paths.
  const flower::Plant p = procedural::generate_flower(procedural::preset_params(test::kSanitized ? "plumeria" : "tulip"));
  const solid::SolidResult exact = solid::make_solid(p);
#if defined(ANTHESIS_SANITIZED)
  const double voxel = 0.6;  // an eighth of the voxels: the same path, six times faster there
#else
  const double voxel = 0.3;
#endif
  const solid::SolidResult vol = solid::make_solid(p, {.force_volumetric = true, .voxel = voxel});
  EXPECT_EQ(vol.method, "volumetric");
  expect_clean_solid(vol.mesh, "volumetric tulip");
  eval::DistanceOptions o;
  o.samples = 20000;
  const eval::DistanceReport d = eval::compare_meshes(exact.mesh, vol.mesh, o);
  EXPECT_LT(d.chamfer, voxel) << "mm";  // about a voxel
  EXPECT_NEAR(vol.mesh.volume(), exact.mesh.volume(), 0.15 * exact.mesh.volume());
}

TEST(Solid, ProgressRisesToOneAndCancelStopsTheWork) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"));
  std::vector<double> seen;
  std::mutex m;
  const solid::SolidResult r = solid::make_solid(p, {.progress = [&](double f) {
                                                   const std::lock_guard<std::mutex> lock(m);
                                                   seen.push_back(f);
                                                   return true;
                                                 }});
  EXPECT_TRUE(r.ok()) << r.failure;
  EXPECT_TRUE(r.problems.none());
  ASSERT_GE(seen.size(), 5u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  // A callback that says stop once the organs are built: the union never runs.
  int calls = 0;
  EXPECT_THROW(solid::make_solid(p, {.progress = [&](double f) {
                                       ++calls;
                                       return f < 0.15;
                                     }}),
               core::Cancelled);
  EXPECT_GE(calls, 1);
}
