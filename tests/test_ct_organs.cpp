// The CT pipeline's organ primitives (paper 000, Sec. 4.1-4.2): shafts with ray radii, the stem
// and receptacle, heads by seeded region growing, d^r, and the whole session on a simulated CT.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/polyline.h"
#include "ct/baseline.h"
#include "ct/head.h"
#include "ct/organ_mask.h"
#include "ct/reconstruct.h"
#include "ct/shaft.h"
#include "ct/sheet.h"
#include "eval/distance.h"
#include "eval/segmentation.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/ct.h"

using namespace anthesis;
using namespace anthesis::ct;
using volume::Grid;
using volume::Volume;

namespace {

/// A volume of `n`^3 voxels at 0.2 mm: `inside` at 200 on 20.
Volume<uint8_t> draw(int64_t n, const std::function<bool(const Vec3&)>& inside) {
  Volume<uint8_t> v;
  v.grid.dims = {n, n, n};
  v.grid.spacing = Vec3::Constant(0.2);
  v.data.assign(static_cast<size_t>(n * n * n), 20);
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i)
        if (inside(Vec3(double(i), double(j), double(k)))) v.at(i, j, k) = 200;
  return v;
}

PreprocessOptions quick() {
  PreprocessOptions o;
  o.threshold = 100;
  return o;
}

double to_polyline(const Vec3& p, const std::vector<Vec3>& line) { return core::distance_to_polyline(p, line); }

/// The part of `v` within `margin` voxels of the index box.
Volume<uint16_t> crop(const Volume<uint16_t>& v, const core::Bounds& box, double margin) {
  std::array<int64_t, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(box.min[a] - margin)), 0, v.grid.dims[a] - 1);
    hi[a] = std::clamp<int64_t>(static_cast<int64_t>(std::ceil(box.max[a] + margin)), 0, v.grid.dims[a] - 1);
  }
  Volume<uint16_t> out;
  out.grid = v.grid;
  out.grid.dims = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  out.grid.origin = v.grid.point_of(Vec3(double(lo[0]), double(lo[1]), double(lo[2])));
  out.data.resize(static_cast<size_t>(out.grid.voxel_count()));
  size_t n = 0;
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i) out.data[n++] = v.at(i, j, k);
  return out;
}

/// A receptacle frame whose axis b1 is +y, with d^r the height y: beams sorted from y's low end.
SheetFrame upright_frame(const Vec3& top) {
  SheetFrame frame;
  frame.top = top;
  frame.b1 = Vec3::UnitY(), frame.b2 = Vec3::UnitX(), frame.b3 = Vec3::UnitY().cross(Vec3::UnitX());
  frame.receptacle_distance = [](const Vec3& p) { return p.y(); };
  return frame;
}

}  // namespace

// A bent tube of radius 4 voxels: the axis follows the tube's centre, the ray radius its width.
TEST(CtShaft, ABentTubeIsFittedOnItsAxisWithItsRadius) {
  const int64_t n = 48;
  auto centre = [](double y) { return Vec3(24.0 + 6.0 * std::sin(y / 14.0), y, 24.0); };
  auto on_axis = [&](const Vec3& p) {
    if (std::abs(p.z() - 24.0) > 5.0 || std::abs(p.x() - 24.0) > 11.0) return 1e30;  // far from the tube
    double best = 1e30;
    for (double y = std::max(4.0, p.y() - 6); y <= std::min(44.0, p.y() + 6); y += 0.1) best = std::min(best, (p - centre(y)).norm());
    return best;
  };
  const Volume<uint8_t> v = draw(n, [&](const Vec3& p) { return p.y() >= 4 && p.y() <= 44 && on_axis(p) <= 4.0; });
  const Preprocessed pre = preprocess(v, quick());
  const Metric m(pre, MetricKind::Shaft);
  const Shaft s = fit_shaft(m, {centre(6), centre(24), centre(42)});
  ASSERT_GT(s.axis.size(), 30u);
  double worst = 0;
  for (const Vec3& p : s.axis) worst = std::max(worst, on_axis(p));
  EXPECT_LT(worst, 1.0) << "the axis stays within a voxel of the tube's centre";
  EXPECT_NEAR(s.mean_radius(), 4.0, 0.6) << "the mean ray length is the tube's radius";
  // The tube mesh is closed and about the tube's volume (pi r^2 l).
  const core::TriangleMesh t = shaft_mesh(s);
  EXPECT_NEAR(t.volume(), core::kPi * 16.0 * s.length(), 0.2 * core::kPi * 16.0 * s.length());
  EXPECT_THROW(fit_shaft(m, {centre(6)}), InputError);
  // A tube cut through by a two-voxel gap: bridged where it is narrowest, or refused by name
  // when bridging is off (the paper's V_f-only search).
  const Volume<uint8_t> cut = draw(n, [&](const Vec3& p) { return p.y() >= 4 && p.y() <= 44 && std::abs(p.y() - 24) > 1.0 && on_axis(p) <= 4.0; });
  const Preprocessed cut_pre = preprocess(cut, quick());
  const Metric cut_m(cut_pre, MetricKind::Shaft);
  const Shaft bridged = fit_shaft(cut_m, {centre(6), centre(42)});
  double across = 1e30;
  for (const Vec3& p : bridged.axis) across = std::min(across, std::abs(p.y() - 24) < 1 ? on_axis(p) : across);
  EXPECT_LT(across, 1.5) << "the bridge crosses near the tube's centre";
  ShaftOptions strict;
  strict.curve.gap_cost = 0;
  EXPECT_THROW(fit_shaft(cut_m, {centre(6), centre(42)}, strict), InputError);
  EXPECT_THROW(fit_shaft(m, {centre(6), Vec3(2, 2, 2)}), InputError) << "a control point off the foreground";
}

