// Level sets: mesh -> distance field -> mesh round trips within a voxel, unions, sheets.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "core/error.h"
#include "core/shapes.h"
#include "volume/level_set.h"

using namespace anthesis;
using core::Vec3;

TEST(LevelSet, SphereRoundTripIsWithinAVoxel) {
  const double r = 1.0, voxel = 0.05;
  const core::TriangleMesh sphere = core::icosphere(r, 5);
  const volume::LevelSet field = volume::LevelSet::signed_distance(sphere, {.voxel = voxel});
  EXPECT_DOUBLE_EQ(field.voxel(), voxel);
  core::TriangleMesh back = field.surface(0.0);
  ASSERT_GT(back.triangle_count(), 1000);
  double worst = 0.0;
  for (const Vec3& p : back.positions) worst = std::max(worst, std::abs(p.norm() - r));
  EXPECT_LT(worst, voxel) << "round trip off by " << worst;
  if (back.volume() < 0) back.flip_orientation();
  EXPECT_NEAR(back.volume(), 4.0 / 3.0 * core::kPi, 0.02);
  // A surface further out, at a distance of 0.1: a sphere of radius 1.1.
  worst = 0.0;
  for (const Vec3& p : field.surface(0.1).positions) worst = std::max(worst, std::abs(p.norm() - 1.1));
  EXPECT_LT(worst, voxel);
  // The band holds signed distances: negative inside, about -d at depth d.
  std::atomic<int> inside{0}, wrong{0};
  field.for_each_in_band([&](int i, int j, int k, float d) {
    const double true_d = Vec3(i, j, k).norm() * voxel - r;
    if (std::abs(true_d) < 2 * voxel && std::abs(d - true_d) > 0.5 * voxel) ++wrong;
    if (d < 0) ++inside;
  });
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_GT(inside.load(), 0);
}

TEST(LevelSet, UnionOfTwoSpheresHasTheUnionsVolume) {
  const double voxel = 0.04;
  volume::LevelSet a = volume::LevelSet::signed_distance(core::icosphere(1.0, 5), {.voxel = voxel});
  a.unite(volume::LevelSet::signed_distance(core::icosphere(1.0, 5, Vec3(1.0, 0, 0)), {.voxel = voxel}));
  core::TriangleMesh u = a.surface(0.0);
  if (u.volume() < 0) u.flip_orientation();
  // Two unit spheres one radius apart: 2 x 4/3 pi - the lens, 5/12 pi.
  const double expected = 8.0 / 3.0 * core::kPi - 5.0 / 12.0 * core::kPi;
  EXPECT_NEAR(u.volume(), expected, 0.01 * expected);
  EXPECT_NEAR(u.bounds().min.x(), -1.0, voxel);
  EXPECT_NEAR(u.bounds().max.x(), 2.0, voxel);
}

TEST(LevelSet, ASheetThickensToASlab) {
  // A flat 2 x 2 square (two triangles) at distance 0.1: a slab 0.2 thick with rounded rims.
  core::TriangleMesh sheet;
  sheet.add_vertex(Vec3(-1, -1, 0));
  sheet.add_vertex(Vec3(1, -1, 0));
  sheet.add_vertex(Vec3(1, 1, 0));
  sheet.add_vertex(Vec3(-1, 1, 0));
  sheet.add_triangle(0, 1, 2);
  sheet.add_triangle(0, 2, 3);
  const double h = 0.1, voxel = 0.02;
  const volume::LevelSet field = volume::LevelSet::unsigned_distance(sheet, {.voxel = voxel, .half_band = h / voxel + 2});
  core::TriangleMesh slab = field.surface(h);
  if (slab.volume() < 0) slab.flip_orientation();
  // Steiner: area x 2h + perimeter x pi h^2 / 2 + 4/3 pi h^3.
  const double expected = 4.0 * 2 * h + 8.0 * core::kPi * h * h / 2 + 4.0 / 3.0 * core::kPi * h * h * h;
  EXPECT_NEAR(slab.volume(), expected, 0.03 * expected);
  EXPECT_NEAR(slab.bounds().max.z(), h, voxel);
  EXPECT_NEAR(slab.bounds().min.z(), -h, voxel);
  // Every voxel of a box through the sheet reads its distance to the plane (inside the band).
  std::atomic<int> wrong{0};
  field.for_each_in_box({-5, -5, -5}, {5, 5, 5}, [&](int64_t, int64_t, int64_t k, float d) {
    if (std::abs(d - std::abs(k * voxel)) > 1e-4) ++wrong;
  });
  EXPECT_EQ(wrong.load(), 0);
}

TEST(LevelSet, OriginShiftsTheGridAndBadInputIsRefused) {
  const core::TriangleMesh sphere = core::icosphere(1.0, 4, Vec3(10, 0, 0));
  const volume::LevelSet field = volume::LevelSet::signed_distance(sphere, {.voxel = 0.1, .origin = Vec3(9, 0, 0)});
  // Voxel (10, 0, 0) is at x = 9 + 10 x 0.1 = 10, the centre: inside (past the band, the
  // negative background).
  float centre = 0;
  field.for_each_in_box({10, 0, 0}, {10, 0, 0}, [&](int64_t, int64_t, int64_t, float d) { centre = d; });
  EXPECT_LT(centre, 0.0f);
  EXPECT_THROW(volume::LevelSet::signed_distance(sphere, {.voxel = 0.0}), InputError);
  EXPECT_THROW(volume::LevelSet::signed_distance(sphere, {.voxel = std::nan("")}), InputError);
  EXPECT_THROW(volume::LevelSet::signed_distance(sphere, {.voxel = 1e-4, .max_voxels_across = 4000}), InputError);
  EXPECT_THROW(volume::LevelSet::unsigned_distance(sphere, {.voxel = 0.1, .half_band = 0.0}), InputError);
}
