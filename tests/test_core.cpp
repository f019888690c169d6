#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/base64.h"
#include "core/bspline.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "core/laplacian.h"
#include "core/mesh_edges.h"
#include "core/planar_mesh.h"
#include "core/random.h"
#include "core/self_intersection.h"
#include "core/shapes.h"
#include "core/transform.h"
#include "test_util.h"

using namespace anthesis;
using namespace anthesis::core;

TEST(Mesh, BoxAreaVolumeBoundsAndEdges) {
  const TriangleMesh b = box(Vec3(0, 0, 0), Vec3(1, 2, 3));
  EXPECT_EQ(b.vertex_count(), 8);
  EXPECT_EQ(b.triangle_count(), 12);
  EXPECT_NEAR(b.area(), 2 * (2 + 3 + 6), 1e-12);
  EXPECT_NEAR(b.volume(), 6.0, 1e-12);
  EXPECT_NEAR(b.bounds().diagonal(), std::sqrt(14.0), 1e-12);
  const auto edges = mesh_edges(b);
  EXPECT_EQ(edges.size(), 18u);
  for (const Edge& e : edges) {
    EXPECT_EQ(e.faces.size(), 2u);
    EXPECT_EQ(e.forward_uses, 1);
    EXPECT_EQ(e.backward_uses, 1);
  }
  EXPECT_TRUE(boundary_loops(b).empty());
}

TEST(Mesh, BoundaryLoopOfAnOpenBox) {
  TriangleMesh b = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  b.triangles.erase(b.triangles.begin(), b.triangles.begin() + 2);  // the z = 0 face
  const auto loops = boundary_loops(b);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 4u);
  const std::vector<bool> on = boundary_vertices(b.triangles, b.positions.size());
  std::vector<bool> expect(b.positions.size(), false);
  for (int v : loops[0]) expect[v] = true;
  EXPECT_EQ(on, expect);
  EXPECT_EQ(std::count(on.begin(), on.end(), true), 4);
  const TriangleMesh closed = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const std::vector<bool> none = boundary_vertices(closed.triangles, closed.positions.size());
  EXPECT_EQ(std::count(none.begin(), none.end(), true), 0);
}

TEST(Mesh, TransformKeepsVolumeSignAndScalesIt) {
  TriangleMesh b = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  Mat4 m = Mat4::Identity();
  m(0, 0) = -2.0;  // a mirror with scale 2
  b.transform(m);
  EXPECT_NEAR(b.volume(), 2.0, 1e-12);  // winding flipped with the mirror: still outward
  EXPECT_NEAR(b.bounds().min.x(), -2.0, 1e-12);
}

TEST(Mesh, AppendFillsMissingAttributes) {
  TriangleMesh a = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  a.uvs.assign(a.positions.size(), Vec2(0.5, 0.5));
  TriangleMesh b = box(Vec3(2, 0, 0), Vec3(3, 1, 1));
  b.normals.clear();
  a.append(b);
  EXPECT_EQ(a.vertex_count(), 16);
  EXPECT_EQ(a.uvs.size(), 16u);
  EXPECT_EQ(a.normals.size(), 16u);
  EXPECT_EQ(a.triangles.back()[0] >= 8, true);
  EXPECT_NEAR(a.volume(), 2.0, 1e-12);
  EXPECT_NO_THROW(a.check());
}

TEST(Mesh, CheckNamesTheProblem) {
  TriangleMesh m = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.triangles[3][1] = 99;
  try {
    m.check("cube");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 3 has vertex index 99"), std::string::npos) << e.what();
  }
  m = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.positions[2].x() = std::nan("");
  EXPECT_THROW(m.check(), InputError);
}

TEST(Mesh, WeldMergesIdenticalPositions) {
  TriangleMesh m;
  for (int k = 0; k < 2; ++k) {
    m.add_vertex(Vec3(0, 0, 0));
    m.add_vertex(Vec3(1, 0, 0));
    m.add_vertex(Vec3(0, 1, 0));
  }
  m.add_triangle(0, 1, 2);
  m.add_triangle(3, 5, 4);
  EXPECT_EQ(m.weld_exact(), 3);
  EXPECT_EQ(m.vertex_count(), 3);
  EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 1}));
}

