// The CT pipeline (paper 000, Section 6's timings): preprocessing of a volume, one shaft's
// active curve, the shaft primitive with its radii, a petal from three beams, a surface's
// descent, and a whole session.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cmath>
#include <map>

#include "ct/active_curve.h"
#include "ct/organ_mask.h"
#include "ct/preprocess.h"
#include "ct/reconstruct.h"
#include "ct/shaft.h"
#include "ct/sheet.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/ct.h"
#include "volume/filters.h"

using namespace anthesis;

namespace {

/// A stem along z with two crossing petal-like sheets at its top, n^3 voxels (8-bit, blurred).
volume::AnyVolume stem_and_sheets(int64_t n) {
  volume::Grid g;
  g.dims = {n, n, n};
  g.spacing = core::Vec3::Constant(0.17);
  volume::Volume<float> f(g, 20.0f);
  const double c = n / 2.0, r = n / 32.0 + 1.0;
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) {
        const bool stem = std::hypot(i - c, j - c) < r && k < 0.7 * n;
        const bool sheet1 = std::abs(k - 0.7 * n - 0.3 * (i - c)) < 1.5 && std::abs(j - c) < 0.2 * n && i > c;
        const bool sheet2 = std::abs(k - 0.7 * n + 0.3 * (i - c)) < 1.5 && std::abs(j - c) < 0.2 * n && i < c;
        if (stem || sheet1 || sheet2) f.at(i, j, k) = 200.0f;
      }
  volume::GaussianOptions go;
  go.sigma = 0.17;
  f = volume::gaussian_smooth(f, go);
  return volume::convert(volume::AnyVolume(f), volume::VoxelType::u8);
}

/// A petal-like cylindrical shell (radius 22 voxels, 1 radian each side, 3 voxels thick, its
/// faces dimmer than its middle) in 64^3, the three beams a user clicks on it and the frame.
struct CurvedPetal {
  ct::Preprocessed pre;
  std::vector<ct::BeamInput> beams;
  std::vector<core::Vec3> tops;
  ct::SheetFrame frame;
};
CurvedPetal curved_petal() {
  const int64_t n = 64;
  const core::Vec3 axis(32, 0, 32);
  const double radius = 22;
  volume::Grid g;
  g.dims = {n, n, n};
  g.spacing = core::Vec3::Constant(0.2);
  volume::Volume<uint8_t> v(g, 20);
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) {
        const double off = std::hypot(i - axis.x(), k - axis.z()) - radius, a = std::atan2(k - axis.z(), i - axis.x());
        if (j >= 6 && j <= 54 && std::abs(a) <= 1.0 && std::abs(off) <= 1.5) v.at(i, j, k) = std::abs(off) > 0.8 ? 150 : 200;
      }
  ct::PreprocessOptions po;
  po.threshold = 100;
  CurvedPetal c{ct::preprocess(v, po), {}, {}, {}};
  auto on = [&](double a, double y) { return core::Vec3(axis.x() + radius * std::cos(a), y, axis.z() + radius * std::sin(a)); };
  for (const double y : {14.0, 26.0, 38.0}) {
    ct::BeamInput b;
    for (int k = 0; k < 3; ++k) b.points.push_back(on(-0.9 + 0.9 * k, y));
    b.section = ct::plane_section(core::Vec3(0, y, 0), core::Vec3::UnitY());
    c.beams.push_back(b);
  }
  c.tops = {on(0.0, 51)};
  c.frame.top = axis;
  c.frame.b1 = core::Vec3::UnitY(), c.frame.b2 = core::Vec3::UnitX(), c.frame.b3 = core::Vec3::UnitY().cross(core::Vec3::UnitX());
  c.frame.receptacle_distance = [](const core::Vec3& p) { return p.y(); };
  return c;
}

}  // namespace

static void BM_CtPreprocess(benchmark::State& state) {
  const volume::AnyVolume v = stem_and_sheets(state.range(0));
  size_t bytes = 0;
  for (auto _ : state) {
    const ct::Preprocessed p = ct::preprocess(v);
    bytes = p.bytes();
    benchmark::DoNotOptimize(p.tensors.data());
  }
  state.counters["MB_kept"] = static_cast<double>(bytes) / 1e6;
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["MB_peak_rss"] = static_cast<double>(u.ru_maxrss) / 1024.0;  // of the process so far
}
BENCHMARK(BM_CtPreprocess)->Arg(128)->Arg(192)->Arg(371)->Unit(benchmark::kMillisecond)->Iterations(1);

