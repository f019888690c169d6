// Benchmarks of the foundation: making a flower, writing it, measuring it, previewing it.
// Run: build/bin/anthesis_bench (figures go into docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>

#include "core/shapes.h"
#include "eval/distance.h"
#include "eval/topology.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "render/render.h"

using namespace anthesis;

static void BM_GenerateFlower(benchmark::State& state) {
  uint64_t seed = 1;
  int vertices = 0;
  for (auto _ : state) {
    const flower::Plant p = procedural::generate_flower({}, seed++);
    vertices = p.merged_mesh().vertex_count();
    benchmark::DoNotOptimize(vertices);
  }
  state.counters["vertices"] = vertices;
}
BENCHMARK(BM_GenerateFlower)->Unit(benchmark::kMillisecond);

static void BM_WriteGlb(benchmark::State& state) {
  const flower::Plant p = procedural::generate_flower();
  size_t bytes = 0;
  for (auto _ : state) bytes = io::gltf_bytes(p).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_WriteGlb)->Unit(benchmark::kMillisecond);

static void BM_ChamferSpheres(benchmark::State& state) {
  const core::TriangleMesh a = core::icosphere(1.0, 5), b = core::icosphere(1.1, 5);
  eval::DistanceOptions o;
  o.samples = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(eval::compare_meshes(a, b, o).chamfer);
  state.counters["triangles"] = a.triangle_count();
}
BENCHMARK(BM_ChamferSpheres)->Arg(100000)->Unit(benchmark::kMillisecond);

static void BM_TopologyFlower(benchmark::State& state) {
  const core::TriangleMesh m = procedural::generate_flower().merged_mesh();
  for (auto _ : state) benchmark::DoNotOptimize(eval::analyze_topology(m).self_intersections);
  state.counters["triangles"] = m.triangle_count();
}
BENCHMARK(BM_TopologyFlower)->Unit(benchmark::kMillisecond);

static void BM_RenderFlower(benchmark::State& state) {
  const flower::Plant p = procedural::generate_flower();
  render::RenderOptions o;
  o.width = o.height = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(render::render_plant(p, o).rgba.size());
}
BENCHMARK(BM_RenderFlower)->Arg(800)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