TEST(Transform, MatrixRoundTripAndCompose) {
  Transform t;
  t.translation = Vec3(1, 2, 3);
  t.rotation = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  t.scale = Vec3(2, 2, 2);
  const Transform back = Transform::from_matrix(t.matrix());
  EXPECT_TRUE(back.translation.isApprox(t.translation));
  EXPECT_TRUE(back.scale.isApprox(t.scale));
  EXPECT_LT((back.matrix() - t.matrix()).norm(), 1e-12);
  const Vec3 p(0.3, -0.2, 0.9);
  EXPECT_TRUE(t.apply_point(p).isApprox((t.matrix() * p.homogeneous()).head<3>()));
  const Transform c = compose(t, t);
  EXPECT_TRUE(c.apply_point(p).isApprox(t.apply_point(t.apply_point(p))));
  Mat4 shear = Mat4::Identity();
  shear(0, 1) = 0.5;
  EXPECT_THROW(Transform::from_matrix(shear), InputError);
}

TEST(Polyline, ResampleKeepsLengthAndSpacing) {
  Polyline p;
  p.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 3, 0)};
  EXPECT_DOUBLE_EQ(p.length(), 4.0);
  const Polyline r = p.resampled(9);
  ASSERT_EQ(r.size(), 9);
  for (int i = 1; i < 9; ++i) EXPECT_NEAR((r.points[i] - r.points[i - 1]).norm(), 0.5, 1e-12);
  EXPECT_TRUE(r.points.back().isApprox(Vec3(1, 3, 0)));
  EXPECT_TRUE(p.point_at(2.0).isApprox(Vec3(1, 1, 0)));
  EXPECT_THROW(p.resampled(1), InputError);
}

TEST(Polyline, RotationMinimizingFramesOnAHelixAreOrthonormalAndDoNotTwist) {
  Polyline helix;
  for (int i = 0; i <= 400; ++i) {
    const double t = i * 0.02;
    helix.points.emplace_back(std::cos(t), 0.3 * t, std::sin(t));
  }
  const auto f = helix.rotation_minimizing_frames(Vec3::UnitY());
  const auto tan = helix.tangents();
  for (size_t i = 0; i < f.size(); ++i) {
    EXPECT_NEAR(f[i].normal.norm(), 1.0, 1e-9);
    EXPECT_NEAR(f[i].normal.dot(f[i].tangent), 0.0, 1e-9);
    EXPECT_NEAR(f[i].binormal.dot(f[i].normal), 0.0, 1e-9);
    EXPECT_NEAR(f[i].tangent.dot(tan[i]), 1.0, 1e-9);
  }
  // Rotation-minimising: the normal's change is (almost) all along the tangent.
  for (size_t i = 1; i < f.size(); ++i) {
    const Vec3 dn = f[i].normal - f[i - 1].normal;
    EXPECT_LT(std::abs(dn.dot(f[i].binormal)), 2e-4) << i;
  }
}

TEST(BSpline, ClampedInterpolatesEndsAndDerivativesMatchFiniteDifferences) {
  const std::vector<Vec3> ctrl = {Vec3(0, 0, 0), Vec3(1, 2, 0), Vec3(3, 3, 1), Vec3(4, 0, 2), Vec3(6, 1, 0)};
  const BSplineCurve c(ctrl, KnotType::Clamped);
  EXPECT_TRUE(c.evaluate(0.0).isApprox(ctrl.front()));
  EXPECT_TRUE(c.evaluate(1.0).isApprox(ctrl.back()));
  // End tangent of a clamped cubic points along the last control leg.
  EXPECT_GT(c.derivative(1.0).normalized().dot((ctrl[4] - ctrl[3]).normalized()), 1 - 1e-9);
  for (double t : {0.1, 0.33, 0.5, 0.77, 0.9}) {
    const double h = 1e-6;
    const Vec3 fd = (c.evaluate(t + h) - c.evaluate(t - h)) / (2 * h);
    EXPECT_LT((fd - c.derivative(t)).norm(), 1e-5 * fd.norm());
    const Vec3 fd2 = (c.derivative(t + h) - c.derivative(t - h)) / (2 * h);
    EXPECT_LT((fd2 - c.derivative(t, 2)).norm(), 1e-4 * (1 + fd2.norm()));
  }
  // Partition of unity: a curve of identical control points is that point.
  const BSplineCurve flat(std::vector<Vec3>(6, Vec3(1, 2, 3)), KnotType::Open);
  EXPECT_TRUE(flat.evaluate(0.37).isApprox(Vec3(1, 2, 3)));
}

