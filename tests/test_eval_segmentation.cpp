// Voxel segmentations scored against truth labels: topology of voxel sets from their cubical
// complex, and per-organ Dice, merges and topology.
#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/segmentation.h"

using namespace anthesis;
using volume::Volume;

namespace {

Volume<uint16_t> blank(int64_t n) {
  Volume<uint16_t> v;
  v.grid.dims = {n, n, n};
  v.data.assign(static_cast<size_t>(n * n * n), 0);
  return v;
}

void fill_box(Volume<uint16_t>& v, std::array<int64_t, 3> lo, std::array<int64_t, 3> hi, uint16_t value) {
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i) v.at(i, j, k) = value;
}

}  // namespace

// Betti numbers of shapes whose topology is known: a ball, a ring, a hollow box, two blobs, and
// a diagonal pair that 26-connectivity joins.
TEST(VoxelTopology, BallRingShellAndBlobsHaveTheirBettiNumbers) {
  Volume<uint16_t> v = blank(16);
  fill_box(v, {2, 2, 2}, {6, 6, 6}, 1);
  eval::VoxelTopology t = eval::voxel_topology(v, 1);
  EXPECT_EQ(t.voxels, 125);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.tunnels, 0);
  EXPECT_EQ(t.cavities, 0);
  EXPECT_EQ(t.euler, 1);
  EXPECT_TRUE(t.ball_like());

  // A square ring (a box with its middle column removed): one tunnel.
  Volume<uint16_t> ring = blank(12);
  fill_box(ring, {2, 2, 2}, {8, 8, 4}, 1);
  fill_box(ring, {4, 4, 2}, {6, 6, 4}, 0);
  t = eval::voxel_topology(ring, 1);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.tunnels, 1);
  EXPECT_EQ(t.cavities, 0);
  EXPECT_EQ(t.euler, 0);
  EXPECT_FALSE(t.ball_like());

  // A closed shell: one cavity, Euler characteristic 2.
  Volume<uint16_t> shell = blank(12);
  fill_box(shell, {1, 1, 1}, {9, 9, 9}, 1);
  fill_box(shell, {3, 3, 3}, {7, 7, 7}, 0);
  t = eval::voxel_topology(shell, 1);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.cavities, 1);
  EXPECT_EQ(t.tunnels, 0);
  EXPECT_EQ(t.euler, 2);

  // Two blobs apart; then two voxels touching at a corner only, one 26-connected component.
  Volume<uint16_t> two = blank(12);
  fill_box(two, {1, 1, 1}, {3, 3, 3}, 1);
  fill_box(two, {7, 7, 7}, {9, 9, 9}, 1);
  t = eval::voxel_topology(two, 1);
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.euler, 2);
  Volume<uint16_t> corner = blank(6);
  corner.at(1, 1, 1) = 1;
  corner.at(2, 2, 2) = 1;
  t = eval::voxel_topology(corner, 1);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.tunnels, 0);
  EXPECT_EQ(t.euler, 1);
  // A box restricts what is counted; another value is not counted.
  t = eval::voxel_topology(two, 1, {0, 0, 0}, {5, 5, 5});
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(eval::voxel_topology(two, 2).voxels, 0);
}

// Two touching slabs (truth 1 and 2) and a third apart: a segmentation that gives each its own
// label scores Dice 1 with nothing merged; one that joins the touching pair counts both merged;
// one that closes a slab into a ring counts its topology wrong; one that misses a slab, not found.
TEST(SegmentationScore, CountsMergedOrgansAndWrongTopology) {
  Volume<uint16_t> truth = blank(20);
  fill_box(truth, {2, 2, 2}, {16, 16, 3}, 1);
  fill_box(truth, {2, 2, 4}, {16, 16, 5}, 2);
  fill_box(truth, {2, 2, 12}, {16, 16, 13}, 3);
  const std::vector<eval::ScoredOrgan> organs{{1, "petal.0"}, {2, "petal.1"}, {3, "petal.2"}};

  eval::SegmentationScore s = eval::score_segmentation(truth, truth, organs);
  EXPECT_EQ(s.found, 3);
  EXPECT_EQ(s.merged, 0);
  EXPECT_EQ(s.topology_wrong, 0);
  EXPECT_EQ(s.separated, 3);
  EXPECT_DOUBLE_EQ(s.mean_dice, 1.0);

  Volume<uint16_t> joined = truth;
  for (uint16_t& v : joined.data)
    if (v == 2) v = 1;
  s = eval::score_segmentation(truth, joined, organs);
  EXPECT_EQ(s.merged, 2);
  EXPECT_EQ(s.organs[0].merged_with, std::vector<std::string>{"petal.1"});
  EXPECT_EQ(s.organs[1].segment, 1);
  EXPECT_NEAR(s.organs[0].dice, 2.0 * 450 / (450 + 900), 1e-9);
  EXPECT_EQ(s.separated, 1);

  Volume<uint16_t> holed = truth;
  fill_box(holed, {8, 8, 12}, {10, 10, 13}, 0);
  s = eval::score_segmentation(truth, holed, organs);
  EXPECT_EQ(s.organs[2].topology.tunnels, 1);
  EXPECT_EQ(s.topology_wrong, 1);
  EXPECT_EQ(s.merged, 0);

  Volume<uint16_t> missing = truth;
  for (uint16_t& v : missing.data)
    if (v == 3) v = 0;
  s = eval::score_segmentation(truth, missing, organs);
  EXPECT_EQ(s.found, 2);
  EXPECT_FALSE(s.organs[2].found);
  EXPECT_EQ(s.topology_wrong, 1);
  EXPECT_NE(s.to_markdown("missing").find("| petal.2 | 0 |"), std::string::npos);

  // An organ the truth holds no voxel of (outside the scan) is listed, not scored.
  std::vector<eval::ScoredOrgan> with_absent = organs;
  with_absent.push_back({9, "leaf.0"});
  s = eval::score_segmentation(truth, truth, with_absent);
  EXPECT_EQ(s.organs.size(), 3u);
  EXPECT_EQ(s.absent, std::vector<std::string>{"leaf.0"});
  EXPECT_EQ(s.topology_wrong, 0);

  Volume<uint16_t> other = blank(10);
  EXPECT_THROW(eval::score_segmentation(truth, other, organs), InputError);
}