static void BM_CtShaftFit(benchmark::State& state) {
  const int64_t n = 128;
  const ct::Preprocessed p = ct::preprocess(stem_and_sheets(n));
  const ct::Metric m(p, ct::MetricKind::Shaft);
  const double c = n / 2.0;
  int vertices = 0;
  for (auto _ : state) {
    const ct::CurveFit fit = ct::fit_curve(m, {core::Vec3(c, c, 4), core::Vec3(c, c, 0.35 * n), core::Vec3(c, c, 0.68 * n)});
    vertices = static_cast<int>(fit.points.size());
  }
  state.counters["vertices"] = vertices;
}
BENCHMARK(BM_CtShaftFit)->Unit(benchmark::kMillisecond);

// The shaft primitive: the active curve, its axis resampled at one voxel, 16 rays a point.
static void BM_CtShaftPrimitive(benchmark::State& state) {
  const int64_t n = 128;
  const ct::Preprocessed p = ct::preprocess(stem_and_sheets(n));
  const ct::Metric m(p, ct::MetricKind::Shaft);
  const double c = n / 2.0;
  int points = 0;
  for (auto _ : state) {
    const ct::Shaft s = ct::fit_shaft(m, {core::Vec3(c, c, 4), core::Vec3(c, c, 0.35 * n), core::Vec3(c, c, 0.68 * n)});
    points = static_cast<int>(s.axis.size());
    benchmark::DoNotOptimize(s.radii.data());
  }
  state.counters["axis_points"] = points;
}
BENCHMARK(BM_CtShaftPrimitive)->Unit(benchmark::kMillisecond);

// A tulip's synthetic CT at 0.2 mm with the careful user's session: preprocessing, then the
// receptacle, d^r, the pistil and six stamens with their heads, and the six petals.
static void BM_CtSessionFit(benchmark::State& state) {
  synth::CtOptions o;
  o.contact = true;
  const synth::CtScan scan = synth::simulate_ct(procedural::generate_flower(procedural::preset_params("tulip")), o);
  double pre = 0, organs = 0;
  for (auto _ : state) {
    const ct::Reconstruction r = ct::reconstruct(scan.ct, scan.session);
    pre = r.preprocess_seconds;
    organs = static_cast<double>(r.organs.size());
  }
  state.counters["preprocess_s"] = pre;
  state.counters["organs"] = organs;
  state.counters["voxels"] = static_cast<double>(scan.ct.grid.voxel_count());
}
BENCHMARK(BM_CtSessionFit)->Unit(benchmark::kMillisecond)->Iterations(1);

// A petal from three beams of three clicks and a tip point (Sec. 4.3, 5.2): the beams' and the
// boundary's active curves, the shortest-path initialisation, the descent, the offsets, the
// inflation and the rasterisation (the paper: 2.5 s for a 1794-vertex petal).
static void BM_CtPetal(benchmark::State& state) {
  const CurvedPetal c = curved_petal();
  const ct::Metric beam(c.pre, ct::MetricKind::Beam), bound(c.pre, ct::MetricKind::Bound);
  int vertices = 0, iterations = 0;
  int64_t voxels = 0;
  for (auto _ : state) {
    const ct::SheetFit f = ct::fit_sheet(beam, bound, beam, c.beams, c.tops, c.frame, nullptr);
    voxels = static_cast<int64_t>(ct::voxels_of(f.solid, c.pre.grid.dims).size());
    vertices = static_cast<int>(f.surface.positions.size());
    iterations = f.iterations;
  }
  state.counters["vertices"] = vertices;
  state.counters["iterations"] = iterations;
  state.counters["voxels"] = static_cast<double>(voxels);
}
BENCHMARK(BM_CtPetal)->Unit(benchmark::kMillisecond);

// The active surface's descent alone (Eq. 13-14) from the shortest-path initialisation of the
// same petal at a spacing that gives about the paper's 1794 vertices (paper: under 1 s).
static void BM_CtSurfaceDescent(benchmark::State& state) {
  const CurvedPetal c = curved_petal();
  const ct::Metric beam(c.pre, ct::MetricKind::Beam), bound(c.pre, ct::MetricKind::Bound);
  ct::SheetOptions so;
  so.spacing = 1.0;
  const ct::SheetFit f = ct::fit_sheet(beam, bound, beam, c.beams, c.tops, c.frame, nullptr, so);
  std::map<std::pair<int, int>, int> edges;
  for (const core::Triangle& t : f.initial.triangles)
    for (int k = 0; k < 3; ++k) ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  std::vector<char> fixed(f.initial.positions.size(), 0);
  for (const auto& [e, count] : edges)
    if (count == 1) fixed[static_cast<size_t>(e.first)] = fixed[static_cast<size_t>(e.second)] = 1;
  int iterations = 0;
  for (auto _ : state) {
    core::TriangleMesh mesh = f.initial;
    bool converged = false;
    iterations = ct::descend_surface(beam, mesh, fixed, so, converged);
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["vertices"] = static_cast<double>(f.initial.positions.size());
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_CtSurfaceDescent)->Unit(benchmark::kMillisecond);