TEST(BSpline, ClosedCurveIsPeriodic) {
  std::vector<Vec3> square = {Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(-1, 0, 0), Vec3(0, 0, -1)};
  const BSplineCurve c(square, KnotType::Closed);
  EXPECT_LT((c.evaluate(0.0) - c.evaluate(1.0)).norm(), 1e-12);
  EXPECT_LT((c.derivative(0.0) - c.derivative(1.0)).norm(), 1e-9);
  EXPECT_LT((c.derivative(0.0, 2) - c.derivative(1.0, 2)).norm(), 1e-9);
  EXPECT_EQ(c.sample(8).size(), 8u);
  EXPECT_TRUE(c.polyline(8).closed);
  EXPECT_THROW(BSplineCurve({Vec3(0, 0, 0), Vec3(1, 0, 0)}, KnotType::Clamped), InputError);
}

TEST(BSpline, SurfaceEvaluatesPlaneAndTessellates) {
  std::vector<Vec3> net;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) net.emplace_back(i, 0.0, j);
  const BSplineSurface s(net, 5, 4);
  EXPECT_TRUE(s.evaluate(0, 0).isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(s.evaluate(1, 1).isApprox(Vec3(4, 0, 3)));
  EXPECT_NEAR(s.evaluate(0.5, 0.5).y(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(s.normal(0.3, 0.6).y()), 1.0, 1e-12);
  const TriangleMesh m = s.tessellate(11, 7);
  EXPECT_EQ(m.vertex_count(), 77);
  EXPECT_EQ(m.triangle_count(), 2 * 10 * 6);
  EXPECT_NEAR(m.area(), 12.0, 1e-9);
  // Mesh winding agrees with the surface normal.
  EXPECT_GT(m.triangle_normal(0).dot(s.normal(0.05, 0.05)), 0.99);
  EXPECT_TRUE(m.uvs.back().isApprox(Vec2(1, 1)));
  // Degrees are 1-7 in both directions, as for curves.
  std::vector<Vec3> big(81, Vec3::Zero());
  EXPECT_THROW(BSplineSurface(big, 9, 9, KnotType::Clamped, KnotType::Clamped, 8, 3), InputError);
  EXPECT_THROW(BSplineSurface(big, 9, 9, KnotType::Clamped, KnotType::Clamped, 3, 0), InputError);
  EXPECT_NO_THROW(BSplineSurface(big, 9, 9, KnotType::Clamped, KnotType::Clamped, 7, 7));
  // A degree-7 curve: the basis sums to one (a curve of one repeated point is that point).
  const BSplineCurve seventh(std::vector<Vec3>(10, Vec3(1, -2, 3)), KnotType::Clamped, 7);
  for (double t : {0.0, 0.21, 0.5, 0.93, 1.0}) EXPECT_LT((seventh.evaluate(t) - Vec3(1, -2, 3)).norm(), 1e-12) << t;
}

TEST(BSpline, SurfaceClosedInOneDirectionIsATube) {
  std::vector<Vec3> net;
  const int nu = 6, nv = 8;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * kPi * j / nv;
      net.emplace_back(std::cos(a), i * 0.5, -std::sin(a));
    }
  const BSplineSurface s(net, nu, nv, KnotType::Clamped, KnotType::Closed);
  const TriangleMesh m = s.tessellate(10, 24);
  EXPECT_EQ(boundary_loops(m).size(), 2u);  // open only at the two ends
  for (const Edge& e : mesh_edges(m)) EXPECT_LE(e.faces.size(), 2u);
}

