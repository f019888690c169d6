// End-to-end tests of the anthesis tool: run it, check its exit code, output and files.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/file_io.h"
#include "flower/organ.h"
#include "flower/session.h"
#include "core/image.h"
#include "core/shapes.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "test_util.h"
#include "volume/volume_io.h"

#include <nlohmann/json.hpp>

using namespace anthesis;

namespace {
using test::CliRun;
CliRun run(const std::string& args) { return test::run_cli(args); }
}  // namespace

TEST(Cli, VersionAndHelp) {
  const CliRun v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("anthesis 0."), std::string::npos) << v.out;
  for (const char* sub : {"generate", "render", "eval", "validate", "volume info", "volume convert", "volume slice"}) {
    const CliRun h = run(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.out.find("--"), std::string::npos) << sub;
  }
  EXPECT_NE(run("").status, 0);
  EXPECT_NE(run("bloom-everything").status, 0);
}

TEST(Cli, GenerateRenderValidateEval) {
  test::ScratchDir dir;
  const std::string glb = dir.file("f.glb"), obj = dir.file("f.obj"), stl = dir.file("f.stl"), png = dir.file("f.png");
  const CliRun g = run("generate -o " + glb + " -o " + obj + " -o " + stl + " --seed 3");
  ASSERT_EQ(g.status, 0) << g.out;
  const flower::Plant p = io::read_gltf(glb);
  EXPECT_EQ(p.organs.size(), 32u);  // the default flower: stem, receptacle, 5 sepals, 6 petals, 16 stamens, pistil, 2 leaves
  EXPECT_TRUE(std::filesystem::exists(dir.file("f.mtl")));
  EXPECT_EQ(io::read_plant(obj).organs.size(), 32u);
  const CliRun r = run("render " + glb + " -o " + png + " --width 120 --height 90 --azimuth 45 --elevation 30");
  ASSERT_EQ(r.status, 0) << r.out;
  const core::Image img = core::read_image(png);
  EXPECT_EQ(img.width, 120);
  EXPECT_EQ(img.height, 90);
  // The flower is drawn: many pixels differ from the background.
  int drawn = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) drawn += std::abs(img.pixel(x, y)[0] - img.pixel(0, 0)[0]) > 8;
  EXPECT_GT(drawn, 300);
  const CliRun e = run("eval " + glb + " " + obj + " --samples 5000");
  ASSERT_EQ(e.status, 0) << e.out;
  // Same shape (float32 GLB against 9-digit OBJ): distances at rounding level.
  const size_t at = e.out.find("\"hausdorff\": ");
  ASSERT_NE(at, std::string::npos) << e.out;
  EXPECT_LT(std::stod(e.out.substr(at + 13)), 1e-6) << e.out;
  EXPECT_NE(e.out.find("\"hausdorff_unit_cube\""), std::string::npos);
  const CliRun v = run("validate " + stl);
  EXPECT_EQ(v.status, 0) << v.out;
  EXPECT_NE(v.out.find("solid no"), std::string::npos) << v.out;  // organs overlap, petals are open sheets
  EXPECT_EQ(run("validate --solid " + stl).status, 2);
}

