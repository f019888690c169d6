// The CT pipeline's groundwork (paper 000, Section 6's timings): preprocessing of a volume and
// one shaft's active curve, the shaft primitive with its radii, and a session's shafts.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cmath>

#include "ct/active_curve.h"
#include "ct/preprocess.h"
#include "ct/reconstruct.h"
#include "ct/shaft.h"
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
