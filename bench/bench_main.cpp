// Benchmarks: the Flower Factory generator (paper 004 Tables 1-2), gardens, writing, measuring
// and previewing. Run: build/bin/anthesis_bench; figures go into docs/PERFORMANCE.md.
#include <benchmark/benchmark.h>

#include "core/shapes.h"
#include "eval/distance.h"
#include "core/topology.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/presets.h"
#include "procedural/sheet.h"
#include "procedural/texture.h"
#include "render/render.h"
#include "solid/solid.h"
#include "structure/document.h"
#include "synth/ct.h"
#include "synth/photo.h"
#include "synth/scan.h"
#include "volume/filters.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cstring>

using namespace anthesis;

namespace {
/// Parameter sets shaped like the flowers of Table 2 (petals, stamens, leaves).
procedural::ParamSet table2(int petals, int stamens, int leaves) {
  procedural::ParamSet p = procedural::preset_params("default");
  std::vector<double> layers;
  for (int left = petals; left > 0;) {
    const int n = std::min(left, 20);
    layers.push_back(n);
    left -= n;
  }
  p.set("petals.layer_num", static_cast<double>(layers.size()));
  p.set("petals.layer_x_num", layers);
  p.set("stamens.num", stamens);
  p.set("leaves.layer_x_num", static_cast<double>(leaves));
  return p;
}

void report(benchmark::State& state, const flower::Plant& p) {
  int v = 0, f = 0;
  for (const auto& o : p.organs) {
    v += o.mesh.vertex_count();
    f += o.mesh.triangle_count();
  }
  state.counters["vertices"] = v;
  state.counters["faces"] = f;
}
}  // namespace

static void BM_Table2Flower(benchmark::State& state) {
  const procedural::ParamSet p = table2(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
  uint64_t seed = 1;
  flower::Plant last;
  for (auto _ : state) {
    last = procedural::generate_flower(p, seed++);
    benchmark::DoNotOptimize(last.organs.size());
  }
  report(state, last);
}
// Table 2 rows: Fig. 20a, c, d, e, f, g, h (#petals, #stamens, #leaves).
BENCHMARK(BM_Table2Flower)->Args({8, 21, 2})->Args({12, 11, 2})->Args({13, 50, 2})->Args({21, 22, 2})->Args({8, 56, 4})
    ->Args({55, 35, 0})->Args({7, 6, 2})->Unit(benchmark::kMillisecond);

static void BM_MeshSheet(benchmark::State& state) {
  // One petal sheet of the default flower, meshed by the constrained Delaunay mesher.
  procedural::OutlineParams o;
  core::Random r(1);
  const procedural::SheetOutline out = procedural::sheet_outline(o, r);
  size_t points = 0;
  for (auto _ : state) points = procedural::mesh_sheet(out, o, 0.08 * o.length).points.size();
  state.counters["vertices"] = static_cast<double>(points);
}
BENCHMARK(BM_MeshSheet)->Unit(benchmark::kMicrosecond);

static void BM_PetalTexture(benchmark::State& state) {
  // The default petal's 128 x 128 texture: density raster, 9 streaks, colour.
  procedural::OutlineParams o;
  core::Random r(1);
  const procedural::SheetOutline out = procedural::sheet_outline(o, r);
  const procedural::FlatSheet flat = procedural::mesh_sheet(out, o, 0.08 * o.length);
  const procedural::PetalTextureParams tp;
  for (auto _ : state) {
    core::Random rt(2);
    benchmark::DoNotOptimize(procedural::petal_texture(flat, tp, rt).rgba.data());
  }
}
BENCHMARK(BM_PetalTexture)->Unit(benchmark::kMicrosecond);

static void BM_Preset(benchmark::State& state, const char* name) {
  const procedural::ParamSet p = procedural::preset_params(name);
  flower::Plant last;
  for (auto _ : state) last = procedural::generate_flower(p, 1);
  report(state, last);
}
BENCHMARK_CAPTURE(BM_Preset, rose, "rose")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Preset, sunflower, "sunflower")->Unit(benchmark::kMillisecond);

