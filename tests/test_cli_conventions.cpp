// What a new user meets first, end to end: defaults in every --help, usage errors exit 2, errors
// that name options that exist, gardens of one's own flowers, parameter groups, levels of detail
// that say what they wrote, volumes narrowed without clipping, and truth files that add up.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "core/file_io.h"
#include "core/image.h"
#include "flower/organ.h"
#include "io/gltf.h"
#include "test_util.h"
#include "volume/slice.h"
#include "volume/volume_io.h"

#include <nlohmann/json.hpp>

using namespace anthesis;

namespace {
test::CliRun run(const std::string& args) { return test::run_cli(args); }
bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST(CliConventions, EveryHelpShowsDefaults) {
  // Each option with a default shows it as "=value" (CLI11's notation).
  const struct {
    const char* command;
    const char* shows;
  } cases[] = {{"generate", "--seed UINT=1"},       {"generate", "--preset TEXT=default"}, {"solid", "=0.8"},
               {"solid", "--up TEXT:{y,z}=z"},      {"synth ct", "=0.2"},                  {"garden", "=60"},
               {"render", "--width INT:INT in [16 - 8192]=800"},                  {"validate", "--nozzle FLOAT=0.4"},    {"volume slice", "--axis TEXT=z"},
               {"eval", "=100000"}};
  for (const auto& c : cases) {
    const test::CliRun h = run(std::string(c.command) + " --help");
    EXPECT_EQ(h.status, 0) << c.command;
    EXPECT_TRUE(has(h.out, c.shows)) << c.command << " --help lacks " << c.shows << ":\n" << h.out;
  }
}

TEST(CliConventions, UsageErrorsExitTwo) {
  test::ScratchDir dir;
  for (const char* bad : {"generate --seed minus -o x.glb", "generate", "solid --up w -o x.stl", "render --width 0 a.glb -o a.png",
                          "no-such-command", "generate --no-such-flag -o x.glb"}) {
    const test::CliRun r = run(bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
  }
  EXPECT_EQ(run("--help").status, 0);
  // An output folder that does not exist is found before anything is written.
  const test::CliRun b = run("bloom --frames 4 --frame-meshes " + dir.file("nowhere") + " -o " + dir.file("b.glb"));
  EXPECT_EQ(b.status, 1);
  EXPECT_TRUE(has(b.out, "folder does not exist")) << b.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.glb")));
  // A value the library refuses is an input error: 1, with the option named.
  const test::CliRun v = run("synth ct --voxel 0.01 -o " + dir.file("ct"));
  EXPECT_EQ(v.status, 1) << v.out;
  EXPECT_TRUE(has(v.out, "raise --voxel or --max-dim")) << v.out;
}

TEST(CliConventions, ParameterGroupsAndScaleExplained) {
  const test::CliRun p = run("params petal");
  ASSERT_EQ(p.status, 0) << p.out;
  // petal and petals alike: the petal's shape, their arrangement and their colours, nothing else.
  EXPECT_TRUE(has(p.out, "petal: the shape of one petal (004 Table 1)")) << p.out;
  EXPECT_TRUE(has(p.out, "petals.open_angle"));
  EXPECT_TRUE(has(p.out, "petal_texture."));
  EXPECT_FALSE(has(p.out, "leaf.width"));
  EXPECT_EQ(run("params petals").out, p.out);
  EXPECT_TRUE(has(run("params leaves").out, "leaf.width"));
  const test::CliRun bad = run("params petl");
  EXPECT_EQ(bad.status, 1);
  EXPECT_TRUE(has(bad.out, "did you mean 'petal'")) << bad.out;
  const test::CliRun range = run("generate --set petal.width=0.9 -o /dev/null.glb");
  EXPECT_TRUE(has(range.out, "a length of 1 is flower.scale metres")) << range.out;
}

TEST(CliConventions, GardensOfOnesOwnFlowers) {
  test::ScratchDir dir;
  core::write_file_atomic(dir.file("blue.json"), std::string_view(R"({"petal_texture": {"color": [0.1, 0.2, 0.9]}})"));
  // A node a flower (--plain-nodes), named after its species, to count them by.
  const test::CliRun g = run("garden --count 1200 --plain-nodes --presets tulip --params " + dir.file("blue.json") + " --mix 1,3 --set petal.width=0.3 -o " +
                             dir.file("g.glb"));
  ASSERT_EQ(g.status, 0) << g.out;
  const std::string json = core::read_text_file(dir.file("g.glb"));  // the GLB's JSON chunk names the nodes
  EXPECT_TRUE(has(json, "blue.0")) << "a prototype of the parameter file's species";
  EXPECT_TRUE(has(json, "tulip.0"));
  int blue = 0, tulip = 0;
  const std::regex instance(R"(flower\.[0-9]+\.(blue|tulip))");
  for (std::sregex_iterator it(json.begin(), json.end(), instance), end; it != end; ++it)
    ((*it)[1] == "blue" ? blue : tulip)++;
  EXPECT_EQ(blue + tulip, 1200);
  EXPECT_GT(blue, 2 * tulip) << "weights 1:3";
  const test::CliRun w = run("garden --presets tulip,daisy --mix 1 -o " + dir.file("h.glb"));
  EXPECT_EQ(w.status, 1);
  EXPECT_TRUE(has(w.out, "--mix gives 1 weights for 2 species")) << w.out;
}

TEST(CliConventions, LevelsOfDetailSayWhatTheyWrote) {
  test::ScratchDir dir;
  const test::CliRun g = run("generate --lod 3 -o " + dir.file("f.glb"));
  ASSERT_EQ(g.status, 0) << g.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(g.out, m, std::regex(R"(f\.glb \(32 organs, [0-9]+ vertices, ([0-9]+) triangles\))"))) << g.out;
  const int full = std::stoi(m[1]);
  ASSERT_TRUE(std::regex_search(g.out, m, std::regex(R"(level 2: ([0-9]+) triangles)"))) << g.out;
  const int lod2 = std::stoi(m[1]);
  EXPECT_NEAR(static_cast<double>(lod2) / full, 0.25, 0.05);
  int counted = 0;
  for (const auto& o : io::read_gltf(dir.file("f_lod2.glb")).organs) counted += o.mesh.triangle_count();
  EXPECT_EQ(counted, lod2);
}

TEST(CliConventions, GameReadyAssetsAndLevelledGardensSayWhatTheyDraw) {
  test::ScratchDir dir;
  const test::CliRun a = run("generate --preset daisy --lod-chain --impostor --wind -o " + dir.file("a.glb"));
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_TRUE(has(a.out, ".impostor 6 triangles; MSFT_lod; wind loop of 2 s")) << a.out;
  // A reader without MSFT_lod sees the full flower, as `generate` writes it, with the wind.
  ASSERT_EQ(run("generate --preset daisy -o " + dir.file("plain.glb")).status, 0);
  const flower::Plant back = io::read_gltf(dir.file("a.glb")), plain = io::read_gltf(dir.file("plain.glb"));
  EXPECT_EQ(back.count(flower::OrganKind::Petal), plain.count(flower::OrganKind::Petal));
  int64_t tb = 0, tp = 0;
  for (const auto& o : back.organs) tb += o.mesh.triangle_count();
  for (const auto& o : plain.organs) tp += o.mesh.triangle_count();
  EXPECT_EQ(tb, tp);
  ASSERT_EQ(back.animations.size(), 1u);
  EXPECT_EQ(back.animations[0].name, "wind");
  const test::CliRun bad = run("generate --lod-chain -o " + dir.file("a.obj"));
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_TRUE(has(bad.out, "written as glTF")) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.obj")));
  const int flowers = test::cases(150, 40);
  const test::CliRun g = run("garden --count " + std::to_string(flowers) + " --variants 2 --budget-triangles 200000 -o " + dir.file("g.glb"));
  ASSERT_EQ(g.status, 0) << g.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(g.out, m, std::regex(R"(: ([0-9]+) triangles \(([0-9]+) in view; ([0-9]+) at full detail\), ([0-9]+) draw calls)"))) << g.out;
  EXPECT_LE(std::stoll(m[1]), 200000);
  EXPECT_GT(std::stoll(m[3]), 200000);
  EXPECT_LE(std::stoi(m[4]), 200);
  int64_t counted = 0;
  for (const auto& o : io::read_gltf(dir.file("g.glb")).organs) counted += o.mesh.triangle_count();
  EXPECT_EQ(counted, std::stoll(m[1]));
  const test::CliRun tight = run("garden --count 20 --variants 1 --budget-triangles 10 -o " + dir.file("h.glb"));
  EXPECT_EQ(tight.status, 1) << tight.out;
  EXPECT_TRUE(has(tight.out, "is below the")) << tight.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("h.glb")));
  EXPECT_EQ(run("garden --camera 1,2,3 -o " + dir.file("h.glb")).status, 1);
}