// The stem and receptacle: split at the slider's ratio, the receptacle capped by a dome whose
// pole is the axis' top.
TEST(CtShaft, TheStemSplitsAtItsRatioAndTheReceptacleEndsInADome) {
  const int64_t n = 48;
  const Volume<uint8_t> v = draw(n, [](const Vec3& p) {
    const double r = std::hypot(p.x() - 24, p.z() - 24);
    return p.y() >= 4 && ((p.y() <= 30 && r <= 3) || (p.y() > 30 && p.y() <= 40 && r <= 7));
  });
  const Preprocessed pre = preprocess(v, quick());
  const Metric m(pre, MetricKind::Shaft);
  // Unsorted clicks: they are sorted by height.
  const StemModel st = fit_stem(m, {Vec3(24, 39, 24), Vec3(24, 6, 24), Vec3(24, 20, 24)}, Vec3::UnitY(), {.split = 0.7});
  ASSERT_FALSE(st.stem.triangles.empty());
  ASSERT_FALSE(st.receptacle.triangles.empty());
  EXPECT_NEAR(st.shaft.axis[st.split_index].y(), 6 + 0.7 * 33, 1.5);
  EXPECT_NEAR(st.top.y(), 39.0, 0.5) << "the dome's pole is the top control point";
  EXPECT_GT(st.axis_direction.y(), 0.95);
  EXPECT_GT(st.receptacle.volume(), 0.0);
  EXPECT_GT(st.stem.volume(), 0.0);
  // The receptacle is wider than the stem, as drawn.
  const core::Bounds rb = st.receptacle.bounds(), sb = st.stem.bounds();
  EXPECT_GT(rb.extent().x(), 2.0 * sb.extent().x() * 0.9);
  EXPECT_THROW(fit_stem(m, {Vec3(24, 6, 24), Vec3(24, 39, 24)}, Vec3::UnitY(), {.split = 1.0}), InputError);
}