static void BM_Bloom(benchmark::State& state) {
  // Table 1: a 50-frame bloom of a 25-petal flower.
  const procedural::ParamSet p = table2(25, 20, 2);
  procedural::BloomOptions o;
  o.frames = 50;
  for (auto _ : state) benchmark::DoNotOptimize(procedural::generate_bloom(p, 1, o).animations.size());
}
BENCHMARK(BM_Bloom)->Unit(benchmark::kMillisecond);

static void BM_Garden(benchmark::State& state) {
  procedural::GardenOptions o;
  o.count = static_cast<int>(state.range(0));
  size_t bytes = 0;
  for (auto _ : state) bytes = io::scene_gltf_bytes(procedural::make_garden(o)).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Garden)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

static void BM_WriteGlb(benchmark::State& state) {
  const flower::Plant p = procedural::generate_flower(procedural::ParamSet{});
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
  const core::TriangleMesh m = procedural::generate_flower(procedural::ParamSet{}).merged_mesh();
  for (auto _ : state) benchmark::DoNotOptimize(core::analyze_topology(m).self_intersections);
  state.counters["triangles"] = m.triangle_count();
}
BENCHMARK(BM_TopologyFlower)->Unit(benchmark::kMillisecond);

static void BM_RenderFlower(benchmark::State& state) {
  const flower::Plant p = procedural::generate_flower(procedural::ParamSet{});
  render::RenderOptions o;
  o.width = o.height = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(render::render_plant(p, o).rgba.size());
}
BENCHMARK(BM_RenderFlower)->Arg(800)->Unit(benchmark::kMillisecond);

/// Times make_solid on `p` and reports its organs, flowers, parts and triangles.
static void time_solid(benchmark::State& state, const flower::Plant& p) {
  int tris = 0, parts = 0;
  for (auto _ : state) {
    const solid::SolidResult r = solid::make_solid(p);
    if (!r.ok()) {
      state.SkipWithError(("no solid: " + r.failure).c_str());
      return;
    }
    tris = r.mesh.triangle_count();
    parts = r.parts;
  }
  state.counters["organs"] = static_cast<double>(p.organs.size());
  state.counters["flowers"] = static_cast<double>(p.inflorescence.flowers.size());
  state.counters["parts"] = parts;
  state.counters["triangles"] = tris;
}

static void BM_SolidFlower(benchmark::State& state, const char* name) {
  // Paper 002's last step: every organ of a flower into one printable solid (mm, life size).
  time_solid(state, procedural::generate_flower(procedural::preset_params(name)));
}
BENCHMARK_CAPTURE(BM_SolidFlower, default, "default")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SolidFlower, tulip, "tulip")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SolidFlower, rose, "rose")->Unit(benchmark::kMillisecond);

static void BM_SolidSketch(benchmark::State& state, const char* name) {
  // The sketched lily alone, and mapped onto a 20-flower panicle (the 2 s goal).
  time_solid(state, structure::build_plant(structure::example_sketch(name)));
}
BENCHMARK_CAPTURE(BM_SolidSketch, lily, "lily")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SolidSketch, lily_panicle, "lily-panicle")->Unit(benchmark::kMillisecond)->Iterations(2);

static void BM_SketchToPlant(benchmark::State& state, const char* name) {
  // Strokes to components, mapped onto the diagrams (with levels of detail).
  const structure::SketchDocument doc = structure::example_sketch(name);
  for (auto _ : state) benchmark::DoNotOptimize(structure::build_plant(doc));
}
BENCHMARK_CAPTURE(BM_SketchToPlant, lily, "lily")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SketchToPlant, lily_panicle, "lily-panicle")->Unit(benchmark::kMillisecond);

// Volume filters on a volume of the Eustoma's size (CT paper Table 1: 371 x 393 x 361 at
// 0.17 mm): a field of soft balls, so the distance transform has real work. Arg: threads.
static const volume::Volume<float>& eustoma_sized() {
  static const volume::Volume<float> v = [] {
    volume::Grid g;
    g.dims = {371, 393, 361};
    g.spacing = volume::Vec3::Constant(0.17);
    volume::Volume<float> out(g);
    const volume::Vec3 c(185, 196, 180);
    for (int64_t k = 0; k < 361; ++k)
      for (int64_t j = 0; j < 393; ++j)
        for (int64_t i = 0; i < 371; ++i) {
          const double r = (volume::Vec3(double(i), double(j), double(k)) - c).norm();
          out.at(i, j, k) = static_cast<float>(1000.0 * std::exp(-0.5 * std::pow(std::fmod(r, 40.0) / 6.0, 2)));
        }
    return out;
  }();
  return v;
}