TEST(Shapes, RevolutionOfAProfileOnTheAxisIsClosed) {
  // A cylinder of radius 1, height 2, with flat caps made by profile points on the axis.
  const TriangleMesh m = surface_of_revolution({Vec2(0, 0), Vec2(1, 0), Vec2(1, 2), Vec2(0, 2)}, {64});
  EXPECT_TRUE(boundary_loops(m).empty());
  for (const Edge& e : mesh_edges(m)) EXPECT_EQ(e.forward_uses + e.backward_uses, 2);
  EXPECT_NEAR(m.volume(), 2.0 * 64 / 2 * std::sin(2 * kPi / 64), 1e-9);  // inscribed 64-gon prism
}

TEST(Shapes, SweepIsAClosedOutwardTube) {
  Polyline line;
  for (int i = 0; i <= 10; ++i) line.points.emplace_back(0, i * 0.1, 0);
  const TriangleMesh t = sweep_tube(line, {0.1}, {.segments = 32});
  EXPECT_TRUE(boundary_loops(t).empty());
  const double polygon_area = 0.5 * 32 * 0.01 * std::sin(2 * kPi / 32);
  EXPECT_NEAR(t.volume(), polygon_area * 1.0, 1e-9);
  // A curved centreline: still closed, still outward.
  Polyline arc;
  for (int i = 0; i <= 40; ++i) arc.points.emplace_back(std::cos(i * 0.05), std::sin(i * 0.05), 0.02 * i);
  std::vector<double> radii(41);
  for (int i = 0; i <= 40; ++i) radii[i] = 0.05 * (1.0 - i / 80.0);
  const TriangleMesh c = sweep_tube(arc, radii);
  EXPECT_TRUE(boundary_loops(c).empty());
  EXPECT_GT(c.volume(), 0.0);
  EXPECT_THROW(sweep_tube(arc, {-1.0}), InputError);
  // A pointed end (radius 0) becomes a pole, still closed.
  const TriangleMesh cone = sweep_tube(line, std::vector<double>{0.1, 0.09, 0.08, 0.07, 0.06, 0.05, 0.04, 0.03, 0.02, 0.01, 0.0});
  EXPECT_TRUE(boundary_loops(cone).empty());
  EXPECT_GT(cone.volume(), 0.0);
}

TEST(Shapes, EllipsoidAndIcosphereVolumes) {
  const TriangleMesh e = ellipsoid(Vec3(1, 2, 3), Vec3(5, 5, 5), 64, 128);
  EXPECT_NEAR(e.volume(), 4.0 / 3.0 * kPi * 6.0, 0.01 * 4.0 / 3.0 * kPi * 6.0);
  EXPECT_TRUE(boundary_loops(e).empty());
  const TriangleMesh s = icosphere(2.0, 4);
  EXPECT_EQ(s.vertex_count(), 2562);
  EXPECT_EQ(s.triangle_count(), 5120);
  EXPECT_NEAR(s.volume(), 4.0 / 3.0 * kPi * 8.0, 0.005 * 4.0 / 3.0 * kPi * 8.0);
  for (const auto& p : s.positions) EXPECT_NEAR(p.norm(), 2.0, 1e-12);
}

TEST(Laplacian, UniformAndCotangentProperties) {
  const TriangleMesh s = icosphere(1.0, 2);
  const SparseMatrix U = uniform_laplacian(s), C = cotangent_laplacian(s);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(s.vertex_count());
  EXPECT_LT((U * ones).norm(), 1e-12);
  EXPECT_LT((C * ones).norm(), 1e-9);
  EXPECT_LT((SparseMatrix(U.transpose()) - U).norm(), 1e-12);
  EXPECT_LT((SparseMatrix(C.transpose()) - C).norm(), 1e-12);
  EXPECT_NEAR(U.coeff(0, 0), 5.0, 1e-12);  // icosahedron vertices keep valence 5
  // Flat grid: the cotangent Laplacian of a linear function vanishes at interior vertices.
  std::vector<Vec3> net;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) net.emplace_back(i * 0.2 + 0.03 * (j % 2), 0.0, j * 0.17);
  TriangleMesh g;
  g.positions = net;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      g.add_triangle(i * 6 + j, (i + 1) * 6 + j, (i + 1) * 6 + j + 1);
      g.add_triangle(i * 6 + j, (i + 1) * 6 + j + 1, i * 6 + j + 1);
    }
  Eigen::VectorXd f(g.vertex_count());
  for (int v = 0; v < g.vertex_count(); ++v) f[v] = 2.0 * g.positions[v].x() - 3.0 * g.positions[v].z() + 1.0;
  const Eigen::VectorXd lf = cotangent_laplacian(g) * f;
  for (int i = 1; i < 5; ++i)
    for (int j = 1; j < 5; ++j) EXPECT_NEAR(lf[i * 6 + j], 0.0, 1e-12);
  // The mass matrix sums to the area.
  EXPECT_NEAR(mass_matrix(g).sum(), g.area(), 1e-12);
}