TEST(Cli, PresetsParamsBloomGardenAndLod) {
  test::ScratchDir dir;
  const CliRun list = run("presets");
  EXPECT_EQ(list.status, 0);
  for (const char* name : {"lily", "tulip", "rose", "daisy", "sunflower", "cosmos", "poppy", "camellia", "magnolia", "plumeria", "bud"})
    EXPECT_NE(list.out.find(name), std::string::npos) << name;
  const CliRun js = run("params --json");
  EXPECT_EQ(js.status, 0);
  EXPECT_NE(js.out.find("\"name\": \"petals.open_angle\""), std::string::npos);
  const CliRun bad = run("generate --set petal.widht=0.3 -o " + dir.file("x.glb"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("did you mean petal.width"), std::string::npos) << bad.out;
  const CliRun range = run("generate --set petal.width=0.9 -o " + dir.file("x.glb"));
  EXPECT_NE(range.out.find("petal.width = 0.9 is outside [0.05, 0.4]"), std::string::npos) << range.out;
  core::write_file_atomic(dir.file("p.json"), std::string_view(R"({"petals": {"layer_x_num": [5, 8], "open_angle": 70}})"));
  const CliRun g = run("generate --preset daisy --params " + dir.file("p.json") + " --set petal.length=0.3 --lod 3 -o " + dir.file("d.glb"));
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_EQ(io::read_gltf(dir.file("d.glb")).count(flower::OrganKind::Petal), 13);
  EXPECT_TRUE(std::filesystem::exists(dir.file("d_lod1.glb")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("d_lod2.glb")));
  EXPECT_LT(std::filesystem::file_size(dir.file("d_lod2.glb")), std::filesystem::file_size(dir.file("d.glb")));
  const CliRun b = run("bloom --preset tulip --frames 12 -o " + dir.file("b.glb"));
  ASSERT_EQ(b.status, 0) << b.out;
  EXPECT_NE(b.out.find("12 frames"), std::string::npos);
  const CliRun gd = run("garden --count 40 --presets daisy,tulip -o " + dir.file("g.glb"));
  ASSERT_EQ(gd.status, 0) << gd.out;
  EXPECT_EQ(run("garden --presets nosuch -o " + dir.file("h.glb")).status, 1);
}

TEST(Cli, ValidateACubeAndAnOpenCube) {
  test::ScratchDir dir;
  core::TriangleMesh cube = core::box(core::Vec3(0, 0, 0), core::Vec3(1, 1, 1));
  io::write_stl(cube, dir.file("cube.stl"));
  const CliRun ok = run("validate --solid " + dir.file("cube.stl"));
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("solid yes"), std::string::npos);
  cube.triangles.pop_back();
  cube.triangles.pop_back();
  io::write_stl(cube, dir.file("open.stl"));
  const CliRun bad = run("validate --solid " + dir.file("open.stl"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("not closed: 1 boundary loop (4 boundary edges)"), std::string::npos) << bad.out;
  const CliRun js = run("validate --json " + dir.file("open.stl"));
  EXPECT_EQ(js.status, 0);
  EXPECT_NE(js.out.find("\"closed\": false"), std::string::npos) << js.out;
}

TEST(Cli, BadInputGivesOneLineErrorsAndWritesNothing) {
  test::ScratchDir dir;
  core::write_file_atomic(dir.file("junk.glb"), std::string_view("this is not a model"));
  const CliRun a = run("render " + dir.file("junk.glb") + " -o " + dir.file("x.png"));
  EXPECT_EQ(a.status, 1);
  EXPECT_NE(a.out.find("anthesis: error: " + dir.file("junk.glb")), std::string::npos) << a.out;
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 1) << a.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
  const CliRun b = run("validate " + dir.file("missing.stl"));
  EXPECT_EQ(b.status, 1);
  EXPECT_NE(b.out.find("cannot open"), std::string::npos) << b.out;
  const CliRun c = run("generate -o " + dir.file("f.xyz"));
  EXPECT_EQ(c.status, 1);
  EXPECT_NE(c.out.find("unknown output type"), std::string::npos) << c.out;
  const CliRun d = run("generate --petals 40 -o " + dir.file("f.glb"));
  EXPECT_NE(d.status, 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("f.glb")));
  const CliRun e = run("generate -o " + dir.file("nofolder/f.glb"));
  EXPECT_EQ(e.status, 1);
  EXPECT_NE(e.out.find("does not exist"), std::string::npos) << e.out;
  const CliRun f = run("render " + dir.file("junk.glb") + " -o " + dir.file("x.jpg"));
  EXPECT_EQ(f.status, 1);
  // Nothing half-written is left behind in the folder.
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos);
}

