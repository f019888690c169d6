// Benchmarks of the photo pipeline (paper 001) on simulated 1000 x 1000 photos: the analysis
// (segmentation, partition, cone) and the whole fit (with the surface of revolution, the petal
// meshes and their texture), from the careful user's session as the paper's timings assume.
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "photo/reconstruct.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/photo.h"

namespace {

using namespace anthesis;

const synth::Photo& photo_of(const char* preset) {
  static std::map<std::string, synth::Photo> cache;
  auto it = cache.find(preset);
  if (it == cache.end()) {
    synth::PhotoOptions o;
    o.width = o.height = 1000;
    o.elevation = 60;
    it = cache.emplace(preset, synth::simulate_photo(procedural::generate_flower(procedural::preset_params(preset), 1), o)).first;
  }
  return it->second;
}

void BM_PhotoAnalyse(benchmark::State& state, const char* preset) {
  const synth::Photo& ph = photo_of(preset);
  for (auto _ : state) benchmark::DoNotOptimize(photo::analyse_photo(ph.image, &ph.session));
}
BENCHMARK_CAPTURE(BM_PhotoAnalyse, cosmos, "cosmos")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhotoAnalyse, default, "default")->Unit(benchmark::kMillisecond);

void BM_PhotoFit(benchmark::State& state, const char* preset) {
  const synth::Photo& ph = photo_of(preset);
  for (auto _ : state) benchmark::DoNotOptimize(photo::fit_photo(ph.image, &ph.session));
}
BENCHMARK_CAPTURE(BM_PhotoFit, cosmos, "cosmos")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhotoFit, default, "default")->Unit(benchmark::kMillisecond);

}  // namespace
