// Same input, same bytes, at any thread count: every output Anthesis writes (a preset's GLB,
// its bloom, a garden, a solid, the simulated instruments' files) is byte-identical on one
// worker thread and on two (and on four, oversubscribed, where it is cheap), so a cluster run
// reproduces a laptop's. A CT fit, whose descents run their passes in parallel, too.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <functional>

#include "core/image.h"
#include "ct/reconstruct.h"
#include "io/gltf.h"
#include "io/threemf.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/presets.h"
#include "solid/solid.h"
#include "synth/ct.h"
#include "photo/reconstruct.h"
#include "synth/photo.h"
#include "synth/scan.h"
#include "test_util.h"

namespace anthesis {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes on_threads(int threads, const std::function<Bytes()>& make) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  return make();
}

// Runs `make` on 1 and 2 threads (and `more`) and expects the same bytes from each.
void expect_same_bytes(const std::string& what, const std::function<Bytes()>& make, std::initializer_list<int> more = {}) {
  const Bytes one = on_threads(1, make);
  ASSERT_GT(one.size(), 100u) << what;
  const Bytes two = on_threads(2, make);
  EXPECT_EQ(one.size(), two.size()) << what;
  EXPECT_TRUE(one == two) << what << ": differs between 1 and 2 threads";
  for (int t : more) EXPECT_TRUE(on_threads(t, make) == one) << what << ": differs between 1 and " << t << " threads";
}

template <typename T, typename A>
void append(Bytes& out, const std::vector<T, A>& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(v.data());
  out.insert(out.end(), p, p + v.size() * sizeof(T));
}
void append(Bytes& out, const std::string& s) { out.insert(out.end(), s.begin(), s.end()); }
void append(Bytes& out, const core::TriangleMesh& m) {
  append(out, m.positions);
  append(out, m.normals);
  append(out, m.triangles);
}

std::vector<std::string> preset_names() {
  std::vector<std::string> out;
  for (const auto& p : procedural::presets()) out.push_back(p.name);
  return out;
}

// "glass-spiral" -> "glass_spiral": a test name holds no '-'.
std::string test_name(const ::testing::TestParamInfo<std::string>& param) {
  std::string n = param.param;
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

class PresetThreads : public ::testing::TestWithParam<std::string> {};

TEST_P(PresetThreads, GlbAndBloomAreTheSameBytesOnOneAndTwoThreads) {
#if defined(ANTHESIS_SANITIZED)
  // Sameness of bytes needs no sanitizer; one preset keeps the threaded code under it.
  if (GetParam() != "default") GTEST_SKIP() << "one preset under the sanitizers";
#endif
  const procedural::ParamSet params = procedural::preset_params(GetParam());
  expect_same_bytes(GetParam() + " GLB", [&] { return io::gltf_bytes(procedural::generate_flower(params, 7)); }, {4});
  expect_same_bytes(GetParam() + " bloom", [&] {
    return io::gltf_bytes(procedural::generate_bloom(params, 7, {.frames = 12, .fps = 0}));
  });
}

INSTANTIATE_TEST_SUITE_P(Presets, PresetThreads, ::testing::ValuesIn(preset_names()), test_name);

// Solids: two presets in `make test`, every other one in `make test-long`.
class SolidThreads : public ::testing::TestWithParam<std::string> {};

TEST_P(SolidThreads, SolidIsTheSameBytesOnOneAndTwoThreads) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "the sanitizers see no threads' races (no ThreadSanitizer here); the unions run sanitized in test_solid";
#endif
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params(GetParam()), 7);
  expect_same_bytes(GetParam() + " solid", [&] {
    const solid::SolidResult r = solid::make_solid(plant);
    EXPECT_TRUE(r.ok()) << GetParam() << ": " << r.failure;
    return io::threemf_bytes(r.mesh);
  });
}

std::vector<std::string> other_presets() {
  std::vector<std::string> out;
  for (const std::string& n : preset_names())
    if (n != "default" && n != "tulip") out.push_back(n);
  return out;
}