// Region growing stops at the intensity step, leaves what another organ holds, and the surface
// about the region is closed with about its volume.
TEST(CtHead, RegionGrowingFindsTheBlobAndItsSurface) {
  const int64_t n = 40;
  Volume<uint8_t> v = draw(n, [](const Vec3& p) { return (p - Vec3(20, 20, 20)).norm() <= 6.0 || (p.y() < 20 && std::hypot(p.x() - 20, p.z() - 20) <= 2.0); });
  // The stalk is dimmer than the head.
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < 13; ++j)
      for (int64_t i = 0; i < n; ++i)
        if (v.at(i, j, k) == 200) v.at(i, j, k) = 120;
  const Preprocessed pre = preprocess(v, quick());
  const Head h = grow_head(pre, {Vec3(20, 20, 20)}, nullptr, {.threshold = 30});
  const double ball = 4.0 / 3.0 * core::kPi * 216.0;
  EXPECT_NEAR(static_cast<double>(h.voxels.size()), ball + 40, 0.25 * ball) << "the ball (and the bright stalk within it)";
  EXPECT_FALSE(h.capped);
  EXPECT_NEAR(h.mean_intensity, 200, 25);
  EXPECT_NEAR(h.mesh.volume(), static_cast<double>(h.voxels.size()), 0.2 * static_cast<double>(h.voxels.size()));
  // With the ball's upper half taken by another organ, it grows into the lower half only.
  OrganMask mask(pre.grid.voxel_count());
  std::vector<int64_t> upper;
  for (const int64_t x : h.voxels)
    if (pre.centre(x).y() > 20) upper.push_back(x);
  mask.add(upper, 1);
  const Head lower = grow_head(pre, {Vec3(20, 18, 20)}, &mask, {.threshold = 30});
  for (const int64_t x : lower.voxels) EXPECT_LE(pre.centre(x).y(), 20.0);
  EXPECT_THROW(grow_head(pre, {Vec3(20, 24, 20)}, &mask, {}), InputError) << "a seed 4 voxels into a taken part";
  EXPECT_THROW(grow_head(pre, {Vec3(2, 2, 2)}, nullptr, {}), InputError) << "a seed in the air";
  // d^r from the ball's centre runs along the stalk.
  const std::vector<float> dr = distance_within_foreground(pre, {20 + n * (20 + n * 20)});
  EXPECT_NEAR(dr[static_cast<size_t>(20 + n * (8 + n * 20))], 12.0, 0.01);
  EXPECT_TRUE(std::isinf(dr[0]));
}

// A curved petal (a cylindrical shell, 3 voxels thick, brighter at its mid-surface): three
// beams and two sheet-top points give one disk-like sheet on the mid-surface, its thickness the
// shell's, closed after inflation.
TEST(CtSheet, ACurvedPetalIsOneSheetOnItsMidSurface) {
  const int64_t n = 64;
  const Vec3 axis(32, 0, 32);
  const double radius = 22, span = 1.0;  // radians each side of +x
  auto polar = [&](const Vec3& p) { return std::atan2(p.z() - axis.z(), p.x() - axis.x()); };
  auto off_mid = [&](const Vec3& p) { return std::hypot(p.x() - axis.x(), p.z() - axis.z()) - radius; };
  Volume<uint8_t> v = draw(n, [&](const Vec3& p) { return p.y() >= 6 && p.y() <= 54 && std::abs(polar(p)) <= span && std::abs(off_mid(p)) <= 1.5; });
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i)
        if (v.at(i, j, k) == 200 && std::abs(off_mid(Vec3(double(i), double(j), double(k)))) > 0.8) v.at(i, j, k) = 150;  // faces dimmer
  const Preprocessed pre = preprocess(v, quick());
  const Metric beam(pre, MetricKind::Beam), bound(pre, MetricKind::Bound);
  auto on = [&](double a, double y) { return Vec3(axis.x() + radius * std::cos(a), y, axis.z() + radius * std::sin(a)); };
  std::vector<BeamInput> beams;
  for (const double y : {14.0, 26.0, 38.0}) {
    BeamInput b;
    for (int k = 0; k < 6; ++k) b.points.push_back(on(-0.9 + 1.8 * k / 5.0, y));
    b.section = plane_section(Vec3(0, y, 0), Vec3::UnitY());
    beams.push_back(b);
  }
  const SheetFrame frame = upright_frame(axis);
  const SheetFit f = fit_sheet(beam, bound, beam, beams, {on(0.85, 51), on(-0.85, 51)}, frame, nullptr);
  ASSERT_EQ(f.beams.size(), 3u);
  EXPECT_LT(f.beams[0][0].y(), f.beams[2][0].y()) << "sorted from the base";
  // One disk: a single boundary loop, Euler characteristic 1.
  const core::TriangleMesh& s = f.surface;
  ASSERT_GT(s.positions.size(), 200u);
  std::map<std::pair<int, int>, int> edges;
  for (const core::Triangle& t : s.triangles)
    for (int k = 0; k < 3; ++k) ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  EXPECT_EQ(static_cast<int>(s.positions.size()) - static_cast<int>(edges.size()) + static_cast<int>(s.triangles.size()), 1);
  for (const auto& [e, c] : edges) EXPECT_LE(c, 2);
  // On the mid-surface, within the petal.
  double mean = 0, worst = 0;
  for (const Vec3& p : s.positions) {
    const double d = std::abs(off_mid(p));
    mean += d, worst = std::max(worst, d);
  }
  mean /= static_cast<double>(s.positions.size());
  EXPECT_LT(mean, 0.5) << "voxels from the mid-surface, on average";
  EXPECT_LT(worst, 2.0);
  EXPECT_GT(f.iterations, 0);
  // As thick as the shell (3 voxels, within a voxel), and closed.
  double thick = 0;
  for (size_t i = 0; i < f.front.size(); ++i) thick += f.front[i] + f.back[i];
  EXPECT_NEAR(thick / static_cast<double>(f.front.size()), 3.0, 1.0);
  std::map<std::pair<int, int>, int> directed;
  for (const core::Triangle& t : f.solid.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, c] : directed) EXPECT_EQ(directed.count({e.second, e.first}), 1u) << "closed, consistently turned";
  EXPECT_GT(f.solid.volume(), 0.0);
  EXPECT_EQ(f.solid.uvs.size(), f.solid.positions.size());
  EXPECT_THROW(fit_sheet(beam, bound, beam, {}, {}, frame, nullptr), InputError);
}

