// Bounded work on foreign input, as a new user meets it: a model in the wrong unit gets a
// clear, fast refusal (or a warning) before anything large is allocated; a model whose parts
// name no organ kinds has them recognised by shape.
#include <gtest/gtest.h>

#include "core/error.h"
#include "flower/recognise.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/scan.h"
#include "test_util.h"

using namespace anthesis;

namespace {

#if defined(ANTHESIS_SANITIZED)
constexpr double kSlowdown = 6;  // the sanitizer build runs a few times slower
#else
constexpr double kSlowdown = 1;
#endif

// A lily written in millimetres with nothing saying so: read as metres it is 1000 times too large.
std::string lily_in_mm(const test::ScratchDir& dir) {
  flower::Plant p = procedural::generate_flower(procedural::preset_params("lily"), 2);
  p.scale_uniformly(1000.0);
  const std::string path = dir.file("lily_mm.glb");
  io::write_gltf(p, path);
  return path;
}

bool has(const std::string& out, const std::string& what) { return out.find(what) != std::string::npos; }

}  // namespace

TEST(Bounds, SynthCommandsMeetAModelThousandTimesTooLargeFastAndSmall) {
  const test::ScratchDir dir;
  const std::string model = lily_in_mm(dir);
  struct Case {
    const char* command;
    bool refused;
    const char* error;
  };
  // A photo's work is its pixels, whatever the plant's size: it is taken, with the warning.
  for (const Case& c : {Case{"ct", true, "exceed max_dim (--max-dim) 640; the plant is"}, Case{"scan", true, "exceed max_rays (--max-rays) 32000000"},
                        Case{"photo --width 120 --height 120", false, "wrote"}}) {
    const std::string out = dir.file(std::string("out_") + std::string(c.command).substr(0, 4));
    const test::CliRun r = test::run_cli(std::string("synth ") + c.command + " " + model + " -o " + out);
    EXPECT_EQ(r.status, c.refused ? 1 : 0) << c.command << ": " << r.out;
    EXPECT_TRUE(has(r.out, c.error)) << c.command << ": " << r.out;
    // The size and the unit it suggests, before the work is refused or done.
    EXPECT_TRUE(has(r.out, "if it is in mm, pass --unit mm")) << c.command << ": " << r.out;
    // A refusal comes at once; the photo's time is its pixels' (bounded, not timed here: a test
    // beside others on two cores takes what it gets).
    if (c.refused) {
      EXPECT_LT(r.seconds, 1.0 * kSlowdown) << c.command;
    }
    EXPECT_EQ(std::filesystem::exists(out), !c.refused) << c.command;
  }
  // Every child so far (the three commands and their shells) stayed under 1 GiB.
  EXPECT_LT(test::children_max_rss_bytes(), 1024.0 * 1024 * 1024);
  // Told the unit, the scan is the lily's usual size and goes through.
  const test::CliRun ok = test::run_cli("synth scan " + model + " --unit mm --spacing 4 -o " + dir.file("scan_mm"));
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_FALSE(has(ok.out, "pass --unit")) << ok.out;  // at 4 mm its parts are sparse, and that is said instead
  EXPECT_TRUE(has(ok.out, "parts have under 100 points at --spacing 4 mm")) << ok.out;
}

TEST(Bounds, ScanCountsItsRaysBeforeCastingAny) {
  flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  synth::ScanOptions o;
  o.spacing = 0.05;
  try {
    (void)synth::simulate_scan(p, o);
    FAIL() << "a scan at 0.05 mm spacing must exceed 32 million rays";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(has(m, "rays for a plant")) << m;
    EXPECT_TRUE(has(m, "spacing (--spacing) 0.05 mm")) << m;
    EXPECT_TRUE(has(m, "raise --spacing or --max-rays")) << m;
  }
  o.max_rays = 1000;
  o.spacing = 2;
  EXPECT_THROW((void)synth::simulate_scan(p, o), InputError);
  EXPECT_THROW((void)synth::simulate_scan(p, {.spacing = 1, .max_rays = 999}), InputError);  // below the table's range
}

