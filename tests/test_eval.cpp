#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/shapes.h"
#include "eval/distance.h"
#include "core/topology.h"
#include "fixtures.h"
#include "test_util.h"

#include <algorithm>
#include <nlohmann/json.hpp>

using namespace anthesis;
using core::Vec3;

namespace {
/// Exact point-to-mesh distance by trying every triangle.
double brute_distance(const Vec3& p, const core::TriangleMesh& m) {
  double best = INFINITY;
  for (const auto& t : m.triangles)
    best = std::min(best, eval::point_triangle_distance(p, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]));
  return best;
}
}  // namespace

TEST(Distance, PointTriangleRegions) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_NEAR(eval::point_triangle_distance(Vec3(0.2, 0.2, 0.5), a, b, c), 0.5, 1e-15);  // face
  EXPECT_NEAR(eval::point_triangle_distance(Vec3(-1, -1, 0), a, b, c), std::sqrt(2.0), 1e-15);  // vertex
  EXPECT_NEAR(eval::point_triangle_distance(Vec3(0.5, -2, 0), a, b, c), 2.0, 1e-15);  // edge ab
  EXPECT_NEAR(eval::point_triangle_distance(Vec3(1, 1, 0), a, b, c), std::sqrt(0.5), 1e-15);  // edge bc
  EXPECT_NEAR(eval::point_triangle_distance(Vec3(1, 1, 1), a, a, a), std::sqrt(3.0), 1e-15);  // degenerate
}

TEST(Distance, SurfaceDistanceMatchesBruteForce) {
  const core::TriangleMesh m = core::ellipsoid(Vec3(1, 0.6, 0.8), Vec3::Zero(), 10, 14);
  const eval::SurfaceDistance d(m);
  core::Random rng(11);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = rng.unit_vector() * rng.uniform(0.2, 2.0);
    EXPECT_NEAR(d.distance(p), brute_distance(p, m), 1e-12) << i;
  }
}

TEST(Distance, SurfaceDistanceIsExactOnMixedTriangleSizes) {
  // A fine sphere beside a box of huge triangles and a sheet: the split of large triangles
  // and the radius search must still find the nearest one.
  core::TriangleMesh m = core::icosphere(0.1, 4);
  m.append(core::box(Vec3(-3, -3, -3), Vec3(3, -2.9, 3)));
  core::TriangleMesh sheet = core::icosphere(0.05, 1, Vec3(0.12, 0, 0));
  m.append(sheet);
  const eval::SurfaceDistance d(m);
  core::Random rng(12);
  for (int i = 0; i < 400; ++i) {
    const Vec3 p = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 1), rng.uniform(-3, 3)) * (i % 2 ? 1.0 : 0.05);
    EXPECT_NEAR(d.distance(p), brute_distance(p, m), 1e-12) << i;
  }
}

TEST(Distance, SamplesAreUniformByArea) {
  // Two unit squares side by side, one split into 2 triangles and one into 32: half the
  // samples must land on each.
  core::TriangleMesh m;
  for (int i = 0; i <= 1; ++i)
    for (int j = 0; j <= 1; ++j) m.add_vertex(Vec3(i, j, 0));
  m.add_triangle(0, 2, 3);
  m.add_triangle(0, 3, 1);
  const core::TriangleMesh fine = [] {
    core::TriangleMesh f;
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; j <= 4; ++j) f.add_vertex(Vec3(2 + 0.25 * i, 0.25 * j, 0));
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        f.add_triangle(i * 5 + j, (i + 1) * 5 + j, (i + 1) * 5 + j + 1);
        f.add_triangle(i * 5 + j, (i + 1) * 5 + j + 1, i * 5 + j + 1);
      }
    return f;
  }();
  m.append(fine);
  core::Random rng(3);
  const auto s = eval::sample_surface(m, 40000, rng);
  int left = 0;
  for (const Vec3& p : s.points) left += p.x() < 1.5;
  EXPECT_NEAR(left, 20000, 400);
}

