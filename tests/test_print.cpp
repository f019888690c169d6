// Printing conventions end to end: units and up axis of STL and 3MF, fitting a printer, colours
// by organ kind, the print report of validate, and a real slicer when one is installed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/shapes.h"
#include "core/wall_thickness.h"
#include "io/frame.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "test_util.h"

using namespace anthesis;

namespace {
test::CliRun run(const std::string& args) { return test::run_cli(args); }

/// A file's own numbers, no conversion: STL as written.
core::TriangleMesh raw_stl(const std::string& path) { return io::read_stl(path); }

flower::Plant default_flower() { return procedural::generate_flower(procedural::preset_params("default"), 1); }
}  // namespace

TEST(Print, FrameTurnsYUpToZUpWithoutMirroring) {
  const core::TriangleMesh m = core::box(core::Vec3(-0.5, 0, -1.5), core::Vec3(0.5, 2, 1.5));  // metres
  const io::ResolvedFrame f = io::frame_of("x.stl", {});
  EXPECT_DOUBLE_EQ(f.metres_per_unit, 0.001);
  EXPECT_EQ(f.up, io::Up::Z);
  const core::TriangleMesh out = io::to_file_frame(m, f, true);
  const core::Bounds b = out.bounds();
  EXPECT_NEAR(b.extent().x(), 1000.0, 1e-9);
  EXPECT_NEAR(b.extent().y(), 3000.0, 1e-9);  // depth was z
  EXPECT_NEAR(b.extent().z(), 2000.0, 1e-9);  // height was y
  EXPECT_DOUBLE_EQ(b.min.z(), 0.0);           // on the bed
  EXPECT_GT(out.volume(), 0.0);               // a turn, not a mirror: still outward
  EXPECT_NEAR(out.volume(), 6e9, 1e-3);
  EXPECT_EQ(io::frame_of("x.glb", {}).up, io::Up::Y);
  EXPECT_DOUBLE_EQ(io::frame_of("x.obj", {"cm", "z"}).metres_per_unit, 0.01);
  EXPECT_THROW((void)io::frame_of("x.stl", {"furlong", ""}), InputError);
  EXPECT_THROW((void)io::frame_of("x.stl", {"", "x"}), InputError);
}

TEST(Print, StlAndThreeMfOfAPlantAreMillimetresZUpOnTheBed) {
  test::ScratchDir dir;
  const flower::Plant p = default_flower();
  const core::Bounds b = p.bounds();
  io::write_plant(p, dir.file("f.stl"));
  io::write_plant(p, dir.file("f.3mf"));
  const core::Bounds raw = raw_stl(dir.file("f.stl")).bounds();
  EXPECT_NEAR(raw.extent().z(), 1000.0 * b.extent().y(), 1e-3);  // height in mm along +Z
  EXPECT_NEAR(raw.extent().x(), 1000.0 * b.extent().x(), 1e-3);
  EXPECT_NEAR(raw.min.z(), 0.0, 1e-4);
  const io::ThreeMf t = io::read_3mf(dir.file("f.3mf"));
  EXPECT_EQ(t.unit, "millimeter");
  EXPECT_NEAR(t.mesh.bounds().extent().z(), 1000.0 * b.extent().y(), 1e-3);
  EXPECT_NEAR(t.mesh.bounds().min.z(), 0.0, 1e-4);
  // Read back through the conventions: the same size in metres, +Y up, as the plant.
  for (const char* f : {"f.stl", "f.3mf"}) {
    const core::Bounds back = io::read_mesh(dir.file(f)).bounds();
    EXPECT_NEAR(back.extent().y(), b.extent().y(), 1e-6) << f;
    EXPECT_NEAR(back.extent().z(), b.extent().z(), 1e-6) << f;
  }
  // An STL in metres says so with --unit; up y keeps it as it is.
  io::write_plant(p, dir.file("m.stl"), {"m", "y"});
  EXPECT_NEAR(raw_stl(dir.file("m.stl")).bounds().extent().y(), b.extent().y(), 1e-6);
  EXPECT_NEAR(io::read_mesh(dir.file("m.stl"), true, {"m", "y"}).bounds().extent().y(), b.extent().y(), 1e-6);
  EXPECT_THROW(io::write_plant(p, dir.file("f.glb"), {"mm", ""}), InputError);  // glTF is metres
}

TEST(Print, ThreeMfCarriesOneColourPerOrganKind) {
  test::ScratchDir dir;
  const flower::Plant p = default_flower();
  io::write_plant(p, dir.file("f.3mf"));
  const io::ThreeMf t = io::read_3mf(dir.file("f.3mf"));
  std::set<std::string> kinds;
  for (const auto& o : p.organs) kinds.insert(std::string(flower::organ_kind_name(o.kind)));
  ASSERT_EQ(t.materials.names.size(), kinds.size());
  EXPECT_EQ(std::set<std::string>(t.materials.names.begin(), t.materials.names.end()), kinds);
  ASSERT_EQ(t.materials.triangle_material.size(), t.mesh.triangles.size());
  // Each triangle's material is its organ's kind.
  const std::vector<int> organ = io::organ_of_merged_triangles(p);
  for (size_t i = 0; i < organ.size(); i += 97)
    EXPECT_EQ(t.materials.names[static_cast<size_t>(t.materials.triangle_material[i])],
              flower::organ_kind_name(p.organs[static_cast<size_t>(organ[i])].kind));
  // Petals and leaves are told apart by colour.
  const auto at = [&](const char* n) { return t.materials.colours[static_cast<size_t>(std::find(t.materials.names.begin(), t.materials.names.end(), n) - t.materials.names.begin())]; };
  EXPECT_GT((at("petal") - at("leaf")).norm(), 0.2);
}