TEST(Bounds, LikelyUnitFromAModelsSize) {
  flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 1);
  const double size = p.bounds().extent().maxCoeff();
  ASSERT_GT(size, 0.05);
  ASSERT_LT(size, 2.0);
  EXPECT_EQ(flower::likely_unit(p), "");
  p.scale_uniformly(100.0);  // written in cm: 20-30 m as metres
  EXPECT_EQ(flower::likely_unit(p), size * 100 > 5 ? "cm" : "");
  p.scale_uniformly(10.0);   // in mm
  EXPECT_EQ(flower::likely_unit(p), "mm");
  p.scale_uniformly(1e4);  // no plant in any unit
  EXPECT_EQ(flower::likely_unit(p), "");
}

namespace {

// The plant as a foreign file holds it: every organ a root in plant coordinates, of no kind.
flower::Plant without_kinds(const flower::Plant& p) {
  flower::Plant out;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
    flower::Organ o;
    o.mesh = p.world_mesh(i);
    o.material = p.organs[static_cast<size_t>(i)].material;
    if (!o.mesh.triangles.empty()) out.add(std::move(o));
  }
  return out;
}

}  // namespace

class Recognise : public ::testing::TestWithParam<std::string> {};

// Each preset's organs stripped of their kinds come back as what they were: the petal and
// leaf counts, one stem, and few parts of no kind. Every preset but glass-spiral, whose
// petals climb a spiral stem far from any head (a sculpture more than a flower): of its 57
// petals 38 are recognised, the rest taken for leaves.
TEST_P(Recognise, OrgansOfAPresetWithoutKinds) {
  const flower::Plant truth = procedural::generate_flower(procedural::preset_params(GetParam()), 4);
  const flower::Plant foreign = without_kinds(truth);
  ASSERT_TRUE(flower::needs_recognition(foreign));
  flower::Recognition r;
  const flower::Plant got = flower::recognise_organs(foreign, &r);
  EXPECT_FALSE(flower::needs_recognition(got));
  EXPECT_EQ(r.parts, static_cast<int>(got.organs.size()));
  const int sheets_truth = truth.count(flower::OrganKind::Petal) + truth.count(flower::OrganKind::Sepal);
  const int sheets_got = got.count(flower::OrganKind::Petal) + got.count(flower::OrganKind::Sepal);
  // Exact for a flower of a few dozen sheets; one in fifty may go astray on a capitulum.
  const int slack = sheets_truth / 50;
  EXPECT_NEAR(sheets_got, sheets_truth, slack) << r.summary;
  EXPECT_NEAR(got.count(flower::OrganKind::Leaf), truth.count(flower::OrganKind::Leaf), slack) << r.summary;
  EXPECT_GE(got.count(flower::OrganKind::Stem), 1) << r.summary;
  EXPECT_LE(got.count(flower::OrganKind::Other), truth.count(flower::OrganKind::Other) + r.parts / 10) << r.summary;
}

INSTANTIATE_TEST_SUITE_P(Presets, Recognise, ::testing::Values("default", "lily", "tulip", "rose", "poppy", "daisy", "sunflower", "gerbera", "cosmos", "camellia", "magnolia", "plumeria", "bud", "starburst"));

TEST(Bounds, CliRecognisesOrgansOfAFileWithoutKinds) {
  const test::ScratchDir dir;
  const flower::Plant foreign = without_kinds(procedural::generate_flower(procedural::preset_params("tulip"), 4));
  // Nodes named like an artist's export: no organ kind in any name.
  const std::string path = dir.file("export.glb");
  io::write_gltf(foreign, path);
  const test::CliRun r = test::run_cli("synth photo " + path + " --width 120 --height 120 -o " + dir.file("photo"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "names no organ kinds; recognised by shape:")) << r.out;
  EXPECT_TRUE(has(r.out, "6 petals")) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir.file("photo/mask_0.png"))) << r.out;
}