INSTANTIATE_TEST_SUITE_P(Presets, SolidThreads, ::testing::Values("default", "tulip"));
INSTANTIATE_TEST_SUITE_P(LongPresets, SolidThreads, ::testing::ValuesIn(other_presets()), test_name);

TEST(Threads, GardenIsTheSameBytesOnOneTwoAndFourThreads) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "24 flowers three times: the garden runs sanitized in test_procedural and test_cli";
#endif
  expect_same_bytes("garden", [] { return io::scene_gltf_bytes(procedural::make_garden({.count = 24, .seed = 5})); }, {4});
}

TEST(Threads, SimulatedCtIsTheSameBytesOnOneTwoAndFourThreads) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("tulip"), 3);
  expect_same_bytes("synth ct", [&] {
    synth::CtOptions o;
    o.voxel = 0.6;
    const synth::CtScan s = synth::simulate_ct(plant, o);
    Bytes b;
    append(b, s.ct.data);
    append(b, s.labels.data);
    append(b, flower::ct_session_to_json(s.session));
    for (const auto& organ : s.organs) append(b, std::to_string(organ.volume_mm3) + " " + std::to_string(organ.voxels));
    return b;
  }, {4});
}

TEST(Threads, CtFitIsTheSameBytesOnOneTwoAndFourThreads) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "a flower's fit three times: the parallel descent runs sanitized in CtSheet and CtRefit";
#endif
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("tulip"), 3);
  synth::CtOptions o;
  o.voxel = 0.4;
  o.contact = true;
  const synth::CtScan scan = synth::simulate_ct(plant, o);
  flower::CtSession session = scan.session;
  session.stamens.clear();
  session.petals.resize(std::min<size_t>(session.petals.size(), 2));
  size_t organs = 0;
  expect_same_bytes("ct fit", [&] {
    const ct::Reconstruction r = ct::reconstruct(scan.ct, session);
    organs = r.organs.size();
    Bytes b = io::gltf_bytes(r.plant);
    append(b, r.labels.data);
    return b;
  }, {4});
  EXPECT_GE(organs, 1 + session.pistils.size() + session.petals.size()) << "the receptacle (and the stem the scan holds), pistil and two petals";
}

TEST(Threads, SimulatedPhotoIsTheSameBytesOnOneTwoAndFourThreads) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("rose"), 3);
  expect_same_bytes("synth photo", [&] {
    synth::PhotoOptions o;
    o.width = o.height = 160;
    const synth::Photo p = synth::simulate_photo(plant, o);
    Bytes b = core::encode_png(p.image);
    append(b, p.organ);
    append(b, p.truth_json());
    return b;
  }, {4});
}

TEST(Threads, PhotoFitIsTheSameBytesOnOneTwoAndFourThreads) {
  // The petal meshes are fitted one by one in parallel (Sec. 4.4). The Release build's check
  // (under the sanitizers the fits took 16 s here, and the photo tests there check the code).
  if (test::kSanitized) GTEST_SKIP() << "the Release build checks the thread counts";
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("cosmos"), 1);
  synth::PhotoOptions o;
  o.width = o.height = 240;
  o.elevation = 45;
  const synth::Photo p = synth::simulate_photo(plant, o);
  int petals = 0;
  const auto fit = [&] {
    const photo::PhotoFit f = photo::fit_photo(p.image, &p.session);
    petals = f.plant.count(flower::OrganKind::Petal);
    return io::gltf_bytes(f.plant);
  };
  expect_same_bytes("photo fit", fit, {4});
  EXPECT_EQ(petals, 8);
}

TEST(Threads, SimulatedScanIsTheSameBytesOnOneTwoAndFourThreads) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("lily"), 3);
  expect_same_bytes("synth scan", [&] {
    synth::ScanOptions o;
    o.spacing = 3;
    const synth::PlantScan s = synth::simulate_scan(plant, o);
    Bytes b;
    append(b, s.reference);
    append(b, s.reference_organ);
    for (const auto& part : s.parts) {
      append(b, part.points);
      append(b, part.deformed);
    }
    append(b, s.truth_json());
    return b;
  }, {4});
}

}  // namespace
}  // namespace anthesis