// Fig. 9: a petal with a sharp tip well above its top beam. Without a sheet-top point the
// boundary closes from the top beam's ends and the sheet stops short of the tip; one point
// clicked at the tip carries the boundary, and the sheet, up to it.
TEST(CtSheet, ASheetTopPointFixesASharpTip) {
  const int64_t n = 64;
  const Vec3 axis(32, 0, 32);
  const double radius = 22, span = 1.0;
  auto polar = [&](const Vec3& p) { return std::atan2(p.z() - axis.z(), p.x() - axis.x()); };
  auto off_mid = [&](const Vec3& p) { return std::hypot(p.x() - axis.x(), p.z() - axis.z()) - radius; };
  // The rim rises from y = 32 at the sides to the tip at y = 56.
  Volume<uint8_t> v = draw(n, [&](const Vec3& p) {
    return p.y() >= 6 && p.y() <= 56 - 24 * std::abs(polar(p)) / span && std::abs(polar(p)) <= span && std::abs(off_mid(p)) <= 1.5;
  });
  const Preprocessed pre = preprocess(v, quick());
  const Metric beam(pre, MetricKind::Beam), bound(pre, MetricKind::Bound);
  auto on = [&](double a, double y) { return Vec3(axis.x() + radius * std::cos(a), y, axis.z() + radius * std::sin(a)); };
  std::vector<BeamInput> beams;
  for (const double y : {12.0, 20.0, 28.0}) {
    BeamInput b;
    for (int k = 0; k < 3; ++k) b.points.push_back(on(-0.85 + 0.85 * k, y));
    b.section = plane_section(Vec3(0, y, 0), Vec3::UnitY());
    beams.push_back(b);
  }
  const SheetFrame frame = upright_frame(axis);
  const Vec3 tip = on(0.0, 55);
  const auto reach = [&](const std::vector<Vec3>& tops) {
    const SheetFit f = fit_sheet(beam, bound, beam, beams, tops, frame, nullptr);
    double nearest = 1e30, highest = -1e30;
    for (const Vec3& p : f.surface.positions) nearest = std::min(nearest, (p - tip).norm()), highest = std::max(highest, p.y());
    return std::make_pair(nearest, highest);
  };
  const auto [without, top_without] = reach({});
  const auto [with, top_with] = reach({on(0.0, 54)});
  std::printf("the tip is %.1f voxels from the sheet without a sheet-top point (its top at y = %.1f), %.1f with one (y = %.1f)\n", without,
              top_without, with, top_with);
  EXPECT_GT(without, 10.0) << "voxels: the sheet stops near the top beam";
  EXPECT_LT(with, 2.0) << "voxels: the sheet reaches the tip";
  EXPECT_GT(top_with, 52.0);
}