TEST(Random, Pcg32ReferenceStreamAndDistributions) {
  // First outputs of pcg32 seeded with (42, 54), as in the PCG reference implementation.
  Random r(42, 54);
  const uint32_t expected[] = {0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e};
  for (uint32_t e : expected) EXPECT_EQ(r.next_u32(), e);
  Random a(7), b(7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.uniform(), b.uniform());
  Random u(3);
  double sum = 0, sum2 = 0;
  int counts[6] = {0};
  for (int i = 0; i < 60000; ++i) {
    const double x = u.uniform();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    sum += x;
    const double z = u.normal();
    sum2 += z * z;
    ++counts[u.below(6)];
  }
  EXPECT_NEAR(sum / 60000, 0.5, 0.01);
  EXPECT_NEAR(sum2 / 60000, 1.0, 0.03);
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
  const Random base(9);
  Random f1 = base.fork(1), f1b = base.fork(1), f2 = base.fork(2);
  const uint32_t x = f1.next_u32();
  EXPECT_EQ(x, f1b.next_u32());
  EXPECT_NE(x, f2.next_u32());
}

TEST(Base64, RoundTripAndErrors) {
  for (size_t n = 0; n < 20; ++n) {
    std::vector<uint8_t> b(n);
    for (size_t i = 0; i < n; ++i) b[i] = static_cast<uint8_t>(i * 37 + 11);
    EXPECT_EQ(base64_decode(base64_encode(b)), b);
  }
  EXPECT_EQ(base64_encode({'M', 'a', 'n'}), "TWFu");
  EXPECT_EQ(base64_encode({'M'}), "TQ==");
  EXPECT_THROW(base64_decode("abc"), FormatError);
  EXPECT_THROW(base64_decode("ab!d"), FormatError);
  EXPECT_THROW(base64_decode("a=bc"), FormatError);
}

TEST(Image, MeanColorIsWeightedByAlphaInEitherSpace) {
  core::Image img(2, 1);
  img.set(0, 0, core::Vec4(1.0, 0.0, 0.0, 1.0));
  img.set(1, 0, core::Vec4(0.0, 0.0, 1.0, 0.0));  // transparent: not counted
  EXPECT_NEAR(core::mean_color(img)[0], 1.0, 1e-12);
  EXPECT_NEAR(core::mean_color(img)[2], 0.0, 1e-12);
  core::Image grey(4, 4, core::Vec4(0.5, 0.5, 0.5, 1.0));
  EXPECT_NEAR(core::mean_color(grey)[1], 128.0 / 255.0, 1e-12);
  EXPECT_NEAR(core::mean_color(grey, true)[1], core::srgb_to_linear(128.0 / 255.0), 1e-12);  // about 0.216
  EXPECT_EQ(core::mean_color(core::Image(3, 3)), core::Vec3::Ones());  // nothing opaque
}