TEST(Print, WallThicknessOfASlab) {
  const core::TriangleMesh slab = core::box(core::Vec3(0, 0, 0), core::Vec3(10, 10, 2));
  const core::WallThickness w = core::wall_thickness(slab, {.samples = 4000});
  ASSERT_FALSE(w.empty());
  EXPECT_NEAR(w.thinnest(), 2.0, 1e-6);
  // The big faces (200 of 280 area units) are 2 thick; the sides 10.
  EXPECT_NEAR(w.fraction_below(2.5), 200.0 / 280.0, 0.03);
  EXPECT_NEAR(w.quantile(0.99), 10.0, 1e-6);
  EXPECT_THROW((void)core::wall_thickness(core::TriangleMesh{}), InputError);
}

TEST(Print, SolidStandsOnTheBedAndReadsBackAtItsSize) {
  test::ScratchDir dir;
  const std::string stl = dir.file("f.stl"), solid = dir.file("s.stl"), three = dir.file("s.3mf");
  ASSERT_EQ(run("generate -o " + stl).status, 0);
  const double height_mm = 1000.0 * default_flower().bounds().extent().y();
  // generate's STL and solid's STL: millimetres, +Z up, lowest point at 0.
  const core::Bounds g = raw_stl(stl).bounds();
  EXPECT_NEAR(g.extent().z(), height_mm, 1e-3);
  EXPECT_NEAR(g.min.z(), 0.0, 1e-4);
  const test::CliRun s = run("solid " + stl + " -o " + solid);  // read as mm, no warning
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_EQ(s.out.find("warning"), std::string::npos) << s.out;
  const core::Bounds sb = raw_stl(solid).bounds();
  EXPECT_NEAR(sb.min.z(), 0.0, 1e-4);
  EXPECT_NEAR(sb.extent().z(), height_mm, 0.05 * height_mm);  // walls add a little
  // validate reads it in mm and reports the print's size and walls (of the solid made from the
  // flower's own organs: one from a merged STL has organs recognised by shape, and some thinner walls).
  // (One union written twice: the 3MF is checked below.)
  ASSERT_EQ(run("solid -o " + solid + " -o " + three).status, 0);
  const test::CliRun v = run("validate --solid " + solid);
  ASSERT_EQ(v.status, 0) << v.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(v.out, m, std::regex(R"(size ([0-9.]+) x ([0-9.]+) x ([0-9.]+) mm)"))) << v.out;
  EXPECT_NEAR(std::stod(m[3]), sb.extent().z(), 0.1);
  ASSERT_TRUE(std::regex_search(v.out, m, std::regex(R"(1% of the surface under ([0-9.]+) mm, thinnest ([0-9.]+) mm, ([0-9.]+)% under)")))
      << v.out;
  EXPECT_GT(std::stod(m[1]), 0.5);  // the 0.8 mm walls, a little less where an inflated rim tapers
  EXPECT_LT(std::stod(m[1]), 0.8);
  EXPECT_LT(std::stod(m[3]), 1.0);  // under 1% of the surface thinner than the nozzle: no warning
  EXPECT_EQ(v.out.find("warning"), std::string::npos) << v.out;
  // 3MF of the solid: in colour, one material per organ kind.
  const io::ThreeMf t = io::read_3mf(three);
  EXPECT_EQ(t.materials.names.size(), 7u) << "stem receptacle pistil stamen petal sepal leaf";
  ASSERT_EQ(t.materials.triangle_material.size(), t.mesh.triangles.size());
  EXPECT_EQ(std::count(t.materials.triangle_material.begin(), t.materials.triangle_material.end(), -1), 0);
  if (test::kSanitized) return;  // two more unions of the flower for the warnings: the Release run checks them
  // At a tenth of the size the petals' walls vanish, and validate says so.
  ASSERT_EQ(run("solid --scale 0.1 --min-thickness 0.1 -o " + dir.file("small.stl")).status, 0);
  const test::CliRun thin = run("validate " + dir.file("small.stl"));
  EXPECT_NE(thin.out.find("thinner than a 0.40 mm nozzle"), std::string::npos) << thin.out;
  // Old metres STL read as mm: tiny, and the warning names the fix.
  io::write_plant(default_flower(), dir.file("metres.stl"), {"m", "y"});
  const test::CliRun w = run("solid " + dir.file("metres.stl") + " -o " + dir.file("tiny.stl"));
  EXPECT_NE(w.out.find("pass --unit m"), std::string::npos) << w.out;
}