TEST(CliConventions, NarrowingAVolumeRescalesInsteadOfClipping) {
  test::ScratchDir dir;
  volume::Grid g;
  g.dims = {32, 4, 4};
  volume::Volume<uint16_t> v(g, 0);
  for (int64_t i = 0; i < 32; ++i)
    for (int64_t j = 0; j < 4; ++j)
      for (int64_t k = 0; k < 4; ++k) v.at(i, j, k) = static_cast<uint16_t>(i * 3653 / 31);  // 0 to 3653, like a CT
  volume::write_volume(v, dir.file("ct.nrrd"));
  const test::CliRun c = run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("u8.nrrd") + " --type uint8");
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_TRUE(has(c.out, "rescaled")) << c.out;
  const auto u8 = std::get<volume::Volume<uint8_t>>(volume::read_volume(dir.file("u8.nrrd")));
  EXPECT_EQ(u8.at(0, 0, 0), 0);
  EXPECT_EQ(u8.at(31, 0, 0), 255);  // all of 0-255 used
  for (int64_t i = 1; i < 32; ++i) EXPECT_GT(u8.at(i, 0, 0), u8.at(i - 1, 0, 0)) << "order kept at " << i;
  // A window: [1000, 2000] onto 0-255, clamped outside.
  ASSERT_EQ(run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("w.nrrd") + " --type uint8 --window 1000,2000").status, 0);
  const auto w = std::get<volume::Volume<uint8_t>>(volume::read_volume(dir.file("w.nrrd")));
  EXPECT_EQ(w.at(0, 0, 0), 0);
  EXPECT_EQ(w.at(31, 0, 0), 255);
  EXPECT_EQ(w.at(12, 0, 0), static_cast<uint8_t>(std::lround((12 * 3653 / 31 - 1000) * 255.0 / 1000.0)));
  // The old clipping on request.
  ASSERT_EQ(run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("c.nrrd") + " --type uint8 --clamp").status, 0);
  EXPECT_EQ(std::get<volume::Volume<uint8_t>>(volume::read_volume(dir.file("c.nrrd"))).at(31, 0, 0), 255);
  EXPECT_EQ(std::get<volume::Volume<uint8_t>>(volume::read_volume(dir.file("c.nrrd"))).at(1, 0, 0), 117);  // 117 fits: kept
  EXPECT_EQ(run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("x.nrrd") + " --type uint8 --window 5,5").status, 1);
}