TEST(Cli, SolidWritesAPrintableThreeMfAndStlInMillimetres) {
  test::ScratchDir dir;
  // One union written in two formats.
  const CliRun s = run("solid --preset tulip -o " + dir.file("tulip.3mf") + " -o " + dir.file("tulip.ply"));
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_NE(s.out.find("one solid of"), std::string::npos) << s.out;
  EXPECT_EQ(io::read_mesh(dir.file("tulip.3mf")).triangle_count(), io::read_mesh(dir.file("tulip.ply")).triangle_count());
  const CliRun v = run("validate --solid " + dir.file("tulip.3mf"));
  EXPECT_EQ(v.status, 0) << v.out;
  EXPECT_NE(v.out.find("components 1"), std::string::npos) << v.out;
  // The same flower from its GLB, at half scale, as STL: half the height.
  ASSERT_EQ(run("generate --preset tulip -o " + dir.file("tulip.glb")).status, 0);
  const CliRun h = run("solid " + dir.file("tulip.glb") + " --scale 0.5 -o " + dir.file("half.stl"));
  ASSERT_EQ(h.status, 0) << h.out;
  const core::TriangleMesh full = io::read_mesh(dir.file("tulip.3mf")), half = io::read_mesh(dir.file("half.stl"));
  // Both hold millimetres, +Z up, and read back in metres, +Y up.
  EXPECT_NEAR(half.bounds().extent().y(), 0.5 * full.bounds().extent().y(), 0.01 * half.bounds().extent().y());
  EXPECT_EQ(run("validate --solid " + dir.file("half.stl")).status, 0);
  // A bad output among good ones: refused before any work, nothing written.
  const CliRun bad = run("solid --preset tulip -o " + dir.file("ok.stl") + " -o " + dir.file("t.glb"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("a solid is written as .stl, .3mf or .ply"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("ok.stl")));
  const CliRun neg = run("solid --preset tulip --min-thickness -1 -o " + dir.file("t.stl"));
  EXPECT_NE(neg.status, 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("t.stl")));
}