TEST(Distance, ConcentricSpheresMatchTheAnalyticDistance) {
  const core::TriangleMesh a = core::icosphere(1.0, 5), b = core::icosphere(1.1, 5);
  eval::DistanceOptions o;
  o.samples = test::cases(50000, 15000);
  const eval::DistanceReport r = eval::compare_meshes(a, b, o);
  EXPECT_NEAR(r.chamfer, 0.1, 0.002);
  EXPECT_NEAR(r.hausdorff, 0.1, 0.002);
  EXPECT_NEAR(r.truth_diagonal, 2.0 * std::sqrt(3.0), 1e-3);
  EXPECT_NEAR(r.chamfer_by_diagonal(), 0.1 / (2 * std::sqrt(3.0)), 0.002 / 3.4);
  EXPECT_NEAR(r.chamfer_unit_cube(), 0.05, 0.001);  // the truth's longest side is 2
  const eval::DistanceReport z = eval::compare_meshes(a, a, o);
  EXPECT_LT(z.chamfer, 1e-12);
  EXPECT_LT(z.hausdorff, 1e-12);
}

TEST(Distance, OneSidedReportsSeeAMissingPart) {
  // The other mesh lacks the second sphere: completeness suffers, accuracy does not.
  core::TriangleMesh truth = core::icosphere(1.0, 3);
  truth.append(core::icosphere(1.0, 3, Vec3(5, 0, 0)));
  const core::TriangleMesh other = core::icosphere(1.0, 3);
  const eval::DistanceReport r = eval::compare_meshes(truth, other, {20000, 2});
  EXPECT_LT(r.other_to_truth.max, 1e-9);
  EXPECT_NEAR(r.truth_to_other.max, 5.0, 0.01);  // far side of the second sphere: 6 - 1, as sampled
  EXPECT_NEAR(r.hausdorff, r.truth_to_other.max, 1e-12);
  EXPECT_THROW(eval::compare_meshes(core::TriangleMesh{}, other), InputError);
}

// --- organ-by-organ evaluation ---------------------------------------------------------------

#include "eval/organs.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"

namespace anthesis {
namespace {

using flower::OrganKind;

// The plant with the organs of each kind in reverse order (so names no longer say which is
// which) and every organ moved by `shift`.
flower::Plant shuffled(const flower::Plant& p, const Vec3& shift) {
  flower::Plant q;
  q.name = p.name;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
    flower::Organ o = p.organs[static_cast<size_t>(i)];
    o.mesh = p.world_mesh(i);
    for (Vec3& v : o.mesh.positions) v += shift;
    o.parent = -1;
    o.local = core::Transform{};
    o.morph_targets.clear();
    o.morph_weights.clear();
    q.organs.push_back(std::move(o));
  }
  std::stable_sort(q.organs.begin(), q.organs.end(), [](const flower::Organ& a, const flower::Organ& b) { return a.kind < b.kind; });
  for (OrganKind k : flower::kAllOrganKinds) {
    auto first = std::find_if(q.organs.begin(), q.organs.end(), [&](const flower::Organ& o) { return o.kind == k; });
    auto last = std::find_if(first, q.organs.end(), [&](const flower::Organ& o) { return o.kind != k; });
    std::reverse(first, last);
  }
  return q;
}

TEST(OrganEval, MatchingFindsEachOrganWhateverItsName) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 1);
  const flower::Plant q = shuffled(p, Vec3(0.0001, 0, 0));
  const auto matches = eval::match_organs(p, q);
  int organs = 0;
  for (const auto& o : p.organs) organs += !o.mesh.empty();
  ASSERT_EQ(static_cast<int>(matches.size()), organs);
  int renamed = 0;
  for (const auto& m : matches) {
    EXPECT_NEAR(m.centre_distance, 0.0001, 1e-9) << m.truth_name << " -> " << m.other_name;
    EXPECT_EQ(p.organs[static_cast<size_t>(m.truth)].kind, q.organs[static_cast<size_t>(m.other)].kind);
    renamed += !m.same_name;
  }
  EXPECT_GT(renamed, 10);  // the petals and stamens were renamed, and still found
}