TEST(Print, FitAndHeightScaleTheSolid) {
  test::ScratchDir dir;
  const test::CliRun f = run("solid --preset tulip --fit 60,50,40 -o " + dir.file("fit.stl"));
  ASSERT_EQ(f.status, 0) << f.out;
  const core::Bounds b = raw_stl(dir.file("fit.stl")).bounds();
  EXPECT_LE(b.extent().x(), 60.0 + 1e-3);
  EXPECT_LE(b.extent().y(), 50.0 + 1e-3);
  EXPECT_LE(b.extent().z(), 40.0 + 1e-3);
  EXPECT_GT(b.extent().maxCoeff() / 40.0, 0.99);  // the largest that fits: the tulip is tall
  EXPECT_EQ(run("validate --solid " + dir.file("fit.stl")).status, 0);
  for (const char* bad : {"--min-thickness 0", "--fit 10,10", "--fit 0,10,10", "--fit 10,10,10 --height 5", "--height 50 --scale 2"}) {
    const test::CliRun r = run(std::string("solid --preset tulip ") + bad + " -o " + dir.file("bad.stl"));
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir.file("bad.stl"))) << bad;
  }
  if (test::kSanitized) return;  // two more unions of the tulip: the Release run checks --height and the warning
  const test::CliRun h = run("solid --preset tulip --height 80 -o " + dir.file("h.3mf"));
  ASSERT_EQ(h.status, 0) << h.out;
  EXPECT_NEAR(io::read_3mf(dir.file("h.3mf")).mesh.bounds().extent().z(), 80.0, 1e-3);
  // Life size, the tulip is taller than a common printer: a warning says what to do.
  const test::CliRun big = run("solid --preset tulip -o " + dir.file("big.stl"));
  ASSERT_EQ(big.status, 0) << big.out;
  EXPECT_NE(big.out.find("pass --fit"), std::string::npos) << big.out;
}

// PrusaSlicer slices the default flower standing up, and the panicle after --fit.
TEST(Print, PrusaSlicerSlicesThemStandingUp) {
#if defined(ANTHESIS_SANITIZED)
  GTEST_SKIP() << "a third-party slicer's check: it runs with the Release tests, the solids' code is sanitized elsewhere";
#endif
  if (std::system("command -v prusa-slicer > /dev/null 2>&1") != 0) GTEST_SKIP() << "prusa-slicer is not installed";
  test::ScratchDir dir;
  ASSERT_EQ(run("solid --height 120 -o " + dir.file("f.stl") + " -o " + dir.file("f.3mf")).status, 0);
  ASSERT_EQ(run("sketch --example lily-panicle -o " + dir.file("p.glb")).status, 0);
  ASSERT_EQ(run("solid " + dir.file("p.glb") + " --fit 200,200,200 -o " + dir.file("p.3mf")).status, 0);
  for (const char* name : {"f.stl", "f.3mf", "p.3mf"}) {
    const std::string cmd = "prusa-slicer --info " + dir.file(name) + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
    pclose(pipe);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(size_z = ([0-9.]+))"))) << name << ": " << out;
    const double z = std::stod(m[1]);
    if (std::string(name) != "p.3mf") {
      EXPECT_NEAR(z, 120.0, 0.1) << name;
    }
    EXPECT_LE(z, 200.01) << name;
    EXPECT_NE(out.find("manifold = yes"), std::string::npos) << name << ": " << out;
  }
}

TEST(Print, TheVolumetricSolidIsSimplifiedWithinItsTolerance) {
  // The simplification is CGAL's edge collapse, built without the sanitizers (src/solid); the
  // volumetric path runs sanitized in Solid.VolumetricPath and Volumetric.*.
  if (test::kSanitized) GTEST_SKIP() << "the Release run checks the simplification";
  test::ScratchDir dir;
  // At 0.4 of life size: a tenth of the voxels, the same path. (At 0.2 the level set is too
  // small to be simplified within the tolerance, so the sanitizer build runs 0.4 too.)
  const std::string scale = "0.4";
  const test::CliRun r = run("solid --volumetric --scale " + scale + " -o " + dir.file("v.stl"));
  ASSERT_EQ(r.status, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(simplified from ([0-9]+) triangles: every vertex within ([0-9.e-]+) mm)"))) << r.out;
  const int before = std::stoi(m[1]);
  const double within = std::stod(m[2]);
  const core::TriangleMesh s = raw_stl(dir.file("v.stl"));
  EXPECT_LT(s.triangle_count(), before / 4) << "a level set has far more triangles than its shape needs";
  EXPECT_LE(within, 0.5 * 0.8 / 3.0 + 1e-9);  // half the default voxel (a third of the 0.8 mm wall)
  EXPECT_EQ(run("validate --solid " + dir.file("v.stl")).status, 0);
  // Not simplified when asked not to: the level set's own triangles.
  const test::CliRun full = run("solid --volumetric --scale " + scale + " --simplify-tolerance 0 -o " + dir.file("f.stl"));
  ASSERT_EQ(full.status, 0) << full.out;
  EXPECT_EQ(full.out.find("simplified"), std::string::npos);
  EXPECT_EQ(raw_stl(dir.file("f.stl")).triangle_count(), before);
}