// The yardstick of the volume filters' goal (3x a plain copy a pass): one copy of the volume.
// Arg: threads (each copies its share, as the filters split their passes). Arg 2 of the second
// form copies into a volume allocated once, whose pages are already mapped.
static void BM_VolumeCopy(benchmark::State& state) {
  const auto threads = static_cast<size_t>(state.range(0));
  const bool warm = state.range(1) != 0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  const auto& v = eustoma_sized();
  auto reused = volume::Volume<float>::uninitialized(v.grid);
  std::memset(reused.data.data(), 0, reused.data.size() * sizeof(float));
  for (auto _ : state) {
    auto fresh = warm ? volume::Volume<float>{} : volume::Volume<float>::uninitialized(v.grid);
    float* dst = warm ? reused.data.data() : fresh.data.data();
    const size_t total = v.data.size(), chunk = (total + threads - 1) / threads;
    tbb::parallel_for(size_t{0}, threads, [&](size_t t) {
      const size_t a = std::min(total, t * chunk), b = std::min(total, a + chunk);
      std::memcpy(dst + a, v.data.data() + a, (b - a) * sizeof(float));
    });
    benchmark::DoNotOptimize(dst);
  }
}
BENCHMARK(BM_VolumeCopy)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Args({2, 1})->Unit(benchmark::kMillisecond)->Iterations(4);

static void BM_VolumeGaussian(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const auto& v = eustoma_sized();
  for (auto _ : state) benchmark::DoNotOptimize(volume::gaussian_smooth(v, {1.5 * 0.17, 3.0}));
  state.counters["voxels"] = static_cast<double>(v.grid.voxel_count());
}
BENCHMARK(BM_VolumeGaussian)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(4);

static void BM_VolumeGradient(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const auto& v = eustoma_sized();
  for (auto _ : state) benchmark::DoNotOptimize(volume::gradient(v));
}
BENCHMARK(BM_VolumeGradient)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(4);

static void BM_VolumeDistance(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const auto mask = volume::threshold(eustoma_sized(), 500.0, 1e9);
  for (auto _ : state) benchmark::DoNotOptimize(volume::distance_transform(mask));
}
BENCHMARK(BM_VolumeDistance)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(4);

// Simulated CT of the default flower (32 organs) at 0.2 mm: a 387 x 201 x 375 grid, the size
// of the CT paper's volumes (Table 1). Goal: under 5 s.
static void BM_SynthCt(benchmark::State& state, bool contact, double voxel) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 1);
  synth::CtOptions o;
  o.contact = contact;
  o.voxel = voxel;
  int64_t voxels = 0;
  for (auto _ : state) {
    const synth::CtScan s = synth::simulate_ct(p, o);
    voxels = s.ct.grid.voxel_count();
  }
  state.counters["organs"] = static_cast<double>(p.organs.size());
  state.counters["voxels"] = static_cast<double>(voxels);
}
BENCHMARK_CAPTURE(BM_SynthCt, default, false, 0.2)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SynthCt, default_contact, true, 0.2)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SynthCt, default_fine, false, 0.15)->Unit(benchmark::kMillisecond)->Iterations(2);

// A simulated photo (800 x 800, 2 x 2 rays a pixel, every organ along each centre ray) and a
// simulated part scan (9 reference views at 1 mm, every part scanned) of the rose (24 petals).
static void BM_SynthPhoto(benchmark::State& state) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("rose"), 1);
  synth::PhotoOptions o;
  o.clutter = true;
  for (auto _ : state) benchmark::DoNotOptimize(synth::simulate_photo(p, o).petals.size());
}
BENCHMARK(BM_SynthPhoto)->Unit(benchmark::kMillisecond)->Iterations(2);

static void BM_SynthScan(benchmark::State& state) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("rose"), 1);
  size_t points = 0;
  for (auto _ : state) points = synth::simulate_scan(p).reference.positions.size();
  state.counters["reference_points"] = static_cast<double>(points);
}
BENCHMARK(BM_SynthScan)->Unit(benchmark::kMillisecond)->Iterations(2);

BENCHMARK_MAIN();