TEST(Cli, DiagramBuildsEditsAndWritesDiagrams) {
  test::ScratchDir dir;
  // A preset, two gestures and an engraft, written as JSON and read back.
  const CliRun d = run("diagram --preset raceme --edit Hs=0.4 --edit Lb@2=0.09 --edit engraft@1=umbel -o " + dir.file("r.json") +
                       " -o " + dir.file("r.glb"));
  ASSERT_EQ(d.status, 0) << d.out;
  EXPECT_NE(d.out.find("raceme inflorescence (compound): 18 axes, 16 flowers"), std::string::npos) << d.out;
  const std::string json = core::read_text_file(dir.file("r.json"));
  EXPECT_NE(json.find("\"Hs\": 0.4"), std::string::npos) << json;
  const flower::Plant model = io::read_plant(dir.file("r.glb"));
  EXPECT_EQ(model.count(flower::OrganKind::Other), 16);  // a sphere a flower
  // The JSON edits further; a constraint broken by an edit is refused by name, nothing written.
  const CliRun e = run("diagram " + dir.file("r.json") + " --edit Hb=0.05 -o " + dir.file("r2.json"));
  EXPECT_EQ(e.status, 0) << e.out;
  const CliRun bad = run("diagram " + dir.file("r.json") + " --edit Hs=0.2 -o " + dir.file("bad.json"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("must be within the stem height"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.json")));
  const CliRun unk = run("diagram --preset panical -o " + dir.file("x.json"));
  EXPECT_EQ(unk.status, 1);
  EXPECT_NE(unk.out.find("did you mean 'panicle'"), std::string::npos) << unk.out;
  // A floral diagram, edited, mapped with the built-in lily's components.
  const CliRun f = run("diagram --floral --edit petal.count=5 --edit stamen.size=0.01 -o " + dir.file("f.json") + " -o " +
                       dir.file("f.glb"));
  ASSERT_EQ(f.status, 0) << f.out;
  EXPECT_NE(f.out.find("floral diagram: 2 rings, 11 elements and a pistil"), std::string::npos) << f.out;
  EXPECT_EQ(io::read_plant(dir.file("f.glb")).count(flower::OrganKind::Petal), 5);
}

TEST(Cli, SketchBuildsAFlowerFromStrokesAndItsSolid) {
  test::ScratchDir dir;
  const CliRun s = run("sketch --example lily --write-strokes " + dir.file("lily.json") + " -o " + dir.file("lily.glb"));
  ASSERT_EQ(s.status, 0) << s.out;
  const flower::Plant p = io::read_plant(dir.file("lily.glb"));
  EXPECT_EQ(p.count(flower::OrganKind::Petal), 6);
  EXPECT_EQ(p.count(flower::OrganKind::Stamen), 6);
  // The strokes file builds the same flower; the solid command takes it directly.
  const CliRun again = run("sketch " + dir.file("lily.json") + " -o " + dir.file("again.obj"));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(io::read_plant(dir.file("again.obj")).organs.size(), p.organs.size());
  const CliRun solid = run("solid " + dir.file("lily.json") + " -o " + dir.file("lily.3mf"));
  ASSERT_EQ(solid.status, 0) << solid.out;
  EXPECT_NE(solid.out.find("exact union"), std::string::npos) << solid.out;
  EXPECT_EQ(run("validate --solid " + dir.file("lily.3mf")).status, 0);
  // A broken strokes file names the field.
  core::write_file_atomic(dir.file("bad.json"), std::string(R"({"components": [{"kind": "petal", "strokes": [[[0, 0]]]}]})"));
  const CliRun bad = run("sketch " + dir.file("bad.json") + " -o " + dir.file("bad.glb"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("needs 2 strokes"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.glb")));
}

TEST(Cli, VolumeInfoConvertAndSlice) {
  test::ScratchDir dir;
  volume::Grid g;
  g.dims = {20, 16, 12};
  g.spacing = volume::Vec3(0.2, 0.25, 0.3);
  g.origin = volume::Vec3(1, 2, 3);
  volume::Volume<uint16_t> v(g, 100);
  for (int64_t k = 4; k < 8; ++k)
    for (int64_t j = 4; j < 12; ++j)
      for (int64_t i = 5; i < 15; ++i) v.at(i, j, k) = 3000;
  volume::write_volume(v, dir.file("ct.nrrd"));

  // info: dims, spacing, range; --json for scripts.
  const CliRun info = run("volume info " + dir.file("ct.nrrd"));
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_NE(info.out.find("20 x 16 x 12 voxels"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("0.2 x 0.25 x 0.3 mm"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("100 to 3000"), std::string::npos) << info.out;

  // convert to NIfTI as float, then a folder of TIFF slices; every copy reads back the same.
  ASSERT_EQ(run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("ct.nii.gz") + " --type float").status, 0);
  const auto nii = volume::read_volume(dir.file("ct.nii.gz"));
  ASSERT_EQ(volume::type_of(nii), volume::VoxelType::f32);
  EXPECT_FLOAT_EQ(std::get<volume::Volume<float>>(nii).at(10, 8, 6), 3000.0f);
  const CliRun j = run("volume info --json " + dir.file("ct.nii.gz"));
  ASSERT_EQ(j.status, 0) << j.out;
  const auto js = nlohmann::json::parse(j.out);
  EXPECT_EQ(js["dims"], nlohmann::json({20, 16, 12}));
  EXPECT_NEAR(js["spacing_mm"][2].get<double>(), 0.3, 1e-6);
  EXPECT_NEAR(js["origin_mm"][1].get<double>(), 2.0, 1e-6);
  EXPECT_EQ(js["nonzero_voxels"].get<int64_t>(), 20 * 16 * 12);
  ASSERT_EQ(run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("slices")).status, 0);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.file("slices")), {}), 12);
  EXPECT_TRUE(std::get<volume::Volume<uint16_t>>(volume::read_volume(dir.file("slices"))) == v);

  // slices as PNG: the middle z slice, a plane and the ellipsoidal section.
  const CliRun z = run("volume slice " + dir.file("ct.nrrd") + " -o " + dir.file("z.png"));
  ASSERT_EQ(z.status, 0) << z.out;
  const core::Image zi = core::read_image(dir.file("z.png"));
  EXPECT_EQ(zi.width, 20);
  EXPECT_EQ(zi.height, 16);
  EXPECT_EQ(zi.pixel(10, 8)[0], 255);  // inside the box: the top of the window
  EXPECT_EQ(zi.pixel(1, 1)[0], 0);
  ASSERT_EQ(run("volume slice " + dir.file("ct.nrrd") + " --plane 3,4,4.5 --right 1,0,0 --down 0,1,0 --size 40,30 --pitch 0.1 -o " +
                dir.file("p.png")).status, 0);
  EXPECT_EQ(core::read_image(dir.file("p.png")).width, 40);
  ASSERT_EQ(run("volume slice " + dir.file("ct.nrrd") + " --ellipsoid 3,4,4.5 --radii 1,1,1 --size 64,16 -o " + dir.file("e.png"))
                .status, 0);
  EXPECT_EQ(core::read_image(dir.file("e.png")).height, 16);

  // Errors name what is wrong and write nothing.
  const CliRun bad = run("volume convert " + dir.file("ct.nrrd") + " " + dir.file("x.nrrd") + " --type int7");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("int7"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.nrrd")));
  const CliRun idx = run("volume slice " + dir.file("ct.nrrd") + " --index 12 -o " + dir.file("q.png"));
  EXPECT_NE(idx.status, 0);
  EXPECT_NE(idx.out.find("outside [0, 11]"), std::string::npos) << idx.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("q.png")));
  EXPECT_NE(run("volume info " + dir.file("nothing.nrrd")).status, 0);
}

TEST(Cli, SynthCtWritesTheScanAndItsTruth) {
  test::ScratchDir dir;
  const std::string out = dir.file("tulip_ct");
  const CliRun r = run("synth ct --preset tulip --voxel 0.3 --contact -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"ct.nrrd", "labels.nrrd", "truth.glb", "truth.json", "session.json", "section_plane.png",
                        "section_ellipsoid.png", "section_side.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  const auto ct = volume::read_volume(out + "/ct.nrrd");
  const auto labels = volume::read_volume(out + "/labels.nrrd");
  EXPECT_TRUE(volume::grid_of(ct).same_as(volume::grid_of(labels), 1e-9));
  EXPECT_NEAR(volume::grid_of(ct).spacing[0], 0.3, 1e-9);
  const auto truth = nlohmann::json::parse(core::read_text_file(out + "/truth.json"));
  // Every organ of the truth model has a label.
  const flower::Plant model = io::read_plant(out + "/truth.glb");
  EXPECT_EQ(truth["organs"].size(), model.organs.size());
  int64_t labelled = 0;
  for (const auto& o : truth["organs"]) labelled += o["labelled_voxels"].get<int64_t>();
  const auto& lv = std::get<volume::Volume<uint16_t>>(labels);
  int64_t nonzero = 0;
  for (uint16_t l : lv.data) nonzero += l ? 1 : 0;
  EXPECT_EQ(labelled, nonzero);
  EXPECT_TRUE(truth["contact"].get<bool>());
  const auto session = nlohmann::json::parse(core::read_text_file(out + "/session.json"));
  EXPECT_EQ(session["petals"].size(), 6u);
  // ct fit rebuilds the organs the session guides, with a label volume and a report; at 0.3 mm
  // some filaments break apart in the threshold, and their paths bridge the gaps.
#if !defined(ANTHESIS_SANITIZED)  // a minute there; the CT code runs sanitized in test_ct (CtShaft, CtHead, CtSheet)
  auto session_used = session;
  core::write_file_atomic(out + "/used.json", session_used.dump());
  const CliRun fit = run("ct fit --session " + out + "/used.json -o " + dir.file("fit.glb") + " --labels " + dir.file("fit.nrrd") +
                         " --report " + dir.file("fit.json") + " --score " + out + "/truth.json");
  ASSERT_EQ(fit.status, 0) << fit.out;
  const auto report = nlohmann::json::parse(core::read_text_file(dir.file("fit.json")));
  EXPECT_EQ(report["organs"].size(), 1 + session_used["pistils"].size() + session_used["stamens"].size() + session_used["petals"].size())
      << "the receptacle, every shaft and every petal";
  const flower::Plant fitted = io::read_plant(dir.file("fit.glb"));
  EXPECT_EQ(fitted.organs.size(), report["organs"].size());
  EXPECT_EQ(fitted.count(flower::OrganKind::Stamen), static_cast<int>(session_used["stamens"].size()));
  EXPECT_EQ(fitted.count(flower::OrganKind::Petal), static_cast<int>(session_used["petals"].size()));
  for (const auto& o : report["organs"])
    if (o["kind"] == "petal") {
      EXPECT_GT(o["mean_thickness_mm"].get<double>(), 0.3) << o["name"];
    }
  EXPECT_TRUE(volume::grid_of(volume::read_volume(dir.file("fit.nrrd"))).same_as(volume::grid_of(ct), 1e-9));
  for (const auto& o : report["organs"]) EXPECT_GT(o["voxels"].get<int64_t>(), 0) << o["name"];
  // Scored against the truth: every petal found, none merged.
  EXPECT_EQ(report["segmentation"]["sheets"].get<int>(), 6);
  EXPECT_EQ(report["segmentation"]["found"].get<int>(), 6);
  EXPECT_EQ(report["segmentation"]["merged"].get<int>(), 0);
  EXPECT_NE(fit.out.find("ct fit: 6 sheets, 6 found, 0 merged"), std::string::npos) << fit.out;
  // The iso-surface baseline on the same scan merges the pressed petals.
  const CliRun iso = run("ct baseline --session " + out + "/used.json --method iso -o " + dir.file("iso.glb") + " --labels " +
                         dir.file("iso.nrrd") + " --report " + dir.file("iso.json") + " --score " + out + "/truth.json");
  ASSERT_EQ(iso.status, 0) << iso.out;
  const auto iso_report = nlohmann::json::parse(core::read_text_file(dir.file("iso.json")));
  EXPECT_EQ(iso_report["format"], "anthesis-ct-baseline");
  EXPECT_EQ(iso_report["method"], "iso");
  EXPECT_GE(iso_report["segmentation"]["merged"].get<int>(), 4);
  EXPECT_EQ(io::read_plant(dir.file("iso.glb")).organs.size(), iso_report["segments"].size());
  EXPECT_TRUE(volume::grid_of(volume::read_volume(dir.file("iso.nrrd"))).same_as(volume::grid_of(ct), 1e-9));
  const CliRun unknown = run("ct baseline --session " + out + "/used.json --method watershed -o " + dir.file("ws.glb"));
  EXPECT_EQ(unknown.status, 1);
  EXPECT_NE(unknown.out.find("--method watershed"), std::string::npos) << unknown.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("ws.glb")));
  // ct auto finds a session from the volume alone; the session it writes names the volume from
  // its own folder, and ct fit fits it: every petal found.
  std::filesystem::create_directories(dir.file("found"));
  const CliRun au = run("ct auto " + out + "/ct.nrrd --write-session " + dir.file("found/auto.json") + " --report " + dir.file("auto_report.json"));
  ASSERT_EQ(au.status, 0) << au.out;
  const auto auto_report = nlohmann::json::parse(core::read_text_file(dir.file("auto_report.json")));
  EXPECT_EQ(auto_report["format"], "anthesis-ct-auto");
  EXPECT_FALSE(auto_report.contains("fit")) << "nothing asked it to fit";
  for (const auto& o : auto_report["found"]) {
    EXPECT_GE(o["confidence"].get<double>(), 0.0);
    EXPECT_LE(o["confidence"].get<double>(), 1.0);
    EXPECT_FALSE(o["basis"].get<std::string>().empty());
  }
  const flower::CtSession found = flower::read_ct_session(dir.file("found/auto.json"));
  EXPECT_EQ(found.volume.substr(0, 3), "../");
  EXPECT_GE(found.petals.size(), 6u);
  EXPECT_FALSE(found.pistils.empty());
  const CliRun refit = run("ct fit --session " + dir.file("found/auto.json") + " -o " + dir.file("refit.glb") + " --report " + dir.file("refit.json") +
                           " --score " + out + "/truth.json");
  ASSERT_EQ(refit.status, 0) << refit.out;
  const auto refit_report = nlohmann::json::parse(core::read_text_file(dir.file("refit.json")));
  EXPECT_EQ(refit_report["organs"].size(), 2 + found.pistils.size() + found.stamens.size() + found.petals.size())
      << "the stem, the receptacle and every organ found";
  EXPECT_EQ(refit_report["segmentation"]["found"].get<int>(), 6) << "every petal, at 0.3 mm";
  EXPECT_LE(refit_report["segmentation"]["merged"].get<int>(), 1);
  const CliRun nothing = run("ct auto " + out + "/ct.nrrd");
  EXPECT_EQ(nothing.status, 1);
  EXPECT_NE(nothing.out.find("--write-session"), std::string::npos) << nothing.out;
  // A session point outside the volume: named, nothing written.
  auto moved = session;
  moved["pistils"][0]["control_points"][0] = {1e4, 0, 0};
  core::write_file_atomic(out + "/moved.json", moved.dump());
  const CliRun off = run("ct fit --session " + out + "/moved.json -o " + dir.file("off.glb"));
  EXPECT_EQ(off.status, 1);
  EXPECT_NE(off.out.find("session.pistils[0].control_points[0]"), std::string::npos) << off.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("off.glb")));