TEST(CliConventions, CtTruthSaysWhatTheScanHolds) {
  test::ScratchDir dir;
  const test::CliRun r = run("synth ct --voxel 0.4 -o " + dir.file("ct"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto truth = nlohmann::json::parse(core::read_text_file(dir.file("ct/truth.json")));
  int labelled = 0, empty = 0;
  for (const auto& o : truth["organs"]) {
    const std::string in = o["in_scan"];
    if (o["labelled_voxels"].get<int64_t>() > 0) {
      ++labelled;
      EXPECT_NE(in, "outside") << o["name"];
    } else {
      ++empty;
    }
    EXPECT_NEAR(o["labelled_volume_mm3"].get<double>(), o["labelled_voxels"].get<double>() * 0.064, 1e-6);
    if (o["name"] == "stem.0") {
      EXPECT_EQ(in, "cropped");  // a head-only scan holds the top of the stem
      EXPECT_LT(o["labelled_volume_mm3"].get<double>(), 0.5 * o["volume_mm3"].get<double>());
    }
  }
  // The CT frame: LPS with the plant's up along superior, said by the NRRD's space directions.
  const auto ct = volume::read_volume(dir.file("ct/ct.nrrd"));
  const volume::Grid& g = volume::grid_of(ct);
  EXPECT_NEAR(g.direction(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(g.direction(2, 1), 1.0, 1e-12);   // j, the plant's up, runs superior
  EXPECT_NEAR(g.direction(1, 2), -1.0, 1e-12);  // k runs anterior
  const std::string nrrd = core::read_text_file(dir.file("ct/ct.nrrd")).substr(0, 2048);
  EXPECT_TRUE(has(nrrd, "space: left-posterior-superior")) << nrrd.substr(0, 600);
  EXPECT_TRUE(has(nrrd, "space directions: (0.4") && has(nrrd, ") (0,0,0.4") && has(nrrd, ") (0,-0.4")) << nrrd.substr(0, 600);
  // A slice across k shows the plant upright: the petals above the receptacle they rise from.
  const auto labels = volume::read_volume(dir.file("ct/labels.nrrd"));
  const volume::Section side = volume::axis_slice(labels, 2, volume::grid_of(labels).dims[2] / 2);
  double petal_row = 0, receptacle_row = 0;
  int petal_n = 0, receptacle_n = 0;
  for (int y = 0; y < side.height; ++y)
    for (int x = 0; x < side.width; ++x) {
      const int label = static_cast<int>(side.value(x, y));
      if (label <= 0) continue;
      const std::string name = truth["organs"][static_cast<size_t>(label - 1)]["name"];
      if (name.rfind("petal", 0) == 0) petal_row += y, ++petal_n;
      if (name.rfind("receptacle", 0) == 0) receptacle_row += y, ++receptacle_n;
    }
  ASSERT_GT(petal_n, 0);
  ASSERT_GT(receptacle_n, 0);
  EXPECT_LT(petal_row / petal_n, receptacle_row / receptacle_n) << "rows run down from superior: the petals are above";
  // The label volume names its labels, and a colour table lies beside it.
  const std::string header = core::read_text_file(dir.file("ct/labels.nrrd")).substr(0, 4096);
  EXPECT_TRUE(has(header, "label_1:=stem.0")) << header.substr(0, 600);
  const std::string table = core::read_text_file(dir.file("ct/labels.ctbl"));
  EXPECT_EQ(static_cast<size_t>(std::count(table.begin(), table.end(), '\n')), truth["organs"].size() + 2);
  EXPECT_TRUE(has(table, "\n1 stem.0 ")) << table;
  // The summary counts the organs that have voxels, and names those that have none.
  EXPECT_TRUE(has(r.out, std::to_string(labelled) + " of " + std::to_string(labelled + empty) + " organs labelled")) << r.out;
  if (empty > 0) {
    EXPECT_TRUE(has(r.out, "no voxels")) << r.out;
  }
  const test::CliRun s = run("synth scan -o " + dir.file("scan"));
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_TRUE(has(s.out, "parts have under 100 points")) << s.out;
}

TEST(CliConventions, AFlowerMayLackOrgansAndEditsAreOneChange) {
  test::ScratchDir dir;
  ASSERT_EQ(run("sketch --example lily --write-strokes " + dir.file("s.json") + " -o " + dir.file("s.glb")).status, 0);
  auto doc = nlohmann::json::parse(core::read_text_file(dir.file("s.json")));
  nlohmann::json kept = nlohmann::json::array();
  for (const auto& c : doc["components"])
    if (c["kind"] == "petal" || c["kind"] == "stem") kept.push_back(c);
  doc["components"] = kept;
  core::write_file_atomic(dir.file("petals.json"), doc.dump());
  const test::CliRun s = run("sketch " + dir.file("petals.json") + " -o " + dir.file("p.glb"));
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_TRUE(has(s.out, "no stamen, pistil component was drawn")) << s.out;
  const flower::Plant p = io::read_gltf(dir.file("p.glb"));
  EXPECT_EQ(p.count(flower::OrganKind::Stamen), 0);
  EXPECT_GT(p.count(flower::OrganKind::Petal), 0);
  // N=8 alone does not fit the default stem; with a taller stem it does, in either order.
  EXPECT_EQ(run("diagram --edit N=8 -o " + dir.file("d.json")).status, 1);
  for (const char* edits : {"--edit N=8 --edit Hs=0.6", "--edit Hs=0.6 --edit N=8"}) {
    const test::CliRun d = run(std::string("diagram ") + edits + " -o " + dir.file("d.json"));
    ASSERT_EQ(d.status, 0) << edits << ": " << d.out;
    EXPECT_TRUE(has(d.out, "8 flowers")) << d.out;
  }
  const test::CliRun bad = run("diagram --edit N=8 --edit Hs=0.2 -o " + dir.file("d.json"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_TRUE(has(bad.out, "each tried after the other edits too")) << bad.out;
}

TEST(CliConventions, DiagramAndSketchPngsTakeTheCameraAndAFloralDiagramIsAPlan) {
  test::ScratchDir dir;
  const test::CliRun f = run("diagram --floral --width 300 -o " + dir.file("plan.png"));
  ASSERT_EQ(f.status, 0) << f.out;
  EXPECT_TRUE(has(f.out, "the floral diagram, 300 x 300")) << f.out;
  EXPECT_EQ(core::read_image(dir.file("plan.png")).width, 300);
  const test::CliRun f3 = run("diagram --floral --render-3d --width 120 --height 90 -o " + dir.file("f3.png"));
  ASSERT_EQ(f3.status, 0) << f3.out;
  EXPECT_TRUE(has(f3.out, "organs")) << f3.out;
  EXPECT_EQ(core::read_image(dir.file("f3.png")).height, 90);
  const test::CliRun s = run("sketch --example lily --width 200 --height 100 --azimuth 90 --frame-flowers -o " + dir.file("s.png"));
  ASSERT_EQ(s.status, 0) << s.out;
  const core::Image img = core::read_image(dir.file("s.png"));
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 100);
}