// Fig. 13: a petal whose middle bulges 9 voxels between its first two beams (its rims do not)
// over a neighbour standing in the hollow under the bulge. The shortest paths in V_f run over
// the bulge and the fitted sheet stays on the petal; the smooth start spanning the same network
// (Coons' patch of its sides, blind to the volume) cuts flat across the hollow and through the
// neighbour, and the descent does not bring it back.
TEST(CtSheet, ShortestPathsFollowTheBulgeWhereASmoothStartCutsThroughTheNeighbour) {
  const int64_t n = 64;
  const double zc = 28;
  const auto bulge = [&](double x, double y) {
    return y > 14 && y < 26 && x > 14 && x < 50 ? zc + 9 * std::sin(M_PI * (y - 14) / 12) * std::sin(M_PI * (x - 14) / 36) : zc;
  };
  const auto petal = [&](const Vec3& p) {
    return p.x() >= 14 && p.x() <= 50 && p.y() >= 6 && p.y() <= 54 && std::abs(p.z() - bulge(p.x(), p.y())) <= 1.5;
  };
  const auto neighbour = [&](const Vec3& p) { return p.x() >= 26 && p.x() <= 38 && std::abs(p.y() - 20) <= 1.2 && p.z() >= zc - 6 && p.z() <= zc + 6; };
  Volume<uint8_t> v = draw(n, [&](const Vec3& p) { return petal(p) || neighbour(p); });
  const Preprocessed pre = preprocess(v, quick());
  const Metric beam(pre, MetricKind::Beam), bound(pre, MetricKind::Bound);
  std::vector<BeamInput> beams;
  for (const double y : {10.0, 30.0, 42.0}) {
    BeamInput b;
    for (const double x : {16.0, 32.0, 48.0}) b.points.push_back(Vec3(x, y, zc));
    b.section = plane_section(Vec3(0, y, 0), Vec3::UnitY());
    beams.push_back(b);
  }
  const SheetFrame frame = upright_frame(Vec3(32, 0, zc));
  // Distance from the petal's mid-surface, sampled every 0.2 voxel about the point.
  const auto from_petal = [&](const Vec3& p) {
    double best = 1e30;
    for (double x = p.x() - 5; x <= p.x() + 5; x += 0.2)
      for (double y = p.y() - 5; y <= p.y() + 5; y += 0.2) best = std::min(best, (p - Vec3(x, y, bulge(x, y))).norm());
    return best;
  };
  struct Outcome {
    double worst = 0;
    int on_neighbour = 0;  // vertices in the neighbour's slab, far from the petal
  };
  const auto fit = [&](bool transfinite) {
    SheetOptions so;
    so.transfinite_init = transfinite;
    const SheetFit f = fit_sheet(beam, bound, beam, beams, {Vec3(32, 52, zc)}, frame, nullptr, so);
    Outcome o;
    for (const Vec3& p : f.surface.positions) {
      if (p.y() < 12 || p.y() > 28) continue;
      const double d = from_petal(p);
      o.worst = std::max(o.worst, d);
      o.on_neighbour += std::abs(p.y() - 20) <= 1.5 && d > 3.0;
    }
    return o;
  };
  const Outcome paths = fit(false), smooth = fit(true);
  std::printf("shortest paths: worst %.2f voxels, %d on the neighbour; Coons start: worst %.2f, %d on the neighbour\n", paths.worst,
              paths.on_neighbour, smooth.worst, smooth.on_neighbour);
  EXPECT_LT(paths.worst, 3.0) << "voxels: the sheet stays on the petal over its bulge (9 voxels high)";
  EXPECT_EQ(paths.on_neighbour, 0);
  EXPECT_GT(smooth.worst, 4.5) << "voxels: the smooth start cuts across the hollow";
  EXPECT_GE(smooth.on_neighbour, 8);
}

