// The pieces the pipelines share that moved down into core: the topology report and its
// problem bits, progress and cancellation, cameras and ray casting, option tables.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "core/camera.h"
#include "core/check.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/raycast.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "fixtures.h"

using namespace anthesis;
using core::Vec3;

TEST(Topology, CubeIsASolid) {
  const core::TopologyReport r = core::analyze_topology(core::box(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.edge_manifold());
  EXPECT_TRUE(r.vertex_manifold());
  EXPECT_TRUE(r.oriented());
  EXPECT_EQ(r.self_intersections, 0);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  EXPECT_TRUE(r.is_solid());
  EXPECT_TRUE(r.problems(true).empty());
}

TEST(Topology, CubeWithAFaceRemovedSaysWhy) {
  core::TriangleMesh m = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2);
  const core::TopologyReport r = core::analyze_topology(m);
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.boundary_edges, 4);
  EXPECT_EQ(r.euler_characteristic, 1);
  EXPECT_FALSE(r.is_solid());
  const auto p = r.problems(true);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0], "not closed: 1 boundary loop (4 boundary edges)");
}

TEST(Topology, NonManifoldMisorientedAndSelfIntersecting) {
  // Three triangles on one edge.
  core::TriangleMesh fin;
  fin.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, 0), Vec3(0.5, 0, 1)};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_EQ(core::analyze_topology(fin).non_manifold_edges, 1);
  // Two cubes touching at one corner vertex: a non-manifold vertex.
  core::TriangleMesh bow = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  bow.append(core::box(Vec3(1, 1, 1), Vec3(2, 2, 2)));
  const auto rb = core::analyze_topology(bow);
  EXPECT_EQ(rb.non_manifold_vertices, 1);
  EXPECT_EQ(rb.components, 1);
  EXPECT_TRUE(rb.closed());
  // A flipped triangle.
  core::TriangleMesh flip = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  std::swap(flip.triangles[5][1], flip.triangles[5][2]);
  const auto rf = core::analyze_topology(flip);
  EXPECT_EQ(rf.misoriented_edges, 3);
  EXPECT_FALSE(rf.is_solid());
  // Two overlapping cubes intersect each other.
  core::TriangleMesh two = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  two.append(core::box(Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)));
  const auto rt = core::analyze_topology(two);
  EXPECT_GT(rt.self_intersections, 0);
  EXPECT_EQ(rt.components, 2);
  EXPECT_FALSE(rt.is_solid());
  // Two disjoint cubes are a valid solid of two components.
  core::TriangleMesh apart = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  apart.append(core::box(Vec3(3, 0, 0), Vec3(4, 1, 1)));
  const auto ra = core::analyze_topology(apart);
  EXPECT_EQ(ra.components, 2);
  EXPECT_TRUE(ra.is_solid());
  // An inside-out cube is closed and manifold but not a solid.
  core::TriangleMesh inv = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  inv.flip_orientation();
  EXPECT_FALSE(core::analyze_topology(inv).is_solid());
}

TEST(Topology, TorusAndSeamWelding) {
  // A torus from a swept closed circle: Euler characteristic 0.
  const core::TriangleMesh t = test::torus(24, 12);
  const auto r = core::analyze_topology(t);
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.self_intersections, 0);
  EXPECT_TRUE(r.is_solid()) << r.to_text();
  // A cube with split vertices (as UV seams make) is closed once welded.
  core::TriangleMesh split = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  core::TriangleMesh soup;
  for (const auto& f : split.triangles) {
    const int base = soup.vertex_count();
    for (int v : f) soup.add_vertex(split.positions[v]);
    soup.add_triangle(base, base + 1, base + 2);
  }
  EXPECT_TRUE(core::analyze_topology(soup).closed());
  EXPECT_FALSE(core::analyze_topology(soup, {.weld = false}).closed());
}