TEST(OrganEval, PerOrganDistancesTopologyAndReport) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  flower::Plant q = shuffled(p, Vec3::Zero());
  // One petal moved 2 mm, one stamen lost.
  int moved = -1;
  for (size_t i = 0; i < q.organs.size(); ++i) {
    if (q.organs[i].kind == OrganKind::Petal) {
      for (Vec3& v : q.organs[i].mesh.positions) v.y() += 0.002;
      moved = static_cast<int>(i);
      break;
    }
  }
  ASSERT_GE(moved, 0);
  const auto stamen = std::find_if(q.organs.begin(), q.organs.end(), [](const flower::Organ& o) { return o.kind == OrganKind::Stamen; });
  q.organs.erase(stamen);
  eval::OrganEvalOptions opt;
  opt.samples = 5000;
  opt.whole_samples = 20000;
  const eval::OrganEvaluation e = eval::evaluate_organs(p, q, opt);
  ASSERT_EQ(e.missing.size(), 1u);
  EXPECT_EQ(e.missing[0].rfind("stamen.", 0), 0u);
  EXPECT_TRUE(e.extra.empty());
  const double extent = e.extent;
  int exact = 0;
  for (const auto& s : e.organs) {
    if (s.match.kind == OrganKind::Petal && s.hausdorff_unit > 1e-3) {
      // The moved petal: 2 mm at most, in unit-cube terms.
      EXPECT_NEAR(s.hausdorff_unit, 0.002 / extent, 0.0005 / extent);
    } else {
      EXPECT_LT(s.chamfer_unit, 1e-6) << s.match.truth_name;
      ++exact;
    }
    // The procedural organs have the topology their kind should have.
    EXPECT_TRUE(s.topology.ok) << s.match.truth_name << ": " << s.topology.components << " parts, " << s.topology.boundary_loops
                               << " loops, chi " << s.topology.euler_characteristic;
  }
  EXPECT_EQ(exact, static_cast<int>(e.organs.size()) - 1);
  const std::string md = e.to_markdown("tulip");
  EXPECT_NE(md.find("| truth | reconstruction | kind | Chamfer | Hausdorff | topology | expected |"), std::string::npos);
  size_t rows = 0;
  for (size_t at = md.find("\n| "); at != std::string::npos; at = md.find("\n| ", at + 1)) ++rows;
  EXPECT_EQ(rows, e.organs.size() + 1);  // the header and a row an organ
  EXPECT_NE(md.find("Missing from the reconstruction: stamen."), std::string::npos) << md;
  const auto j = nlohmann::json::parse(e.to_json());
  EXPECT_EQ(j["organs"].size(), e.organs.size());
}

TEST(OrganEval, TopologyOfEachKind) {
  // A petal in two pieces is not one sheet; a torus is no tube; a capped tube is.
  core::TriangleMesh two = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  two.triangles.resize(2);  // one square face: a disk
  EXPECT_TRUE(eval::check_organ_topology(two, OrganKind::Petal).ok);
  core::TriangleMesh pair = two;
  core::TriangleMesh other = two;
  for (Vec3& v : other.positions) v.x() += 3;
  pair.append(other);
  EXPECT_FALSE(eval::check_organ_topology(pair, OrganKind::Petal).ok);
  EXPECT_TRUE(eval::check_organ_topology(core::icosphere(1.0, 2), OrganKind::Stamen).ok);
  core::Polyline axis;
  axis.points = {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0.2, 2, 0)};
  EXPECT_TRUE(eval::check_organ_topology(core::sweep_tube(axis, {0.1}), OrganKind::Stem).ok);  // capped
  core::SweepOptions open;
  open.cap_start = open.cap_end = false;
  const auto tube = eval::check_organ_topology(core::sweep_tube(axis, {0.1}, open), OrganKind::Pistil);
  EXPECT_TRUE(tube.ok);
  EXPECT_EQ(tube.boundary_loops, 2);
  const core::TriangleMesh t = test::torus(16, 8);
  EXPECT_FALSE(eval::check_organ_topology(t, OrganKind::Stem).ok);
  EXPECT_FALSE(eval::check_organ_topology(t, OrganKind::Petal).ok);
}

}  // namespace
}  // namespace anthesis