TEST(Image, PngRoundTripAndSampling) {
  Image img(4, 3, Vec4(0, 0, 0, 1));
  img.set(1, 2, Vec4(1, 0.5, 0.25, 1));
  const Image back = decode_image(encode_png(img));
  EXPECT_TRUE(back == img);
  EXPECT_THROW(decode_image({1, 2, 3, 4, 5}), FormatError);
  Image flat(8, 8, Vec4(0.2, 0.4, 0.6, 1.0));
  const Vec4 c = flat.sample(0.37, 0.81);
  EXPECT_NEAR(c[1], std::round(0.4 * 255) / 255, 1e-12);
  // linear_to_srgb comes from a table: within 2e-4 of the exact curve everywhere.
  for (int i = 0; i <= 1000; ++i) {
    const double x = i / 1000.0;
    const double exact = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    EXPECT_NEAR(linear_to_srgb(x), exact, 2e-4) << x;
  }
  EXPECT_NEAR(srgb_to_linear(linear_to_srgb(0.3)), 0.3, 1e-6);
  // set_linear's byte table: the exactly rounded byte, or one off only right at a half.
  Image px(1, 1);
  int off = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double x = i / 20000.0;
    const double exact = 255.0 * (x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
    px.set_linear(0, 0, Vec3(x, x, x));
    const int got = px.pixel(0, 0)[0];
    ASSERT_LE(std::abs(got - exact), 0.6) << x;
    off += got != static_cast<int>(exact + 0.5);
    EXPECT_EQ(px.pixel(0, 0)[3], 255);
  }
  EXPECT_LT(off, 400);  // within 0.1 of a half: a few percent of the values at most
  px.set_linear(0, 0, Vec3(std::nan(""), -1.0, 2.0));
  EXPECT_EQ(px.pixel(0, 0)[0], 0);
  EXPECT_EQ(px.pixel(0, 0)[1], 0);
  EXPECT_EQ(px.pixel(0, 0)[2], 255);
}

TEST(FileIo, AtomicWriteLeavesNoTemporaryAndFailsCleanly) {
  test::ScratchDir dir;
  const std::string path = dir.file("a.bin");
  write_file_atomic(path, std::string_view("hello"));
  EXPECT_EQ(read_text_file(path), "hello");
  write_file_atomic(path, std::string_view("world!"));
  EXPECT_EQ(read_text_file(path), "world!");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  EXPECT_THROW(write_file_atomic(dir.file("missing/x.bin"), std::string_view("x")), IoError);
  EXPECT_THROW(read_file(dir.file("nope")), IoError);
  EXPECT_THROW(read_file(dir.path().string()), IoError);
  EXPECT_THROW(read_file(path, 3), InputError);
  EXPECT_EQ(file_extension("a/b.GLB"), "glb");
  EXPECT_EQ(file_extension("noext"), "");
}

TEST(PlanarMesh, RefinedTriangulationKeepsItsBoundsWithAndWithoutTheLattice) {
  // An L-shaped polygon with a constraint across it; the mesher must keep edges under
  // max_edge, angles above CGAL's bound (B = 0.125: about 20.7 degrees, where the input has
  // no sharper corner), the exact area, and the constraint as edges.
  const std::vector<Vec2> outline = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const std::vector<std::vector<Vec2>> constraints = {{{0.2, 0.5}, {1.8, 0.5}}};
  for (bool lattice : {false, true}) {
    PlanarMeshOptions o;
    o.max_edge = 0.1;
    o.seed_lattice = lattice;
    const PlanarMesh m = mesh_polygon(outline, constraints, o);
    double area = 0, longest = 0, smallest = 180;
    std::set<std::pair<int, int>> edges;
    for (const Triangle& t : m.triangles) {
      const Vec2 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
      area += 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
      for (int k = 0; k < 3; ++k) {
        const Vec2 p = m.points[t[k]], q = m.points[t[(k + 1) % 3]], r = m.points[t[(k + 2) % 3]];
        longest = std::max(longest, (q - p).norm());
        smallest = std::min(smallest, rad_to_deg(std::acos(std::clamp((q - p).normalized().dot((r - p).normalized()), -1.0, 1.0))));
        edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
      }
    }
    EXPECT_NEAR(area, 3.0, 1e-9) << lattice;  // counter-clockwise and covering the polygon
    EXPECT_LE(longest, 0.1 * (1 + 1e-9)) << lattice;
    EXPECT_GT(smallest, 20.0) << lattice;
    EXPECT_GT(m.triangles.size(), 600u) << lattice;  // 3 / (0.43 * 0.01) = 700 at the bound
    EXPECT_LT(m.triangles.size(), 2000u) << lattice;
    // The constraint is a chain of edges: points on y = 0.5 between x = 0.2 and 1.8.
    std::vector<std::pair<double, int>> on;
    for (size_t i = 0; i < m.points.size(); ++i)
      if (std::abs(m.points[i].y() - 0.5) < 1e-12 && m.points[i].x() > 0.2 - 1e-12 && m.points[i].x() < 1.8 + 1e-12)
        on.emplace_back(m.points[i].x(), static_cast<int>(i));
    std::sort(on.begin(), on.end());
    ASSERT_GE(on.size(), 17u) << lattice;
    for (size_t i = 1; i < on.size(); ++i) EXPECT_TRUE(edges.count(std::minmax(on[i - 1].second, on[i].second))) << lattice;
  }
  EXPECT_THROW(mesh_polygon({{0, 0}, {1, 0}}, {}), InputError);
  EXPECT_THROW(mesh_polygon({{0, 0}, {1, 0}, {0, std::nan("")}}, {}), InputError);
  // An outline that crosses itself is refused (CGAL's mesher would crash on it).
  EXPECT_THROW(mesh_polygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, {}), InputError);
}

