// Mean value geometry encoding and the deformation that keeps it (core/mean_value_deform.h).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/mean_value_deform.h"
#include "core/mesh_edges.h"

namespace anthesis::core {
namespace {


// A curved sheet: a 9 x 9 grid on a paraboloid, the shape of a cupped petal.
TriangleMesh cupped_sheet() {
  TriangleMesh m;
  const int n = 9;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i / 4.0 - 1, y = j / 4.0 - 1;
      m.add_vertex(Vec3(x, y, 0.3 * (x * x + y * y)));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      m.add_triangle(a, a + 1, a + n + 1);
      m.add_triangle(a, a + n + 1, a + n);
    }
  return m;
}

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

TEST(MeanValueDeform, RestTargetsGiveTheRestShape) {
  const TriangleMesh m = cupped_sheet();
  const MeanValueEncoding code = encode_mean_value(m);
  // Rows of W are normalised, and the rest shape is what the code decodes to.
  for (int i = 0; i < m.vertex_count(); ++i) EXPECT_NEAR(code.weights.row(i).sum(), 1.0, 1e-12);
  std::vector<SoftTarget> targets;
  const std::vector<std::vector<int>> loops = boundary_loops(m);
  for (int v : loops.front()) targets.push_back({v, m.positions[static_cast<size_t>(v)], 0.02});
  std::vector<Vec3> start = m.positions;
  for (Vec3& p : start) p.z() = 0;  // flattened
  const std::vector<Vec3> x = deform_mean_value(code, start, targets, {1.0, 100});
  EXPECT_LT(max_distance(x, m.positions), 1e-2);
}

TEST(MeanValueDeform, RotationInvariant) {
  // Targets on the boundary rotated 90 degrees about a tilted axis and moved: the decoded shape
  // is the rest shape under the same rigid motion (the code is written in each vertex's frame).
  const TriangleMesh m = cupped_sheet();
  const MeanValueEncoding code = encode_mean_value(m);
  const Eigen::AngleAxisd r(M_PI / 2, Vec3(1, 1, 0).normalized());
  const Vec3 t(0.5, -2, 1);
  std::vector<Vec3> moved;
  for (const Vec3& p : m.positions) moved.push_back(r * p + t);
  std::vector<SoftTarget> targets;
  const std::vector<std::vector<int>> loops = boundary_loops(m);
  for (int v : loops.front()) targets.push_back({v, moved[static_cast<size_t>(v)], 0.02});
  // Soft targets (0.02, as paper 001's w_con) set the rotation slowly: 0.36 off after 10
  // solves, 0.06 after 50, 0.004 after 100.
  const std::vector<Vec3> x = deform_mean_value(code, m.positions, targets, {1.0, 100});
  EXPECT_LT(max_distance(x, moved), 0.01);
}

TEST(MeanValueDeform, BoundaryPullKeepsTheCup) {
  // One edge of the boundary pulled out by 0.3 (the sheet is 2 wide): the sheet follows, its
  // cup kept (the middle stays below the edge's mean height by nearly as much as at rest).
  const TriangleMesh m = cupped_sheet();
  const MeanValueEncoding code = encode_mean_value(m);
  std::vector<SoftTarget> targets;
  const std::vector<std::vector<int>> loops = boundary_loops(m);
  for (int v : loops.front()) {
    Vec3 p = m.positions[static_cast<size_t>(v)];
    if (p.x() > 0.99) p.x() += 0.3;
    targets.push_back({v, p, 0.02});
  }
  std::vector<Vec3> x = m.positions;
  for (int round = 0; round < 10; ++round) x = deform_mean_value(code, x, targets, {1.0, 2});
  const size_t corner = 8, middle = 40;  // (1, -1) and (0, 0)
  EXPECT_GT(x[corner].x(), 1.1);
  const double rest_depth = m.positions[corner].z() - m.positions[middle].z();
  const double depth = x[corner].z() - x[middle].z();
  EXPECT_GT(depth, 0.7 * rest_depth);
}

TEST(MeanValueDeform, TargetsOnSomeCoordinates) {
  // Every vertex held at its depth alone and the boundary's x and y alone: the flattened start
  // comes back to the cup, each coordinate solved with its own weights.
  const TriangleMesh m = cupped_sheet();
  const MeanValueEncoding code = encode_mean_value(m);
  std::vector<SoftTarget> targets;
  for (int i = 0; i < m.vertex_count(); ++i) targets.push_back({i, m.positions[static_cast<size_t>(i)], 1.0, Vec3(0, 0, 1)});
  const std::vector<std::vector<int>> loops = boundary_loops(m);
  for (int v : loops.front()) targets.push_back({v, m.positions[static_cast<size_t>(v)], 0.02, Vec3(1, 1, 0)});
  std::vector<Vec3> start = m.positions;
  for (Vec3& p : start) p *= 0.8;
  const std::vector<Vec3> x = deform_mean_value(code, start, targets, {1.0, 20});
  EXPECT_LT(max_distance(x, m.positions), 1e-2);
  // A coordinate no target weighs on is refused.
  EXPECT_THROW(deform_mean_value(code, m.positions, {{0, Vec3::Zero(), 1.0, Vec3(1, 1, 0)}}), InputError);
}

TEST(MeanValueDeform, BadInputIsNamed) {
  const TriangleMesh m = cupped_sheet();
  const MeanValueEncoding code = encode_mean_value(m);
  EXPECT_THROW(encode_mean_value(TriangleMesh{}), InputError);
  EXPECT_THROW(deform_mean_value(code, m.positions, {}), InputError);
  EXPECT_THROW(deform_mean_value(code, std::vector<Vec3>(3), {{0, Vec3::Zero(), 1}}), InputError);
  EXPECT_THROW(deform_mean_value(code, m.positions, {{1000, Vec3::Zero(), 1}}), InputError);
  EXPECT_THROW(deform_mean_value(code, m.positions, {{0, Vec3(NAN, 0, 0), 1}}), InputError);
  EXPECT_THROW(deform_mean_value(code, m.positions, {{0, Vec3::Zero(), 0}}), InputError);
}

}  // namespace
}  // namespace anthesis::core