TEST(Topology, ProblemBitsMatchTheWords) {
  core::TriangleMesh m = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_TRUE(core::analyze_topology(m).problem_set(true).none());
  m.triangles.erase(m.triangles.begin());
  const core::Problems open = core::analyze_topology(m).problem_set(true);
  EXPECT_TRUE(open.only(core::Problem::NotClosed));
  EXPECT_FALSE(open.has(core::Problem::InsideOut));  // an open mesh has no inside to turn out
  core::TriangleMesh inv = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  inv.flip_orientation();
  EXPECT_TRUE(core::analyze_topology(inv).problem_set(true).only(core::Problem::InsideOut));
  EXPECT_TRUE(core::analyze_topology(inv).problem_set(false).none());
  // Two boxes through each other: crossings and nothing else, one line of words each.
  core::TriangleMesh two = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  two.append(core::box(Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)));
  const core::TopologyReport r = core::analyze_topology(two);
  EXPECT_TRUE(r.problem_set(true).only(core::Problem::SelfIntersecting)) << r.to_text();
  EXPECT_EQ(r.problems(true).size(), 1u);
  core::Problems set = core::Problem::Degenerate;
  set |= core::Problem::SelfIntersecting;
  EXPECT_TRUE(set.has(core::Problem::Degenerate) && set.has(core::Problem::SelfIntersecting));
  EXPECT_FALSE(set.only(core::Problem::Degenerate));
  EXPECT_TRUE(set.without(core::Problem::SelfIntersecting).only(core::Problem::Degenerate));
}

TEST(Progress, StagesNestIntoOneRisingFraction) {
  std::vector<double> seen;
  const core::Progress p([&](double f) {
    seen.push_back(f);
    return true;
  });
  const core::Progress second = p.sub(0.5, 1.0);
  p.sub(0.0, 0.5).report(0.5);    // a quarter
  second.sub(0.5, 1.0).report(0.0);  // three quarters
  second.report(0.2);             // below what was reported: held at three quarters
  p.report(1.0);
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_DOUBLE_EQ(seen[0], 0.25);
  EXPECT_DOUBLE_EQ(seen[1], 0.75);
  EXPECT_DOUBLE_EQ(seen[2], 0.75);
  EXPECT_DOUBLE_EQ(seen[3], 1.0);
  // A stage handed to work that takes a plain callback reports into its own share.
  const core::ProgressFn inner = p.sub(0.0, 0.5).callback();
  ASSERT_TRUE(inner);
  EXPECT_TRUE(inner(1.0));  // half of the whole: below what was reported, so held at 1
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  // No callback: reports cost nothing and never cancel.
  const core::Progress none;
  EXPECT_FALSE(none.active());
  EXPECT_FALSE(none.callback());
  EXPECT_NO_THROW(none.sub(0.2, 0.4).report(0.5));
}