// The careful user's session on a simulated CT: every shaft fitted within a voxel of its true
// axis, its radius within a voxel, its head on the true organ.
TEST(CtReconstruct, TheCarefulSessionGivesEveryShaftOnItsTrueAxis) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "a measurement on a 29 M-voxel scan: the shaft code runs sanitized in CtShaft, CtHead and the CLI's ct fit";
#endif
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("default"));
  synth::CtOptions o;
  o.voxel = 0.2;  // the synthetic CT's default; at 0.25 mm the thinnest filaments break apart
  synth::CtScan scan = synth::simulate_ct(plant, o);
  scan.session.petals.clear();  // the sheets have their own test
  // The shafts' part of the scan: the box of the session's shaft points and seeds, 2 mm about
  // (a sixth of the volume; the petals around are not fitted yet).
  core::Bounds box;
  for (const auto* group : {&scan.session.pistils, &scan.session.stamens})
    for (const flower::CtShaft& sh : *group) {
      for (const Vec3& p : sh.control_points) box.add(scan.ct.grid.index_of(p));
      for (const Vec3& p : sh.head_seeds) box.add(scan.ct.grid.index_of(p));
    }
  for (const Vec3& p : scan.session.stem.control_points) box.add(scan.ct.grid.index_of(p));
  scan.ct = crop(scan.ct, box, 10.0);
  scan.labels = crop(scan.labels, box, 10.0);
  const Reconstruction r = reconstruct(scan.ct, scan.session);
  const size_t shafts = scan.session.pistils.size() + scan.session.stamens.size();
  // The stem's top (what of it the scan holds), the receptacle, and every shaft.
  ASSERT_EQ(r.organs.size(), shafts + 2);
  EXPECT_EQ(r.organs[0].kind, flower::OrganKind::Stem);
  EXPECT_EQ(r.organs[1].kind, flower::OrganKind::Receptacle);
  EXPECT_EQ(r.plant.organs.size(), r.organs.size());
  const Grid& g = scan.ct.grid;
  std::map<std::string, const synth::OrganTruth*> truth;
  for (const synth::OrganTruth& t : scan.organs) truth[t.name] = &t;
  int complete = 0;
  for (size_t i = 2; i < r.organs.size(); ++i) {
    const OrganFit& f = r.organs[i];
    SCOPED_TRACE(f.name);
    const int index = [&] {
      for (int k = 0; k < static_cast<int>(plant.organs.size()); ++k)
        if (plant.organ_name(k) == f.name) return k;
      return -1;
    }();
    ASSERT_GE(index, 0);
    const flower::Organ& organ = plant.organs[static_cast<size_t>(index)];
    ASSERT_TRUE(organ.skeleton.has_value());
    // The true axis in index space.
    const core::Mat4 w = plant.world_matrix(index);
    std::vector<Vec3> axis;
    for (const Vec3& p : organ.skeleton->points) axis.push_back(g.index_of(synth::ct_point((w * p.homogeneous()).head<3>())));
    double mean = 0;
    for (const Vec3& p : f.axis) mean += to_polyline(p, axis);
    mean /= static_cast<double>(f.axis.size());
    EXPECT_LT(mean, 1.0) << "voxels from the true axis, on average";
    // The true radius: the organ's shaft vertices' mean distance from its axis.
    double radius = 0;
    int count = 0;
    for (const Vec3& p : organ.mesh.positions) {
      const Vec3 q = g.index_of(synth::ct_point((w * p.homogeneous()).head<3>()));
      const double d = to_polyline(q, axis);
      if (d < 6) radius += d, ++count;
    }
    ASSERT_GT(count, 0);
    EXPECT_NEAR(f.mean_radius, radius / count, 1.0) << "voxels";
    // The head grew on the organ's own voxels.
    ASSERT_GT(f.head_voxels, 0);
    EXPECT_FALSE(f.head_capped);
    const auto it = truth.find(f.name);
    ASSERT_NE(it, truth.end());
    // The organ's surface against the truth's, both ways, in voxels.
    core::TriangleMesh t = organ.mesh;
    for (Vec3& p : t.positions) p = (w * p.homogeneous()).head<3>();
    const eval::DistanceReport d = eval::compare_meshes(t, r.plant.organs[i].mesh, {});
    const double vx = o.voxel / 1000.0;
    EXPECT_LT(d.other_to_truth.mean / vx, 1.0);
    EXPECT_LT(d.other_to_truth.max / vx, 4.0);
    complete += d.truth_to_other.mean / vx < 1.0;
    // Of its voxels that the truth gives an organ (the rest are the partial-volume rim), most
    // are its own: a head grows into a touching neighbour only as far as their means allow.
    int64_t own = 0, other = 0;
    for (size_t v = 0; v < r.labels.data.size(); ++v)
      if (r.labels.data[v] == i + 1 && scan.labels.data[v] != 0) (scan.labels.data[v] == it->second->label ? own : other)++;
    EXPECT_GT(static_cast<double>(own) / static_cast<double>(std::max<int64_t>(own + other, 1)), 0.55) << own << " own, " << other << " other";
  }
  // Every head but one of two touching anthers (which may go to one of them) is found whole.
  EXPECT_GE(complete, static_cast<int>(shafts) - 2) << "organs whose truth lies within a voxel of the fit, on average";
  // Bad sessions name the field.
  flower::CtSession bad = scan.session;
  bad.stamens.front().control_points.front() = Vec3(1e4, 0, 0);
  try {
    (void)reconstruct(scan.ct, bad);
    ADD_FAILURE() << "a point outside the volume was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("session.stamens[0].control_points[0]"), std::string::npos) << e.what();
  }
}