TEST(PlanarMesh, SimplePolygons) {
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}}));
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}));                 // either orientation
  EXPECT_TRUE(is_simple_polygon({{0, 0}, {2, 0}, {2, 2}, {1, 0.5}, {0, 2}}));       // not convex
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}));                // a bow tie
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}}));        // a vertex on an edge
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {2, 0}, {1, 0}, {1, 1}}));                // folding back
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {1, 0}, {1, 1}, {0, 0}, {-1, 1}, {-1, 0}}));  // a repeated point
  EXPECT_FALSE(is_simple_polygon({{0, 0}, {1, 0}}));
  // A star of 200 points: simple; the same with two points swapped: not.
  std::vector<Vec2> star;
  for (int k = 0; k < 200; ++k) {
    const double a = 2 * M_PI * k / 200, r = k % 2 ? 1.0 : 0.5;
    star.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  EXPECT_TRUE(is_simple_polygon(star));
  std::swap(star[10], star[60]);
  EXPECT_FALSE(is_simple_polygon(star));
}

TEST(SelfIntersection, SplitSearchFindsWhatTheChosenSearchFinds) {
  // Two spheres of 20,480 triangles each, overlapping: the search over all triangles splits
  // them into halves searched in parallel plus the boxes reaching across each split; asking
  // for the pairs of every triangle goes the other way (chosen against all) and must agree.
  TriangleMesh m = icosphere(1.0, 5);
  const int first = m.triangle_count();
  m.append(icosphere(1.0, 5, Vec3(1.2, 0.3, 0.1)));
  const auto pairs = self_intersecting_pairs(m);
  std::vector<int> every(static_cast<size_t>(m.triangle_count()));
  for (int t = 0; t < m.triangle_count(); ++t) every[static_cast<size_t>(t)] = t;
  EXPECT_EQ(pairs, self_intersecting_pairs_of(m, every));
  // The centres are 1.24 apart: the spheres cross along one circle of radius
  // sqrt(1 - 0.62^2) = 0.78, hundreds of pairs, each of a triangle of either sphere.
  EXPECT_GT(pairs.size(), 300u);
  for (const auto& [a, b] : pairs) {
    EXPECT_LT(a, first);
    EXPECT_GE(b, first);
  }
  EXPECT_EQ(self_intersecting_pairs(m, 10).size(), 10u);
  // One sphere alone crosses nothing; nor does the triangle of the second farthest from the
  // first (out-of-range indices are ignored); one triangle of a pair finds that pair.
  EXPECT_TRUE(self_intersecting_pairs(icosphere(1.0, 5)).empty());
  int far = first;
  for (int t = first; t < m.triangle_count(); ++t)
    if (m.positions[static_cast<size_t>(m.triangles[static_cast<size_t>(t)][0])].x() >
        m.positions[static_cast<size_t>(m.triangles[static_cast<size_t>(far)][0])].x())
      far = t;
  EXPECT_TRUE(self_intersecting_pairs_of(m, {far, -4, 1 << 30}).empty());
  const auto of_one = self_intersecting_pairs_of(m, {pairs[0].first});
  EXPECT_NE(std::find(of_one.begin(), of_one.end(), pairs[0]), of_one.end());
}