TEST(Progress, CancelStopsTheWorkOnEveryThread) {
  std::atomic<int> calls{0};
  const core::Progress p([&](double f) {
    ++calls;
    return f < 0.5;
  });
  EXPECT_NO_THROW(p.report(0.4));
  EXPECT_THROW(p.report(0.6), core::Cancelled);
  EXPECT_EQ(calls.load(), 2);
  // Once cancelled, every later report and check throws without asking again.
  std::atomic<int> thrown{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      try {
        p.sub(0.0, 0.1).report(0.1);
      } catch (const core::Cancelled&) {
        ++thrown;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(thrown.load(), 4);
  EXPECT_THROW(p.check(), core::Cancelled);
  EXPECT_EQ(calls.load(), 2);
}

TEST(Camera, ProjectionAndRaysAreInverse) {
  for (const core::Projection proj : {core::Projection::Perspective, core::Projection::Orthographic}) {
    core::Camera cam;
    cam.projection = proj;
    cam.eye = Vec3(0.3, 0.2, 5.0);
    cam.half_height = proj == core::Projection::Perspective ? std::tan(0.25) : 1.5;
    cam.width = 640;
    cam.height = 480;
    for (const auto& px : {core::Vec2(0.5, 0.5), core::Vec2(320, 240), core::Vec2(639.5, 17.25)}) {
      Vec3 o, d;
      cam.ray(px.x(), px.y(), o, d);
      EXPECT_NEAR(d.norm(), 1.0, 1e-12);
      const Vec3 p = o + 3.7 * d;  // any point on the ray projects back to the pixel
      EXPECT_NEAR((cam.project(p) - px).norm(), 0.0, 1e-9);
    }
    // The image centre looks along the forward axis; +x of the image is +right.
    EXPECT_NEAR((cam.project(cam.eye + 2.0 * cam.forward) - core::Vec2(320, 240)).norm(), 0.0, 1e-9);
    EXPECT_GT(cam.project(cam.eye + 2.0 * cam.forward + 0.1 * cam.right).x(), 320.0);
  }
}

TEST(RayCaster, HitsTheNearestSurfaceWithItsNormal) {
  const std::vector<core::TriangleMesh> meshes = {core::box(Vec3(-1, -1, -1), Vec3(1, 1, 1)), core::TriangleMesh{},
                                                  core::icosphere(0.5, 3, Vec3(0, 0, -4))};
  const core::RayCaster caster(meshes);
  const core::RayHit h = caster.intersect(Vec3(0.2, 0.1, 10), Vec3(0, 0, -1));
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.mesh, 0);
  EXPECT_NEAR(h.t, 9.0, 1e-5);  // Embree works in float
  EXPECT_NEAR(h.normal.z(), 1.0, 1e-6);
  // Past the box (tnear beyond its far side), the sphere.
  const core::RayHit h2 = caster.intersect(Vec3(0, 0, 10), Vec3(0, 0, -1), 1e30, 11.5);
  ASSERT_TRUE(h2.hit);
  EXPECT_EQ(h2.mesh, 2);
  EXPECT_NEAR(h2.t, 13.5, 2e-3);  // the icosphere's facets sit inside the true sphere
  EXPECT_TRUE(caster.occluded(Vec3(0, 0, 10), Vec3(0, 0, -1), 20.0));
  EXPECT_FALSE(caster.occluded(Vec3(0, 0, 10), Vec3(0, 0, -1), 8.0));
  EXPECT_FALSE(caster.intersect(Vec3(5, 5, 10), Vec3(0, 0, -1)).hit);
}

namespace {
struct Demo {
  double length = 1.0;
  int count = 3;
  bool flag = false;
  uint64_t seed = 7;
};
}  // namespace

TEST(Options, OneTableChecksEveryNumber) {
  const core::OptionTable<Demo> table = {{"length", &Demo::length, 0.5, 2.0, "mm", "how long"},
                                         {"count", &Demo::count, 1, 10, "", "how many"},
                                         {"flag", &Demo::flag, 0, 0, "", "on or off"},
                                         {"seed", &Demo::seed, 0, 0, "", "random seed"}};
  EXPECT_NO_THROW(core::check_options(Demo{}, table, "demo."));
  ASSERT_NE(core::find_option(table, "count"), nullptr);
  EXPECT_EQ(core::find_option(table, "nothing"), nullptr);
  auto message = [&](const Demo& d) {
    try {
      core::check_options(d, table, "demo.");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({.length = 0.25}), "demo.length = 0.25 is outside [0.5, 2]");
  EXPECT_EQ(message({.count = 11}), "demo.count = 11 is outside [1, 10]");
  EXPECT_EQ(message({.length = std::nan("")}), "demo.length = nan is outside [0.5, 2]");
  EXPECT_EQ(message({.seed = 0}), "");  // seeds and flags have no range
}

TEST(Check, NumbersAreWrittenShortestFirst) {
  EXPECT_EQ(core::format_number(0.9), "0.9");
  EXPECT_EQ(core::format_number(1000000), "1000000");
  EXPECT_EQ(core::format_number(-0.0), "0");
  EXPECT_EQ(core::format_number(1e20), "1e+20");
  EXPECT_EQ(core::format_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(core::format_number(-3), "-3");
  EXPECT_EQ(core::format_number(1e-5), "1e-05");
}