// The careful user's petals on a tulip's simulated CT with its petals pressed into contact (the
// paper's hard case): each petal one sheet near its true mid-surface, and no two merged.
TEST(CtReconstruct, TheTulipsPressedPetalsAreFittedApart) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "a whole flower's sheets: the sheet code runs sanitized in CtSheet and in the CLI's ct fit";
#endif
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("tulip"));
  synth::CtOptions o;
  o.voxel = 0.25;
  o.contact = true;
  const synth::CtScan scan = synth::simulate_ct(plant, o);
  flower::CtSession session = scan.session;
  session.pistils.clear();
  session.stamens.clear();
  const Reconstruction r = reconstruct(scan.ct, session);
  ASSERT_EQ(r.organs.size(), 1 + session.petals.size());
  for (size_t i = 1; i < r.organs.size(); ++i) {
    const OrganFit& f = r.organs[i];
    SCOPED_TRACE(f.name);
    int index = -1;
    for (int k = 0; k < static_cast<int>(scan.truth.organs.size()); ++k)
      if (scan.truth.organ_name(k) == f.name) index = k;
    ASSERT_GE(index, 0);
    // The true mid-surface in index space against the fitted active surface.
    core::TriangleMesh t = scan.truth.organs[static_cast<size_t>(index)].mesh;
    const core::Mat4 w = scan.truth.world_matrix(index);
    for (Vec3& p : t.positions) p = scan.ct.grid.index_of(synth::ct_point((w * p.homogeneous()).head<3>()));
    const eval::DistanceReport d = eval::compare_meshes(t, f.mid_surface, {});
    std::printf("%s: fit->truth mean %.2f max %.2f, truth->fit mean %.2f max %.2f voxels, thickness %.2f voxels (true %.2f), %d vertices, %d iterations\n",
                f.name.c_str(), d.other_to_truth.mean, d.other_to_truth.max, d.truth_to_other.mean, d.truth_to_other.max,
                f.mean_thickness, o.petal_thickness / o.voxel, f.surface_vertices, f.iterations);
    EXPECT_LT(d.other_to_truth.mean, 1.0) << "voxels: the fit lies on the true sheet";
    EXPECT_LT(d.truth_to_other.mean, 2.5) << "voxels: it covers the petal from its lowest beam to its tip";
    EXPECT_NEAR(f.mean_thickness, o.petal_thickness / o.voxel, 1.0) << "voxels";
    EXPECT_GT(f.surface_vertices, 500);
  }
  // Fig. 15: the same volume segmented by the three baselines from the same session's strokes,
  // each scored like the fit's labels: the fit keeps every petal apart and whole; they do not.
  std::vector<eval::ScoredOrgan> sheets;
  for (const synth::OrganTruth& t : scan.organs)
    if (flower::is_sheet(t.kind)) sheets.push_back({t.label, t.name});
  const auto print = [](const char* what, const eval::SegmentationScore& s) {
    std::printf("%s: %zu sheets, %d found, %d merged, %d topology wrong, mean Dice %.3f\n", what, s.organs.size(), s.found, s.merged,
                s.topology_wrong, s.mean_dice);
  };
  const eval::SegmentationScore ours = eval::score_segmentation(scan.labels, r.labels, sheets);
  print("fit", ours);
  std::printf("%s", ours.to_markdown("fit").c_str());
  EXPECT_EQ(ours.organs.size(), session.petals.size()) << "the leaves lie outside the head's scan";
  EXPECT_EQ(ours.found, static_cast<int>(ours.organs.size()));
  EXPECT_EQ(ours.merged, 0);
  EXPECT_LE(ours.topology_wrong, 1) << "one petal's voxels close a tunnel";
  EXPECT_GT(ours.mean_dice, 0.8);
  PreprocessOptions po;
  po.input_threshold = session.threshold;
  const Preprocessed pre = preprocess(scan.ct, po);
  for (const BaselineMethod m : {BaselineMethod::IsoSurface, BaselineMethod::RegionGrowing, BaselineMethod::GraphCut}) {
    const BaselineResult b = run_baseline(m, pre, session);
    const eval::SegmentationScore s = eval::score_segmentation(scan.labels, b.labels, sheets);
    print(baseline_method_name(m), s);
    EXPECT_GT(s.merged + s.topology_wrong, ours.merged + ours.topology_wrong) << baseline_method_name(m);
  }
}