#endif
  // Bad input: a file where the folder should be, and nothing written.
  core::write_file_atomic(dir.file("file"), std::string("x"));
  const CliRun bad = run("synth ct --preset tulip -o " + dir.file("file"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("not a folder"), std::string::npos) << bad.out;
  EXPECT_NE(run("synth ct --preset tulip --voxel 0 -o " + dir.file("x")).status, 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x")));
  // A scan that fails (a grid too fine) leaves no folder, and an earlier run's stays whole.
  const CliRun fine = run("synth ct --preset tulip --voxel 0.01 -o " + out);
  EXPECT_NE(fine.status, 0);
  EXPECT_NE(fine.out.find("max_dim"), std::string::npos) << fine.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/ct.nrrd"));
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST(Cli, SynthPhotoWritesThePhotoMasksAndTruth) {
  test::ScratchDir dir;
  const std::string out = dir.file("photo");
  const CliRun r = run("synth photo --preset tulip --width 200 --height 160 --elevation 70 --clutter -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto truth = nlohmann::json::parse(core::read_text_file(out + "/truth.json"));
  EXPECT_EQ(truth["width"], 200);
  EXPECT_EQ(truth["camera"]["projection"], "orthographic");
  ASSERT_EQ(truth["petals"].size(), 6u);
  for (const auto& p : truth["petals"]) {
    const core::Image m = core::read_image(out + "/" + p["mask"].get<std::string>());
    int white = 0;
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) white += m.pixel(x, y)[0] == 255;
    EXPECT_EQ(white, p["visible_pixels"].get<int>()) << p["name"];
  }
  const core::Image photo = core::read_image(out + "/photo.png");
  EXPECT_EQ(photo.width, 200);
  EXPECT_EQ(photo.height, 160);
  EXPECT_NE(run("synth photo --preset tulip --elevation 95 -o " + dir.file("bad")).status, 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad")));
}

TEST(Cli, SynthScanWritesPointCloudsAndPlacements) {
  test::ScratchDir dir;
  const std::string out = dir.file("scan");
  const CliRun r = run("synth scan --preset tulip --spacing 1 -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto truth = nlohmann::json::parse(core::read_text_file(out + "/truth.json"));
  ASSERT_EQ(truth["parts"].size(), 15u);
  const core::TriangleMesh ref = io::read_ply(out + "/reference.ply");
  EXPECT_EQ(ref.positions.size(), truth["reference"]["points"].get<size_t>());
  EXPECT_EQ(ref.normals.size(), ref.positions.size());
  EXPECT_TRUE(ref.triangles.empty());
  for (const auto& p : truth["parts"]) {
    const core::TriangleMesh pts = io::read_ply(out + "/" + p["scan"].get<std::string>());
    EXPECT_EQ(pts.positions.size(), p["points"].get<size_t>()) << p["name"];
    EXPECT_LE(p["placement_angle_deg"].get<double>(), 15.0);
    EXPECT_LE(p["placement_offset_mm"].get<double>(), 8.0);
  }
}
