// The studio's server in-process on a free port, driven by an HTTP client: its API answers with
// real numbers, it serves nothing outside its data folders, and a bounded fuzz of malformed
// requests gets 4xx answers while the server stays up.
#include "core/image.h"  // Eigen before httplib (see apps/studio/api.h)

#include <httplib.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "core/base64.h"
#include "core/error.h"
#include "data_folders.h"
#include "flower/session.h"
#include "jobs.h"
#include "io/gltf.h"
#include "procedural/assembly.h"
#include "procedural/params.h"
#include "server.h"
#include "volume/volume_io.h"
#include "test_util.h"

using namespace anthesis;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// A studio on a free port of 127.0.0.1 with a data folder holding one file and a link out.
class StudioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.path() / "web");
    std::ofstream(dir_.path() / "web/index.html") << "<!doctype html><title>studio</title>";
    fs::create_directories(dir_.path() / "data/sub");
    std::ofstream(dir_.path() / "data/sub/params.json") << R"({"petal": {"width": 0.3}})";
    std::ofstream(dir_.path() / "secret.txt") << "outside the data folder";
    fs::create_symlink(dir_.path() / "secret.txt", dir_.path() / "data/link-out.txt");
    fs::create_directory_symlink(dir_.path(), dir_.path() / "data/dir-out");
    studio::StudioOptions o;
    o.port = 0;
    o.data = {(dir_.path() / "data").string()};
    o.work = (dir_.path() / "work").string();
    o.web = (dir_.path() / "web").string();
    o.max_body = 256 * 1024;
    studio_ = std::make_unique<studio::Studio>(o);
    port_ = studio_->bind();
    thread_ = std::thread([this] { studio_->run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(120, 0);
    for (int i = 0; i < 100 && !client_->Get("/api/info"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  void TearDown() override {
    studio_->stop();
    thread_.join();
  }
  httplib::Result post(const std::string& path, const json& body) { return client_->Post(path.c_str(), body.dump(), "application/json"); }
  static json body(const httplib::Result& r) { return json::parse(r->body); }

  test::ScratchDir dir_;
  std::unique_ptr<studio::Studio> studio_;
  int port_ = 0;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

/// Percent-encodes every byte but letters, digits and "-_.~".
std::string url_encode(const std::string& s) {
  std::string out;
  for (const unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

int triangles_of(const flower::Plant& p) {
  int n = 0;
  for (const flower::Organ& o : p.organs) n += o.mesh.triangle_count();
  return n;
}

}  // namespace

TEST(StudioHost, LoopbackAddressesAreKnown) {
  EXPECT_TRUE(studio::is_loopback("127.0.0.1"));
  EXPECT_TRUE(studio::is_loopback("127.3.2.1"));
  EXPECT_TRUE(studio::is_loopback("::1"));
  EXPECT_TRUE(studio::is_loopback("localhost"));
  EXPECT_FALSE(studio::is_loopback("0.0.0.0"));
  EXPECT_FALSE(studio::is_loopback("192.168.1.4"));
  EXPECT_FALSE(studio::is_loopback("example.org"));
}

TEST(StudioHost, AStudioWithoutItsFrontEndOrWithAMissingFolderRefusesToStart) {
  test::ScratchDir dir;
  studio::StudioOptions o;
  o.web = dir.file("no-web");
  EXPECT_THROW(studio::Studio{o}, InputError);
  fs::create_directories(dir.path() / "web");
  std::ofstream(dir.path() / "web/index.html") << "x";
  o.web = dir.file("web");
  o.data = {dir.file("missing")};
  try {
    studio::Studio s(o);
    FAIL() << "a missing data folder was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST_F(StudioTest, SchemaAndPresetsAreTheEnginesOwn) {
  const auto r = client_->Get("/api/schema");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  size_t params = 0;
  const json schema = body(r);
  for (const json& g : schema["groups"]) params += g["params"].size();
  EXPECT_EQ(params, procedural::parameter_schema().size());
  const auto p = client_->Get("/api/presets/lily");
  ASSERT_EQ(p->status, 200);
  EXPECT_EQ(body(p)["name"], "lily");
  EXPECT_EQ(client_->Get("/api/presets/no-such-flower")->status, 400);
  EXPECT_EQ(client_->Get("/")->status, 200);
}

TEST_F(StudioTest, AFlowerArrivesAsGlbWithItsCountsAndFollowsItsParameters) {
  const auto r = post("/api/flower", {{"params", json::object()}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  ASSERT_GT(r->body.size(), 1000u);
  EXPECT_EQ(r->body.substr(0, 4), "glTF");
  const flower::Plant expected = procedural::generate_flower(procedural::ParamSet());
  EXPECT_EQ(std::stoi(r->get_header_value("X-Anthesis-Triangles")), triangles_of(expected));
  const flower::Plant got = io::gltf_from_bytes(std::vector<uint8_t>(r->body.begin(), r->body.end()));
  EXPECT_EQ(got.organs.size(), expected.organs.size());
  EXPECT_EQ(triangles_of(got), triangles_of(expected));
  // The same request again: textures come from the cache, the bytes are the same.
  EXPECT_EQ(post("/api/flower", {{"params", json::object()}})->body, r->body);
  // More petals in the first layer: more triangles.
  const auto more = post("/api/flower", {{"params", {{"petals.layer_x_num", {6, 3, 5, 8, 13}}}}});
  ASSERT_EQ(more->status, 200);
  EXPECT_GT(std::stoi(more->get_header_value("X-Anthesis-Triangles")), triangles_of(expected));
  // A bloom carries its animation.
  const auto bloom = post("/api/bloom", {{"frames", 10}});
  ASSERT_EQ(bloom->status, 200);
  const flower::Plant b = io::gltf_from_bytes(std::vector<uint8_t>(bloom->body.begin(), bloom->body.end()));
  EXPECT_FALSE(b.animations.empty());
}

TEST_F(StudioTest, BadParametersAreRefusedByName) {
  const auto r = post("/api/flower", {{"params", {{"petal.width", 9}}}});
  ASSERT_EQ(r->status, 400);
  EXPECT_NE(body(r)["error"].get<std::string>().find("petal.width"), std::string::npos);
  const auto typo = post("/api/flower", {{"params", {{"petal.widht", 0.2}}}});
  ASSERT_EQ(typo->status, 400);
  EXPECT_NE(body(typo)["error"].get<std::string>().find("petal.width"), std::string::npos);  // did you mean
  EXPECT_EQ(post("/api/flower", {{"seed", "seven"}})->status, 400);
  EXPECT_EQ(post("/api/flower", {{"params", 3}})->status, 400);
  EXPECT_EQ(post("/api/garden", {{"count", 100000}})->status, 400);
  EXPECT_EQ(post("/api/garden", {{"presets", {"tulip", "nope"}}})->status, 400);
}

TEST_F(StudioTest, OnlyFilesInsideTheDataFoldersAreServed) {
  const auto ok = client_->Get("/api/files/raw?path=data/sub/params.json");
  ASSERT_EQ(ok->status, 200);
  EXPECT_EQ(ok->body, R"({"petal": {"width": 0.3}})");
  for (const char* p : {"data/../secret.txt", "data/sub/../../secret.txt", "/etc/passwd", "data/link-out.txt",
                        "data/dir-out/secret.txt", "uploads/../data/sub/params.json"}) {
    const auto r = client_->Get(("/api/files/raw?path=" + url_encode(p)).c_str());
    ASSERT_TRUE(r) << p;
    EXPECT_EQ(r->status, 403) << p << ": " << r->body;
    EXPECT_EQ(r->body.find("outside the data folder"), std::string::npos) << p;
  }
  EXPECT_EQ(client_->Get("/api/files/raw?path=data/nothing.json")->status, 404);
  EXPECT_EQ(client_->Get("/api/files/raw?path=elsewhere/x")->status, 404);
  EXPECT_EQ(client_->Get("/api/files/raw?path=data%2Fsub%00x")->status, 400);
  EXPECT_EQ(client_->Get("/api/files/raw")->status, 400);
  // The listing leaves out the links that lead out.
  const auto list = client_->Get("/api/files?path=data");
  ASSERT_EQ(list->status, 200);
  std::vector<std::string> names;
  const json listing = body(list);
  for (const json& e : listing["entries"]) names.push_back(e["name"]);
  EXPECT_EQ(names, std::vector<std::string>{"sub"});
  // Parameter files load through the schema.
  const auto params = client_->Get("/api/params/load?path=data/sub/params.json");
  ASSERT_EQ(params->status, 200);
  EXPECT_DOUBLE_EQ(body(params)["params"]["petal"]["width"].get<double>(), 0.3);
}

TEST_F(StudioTest, UploadsGoIntoTheStudiosOwnAreaAndAreBounded) {
  const auto up = client_->Post("/api/files/upload?name=mine.json", R"({"a": 1})", "application/json");
  ASSERT_EQ(up->status, 201);
  EXPECT_TRUE(fs::is_regular_file(dir_.path() / "work/mine.json"));
  EXPECT_EQ(client_->Get("/api/files/raw?path=uploads/mine.json")->body, R"({"a": 1})");
  EXPECT_EQ(client_->Post("/api/files/upload?name=..%2Fescape.json", "x", "text/plain")->status, 403);
  EXPECT_EQ(client_->Post("/api/files/upload?name=a%2Fb.json", "x", "text/plain")->status, 400);
  EXPECT_FALSE(fs::exists(dir_.path() / "escape.json"));
  // A body over --max-body (256 KiB here) is refused, and the server goes on.
  const std::string huge(300 * 1024, 'x');
  const auto big = client_->Post("/api/files/upload?name=big.bin", huge, "application/octet-stream");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_FALSE(fs::exists(dir_.path() / "work/big.bin"));
  EXPECT_EQ(client_->Get("/api/info")->status, 200);
  // Saved parameters are checked first: a bad one writes nothing.
  EXPECT_EQ(client_->Post("/api/params/save?name=bad.json", R"({"petal.width": 99})", "application/json")->status, 400);
  EXPECT_FALSE(fs::exists(dir_.path() / "work/bad.json"));
  EXPECT_EQ(client_->Post("/api/params/save?name=good", R"({"petal.width": 0.2})", "application/json")->status, 201);
  EXPECT_TRUE(fs::exists(dir_.path() / "work/good.json"));
}

TEST_F(StudioTest, ExportsLandInTheUploadArea) {
  const auto r = post("/api/export", {{"format", "stl"}, {"name", "my flower!"}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body(r)["main"], "uploads/myflower.stl");
  const fs::path stl = dir_.path() / "work/myflower.stl";
  ASSERT_TRUE(fs::is_regular_file(stl));
  const flower::Plant p = procedural::generate_flower(procedural::ParamSet());
  EXPECT_EQ(fs::file_size(stl), 84u + 50u * static_cast<uint64_t>(triangles_of(p)));  // binary STL
  const auto obj = post("/api/export", {{"format", "obj"}});
  ASSERT_EQ(obj->status, 200);
  EXPECT_GE(body(obj)["files"].size(), 2u);  // the OBJ, its MTL (and textures)
  EXPECT_EQ(post("/api/export", {{"format", "docx"}})->status, 400);
}

TEST_F(StudioTest, ASolidJobStreamsItsStateAndCanBeCancelled) {
  const auto start = post("/api/jobs/solid", {{"format", "3mf"}});
  ASSERT_EQ(start->status, 202) << start->body;
  const std::string id = body(start)["id"];
  EXPECT_EQ(client_->Post(("/api/jobs/" + id + "/cancel").c_str(), "", "application/json")->status, 202);
  // The event stream ends with the job's last state.
  std::string events;
  const auto stream = client_->Get(("/api/jobs/" + id + "/events").c_str(), [&](const char* data, size_t n) {
    events.append(data, n);
    return true;
  });
  ASSERT_TRUE(stream);
  EXPECT_NE(events.find("\"state\":\"cancelled\""), std::string::npos) << events;
  EXPECT_EQ(body(client_->Get(("/api/jobs/" + id).c_str()))["state"], "cancelled");
  EXPECT_EQ(client_->Get(("/api/jobs/" + id + "/result").c_str())->status, 409);
  EXPECT_FALSE(fs::exists(dir_.path() / "work/flower-solid.3mf"));
  EXPECT_EQ(client_->Get("/api/jobs/999999")->status, 404);
}

TEST_F(StudioTest, DiagramEditsNameTheDerivedType) {
  const auto raceme = post("/api/structure/inflorescence", {{"name", "raceme"}});
  ASSERT_EQ(raceme->status, 200);
  EXPECT_EQ(body(raceme)["type"], "raceme");
  EXPECT_EQ(body(raceme)["flowers"].size(), 7u);
  const auto spike = post("/api/structure/inflorescence", {{"name", "raceme"}, {"edits", {"Lb=0"}}});
  EXPECT_EQ(body(spike)["type"], "spike");
  const auto grafted = post("/api/structure/inflorescence", {{"name", "raceme"}, {"edits", {"engraft@2=umbel"}}});
  EXPECT_EQ(body(grafted)["type"], "raceme-of-umbels");
  EXPECT_GT(body(grafted)["flowers"].size(), 7u);
  const auto bad = post("/api/structure/inflorescence", {{"name", "raceme"}, {"edits", {"Hb=-1"}}});
  EXPECT_EQ(bad->status, 400);
  const auto floral = post("/api/structure/floral", {{"edits", {"ring0.count=5"}}});
  ASSERT_EQ(floral->status, 200) << floral->body;
  int petals = 0;
  const json plan = body(floral);
  for (const json& s : plan["sites"]) petals += s["kind"] == "petal";
  EXPECT_EQ(petals, 5);
  EXPECT_GT(body(floral)["glb"].get<std::string>().size(), 1000u);
}

TEST_F(StudioTest, TwoStrokesMakeAPetal) {
  json left = json::array(), right = json::array();
  for (int i = 0; i <= 20; ++i) {
    const double t = i / 20.0, w = 12.0 * std::sin(3.14159 * t);
    left.push_back({-w, 40.0 * t});
    right.push_back({w, 40.0 * t});
  }
  const auto r = post("/api/structure/component", {{"kind", "petal"}, {"strokes", {left, right}}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_GT(std::stoi(r->get_header_value("X-Anthesis-Triangles")), 50);
  EXPECT_NEAR(std::stod(r->get_header_value("X-Anthesis-Length-Mm")), 40.0, 4.0);
  const flower::Plant p = io::gltf_from_bytes(std::vector<uint8_t>(r->body.begin(), r->body.end()));
  ASSERT_EQ(p.organs.size(), 1u);
  EXPECT_EQ(p.organs[0].kind, flower::OrganKind::Petal);
  EXPECT_EQ(post("/api/structure/component", {{"kind", "petal"}, {"strokes", {{{0, 0}}}}})->status, 400);
  EXPECT_EQ(post("/api/structure/component", {{"kind", "wing"}, {"strokes", {left, right}}})->status, 400);
}

// The CT panel's routes on a tube of 40 slices (a stem, 0.2 mm voxels) with a session beside it:
// the volume's grid and its session file, sections as PNG with the point of every pixel, and
// the session fitted as a job whose result is the stem and receptacle as GLB.
TEST_F(StudioTest, ACtVolumeOpensSectionsAndFitsItsSession) {
  volume::Volume<uint8_t> v;
  v.grid.dims = {32, 32, 40};
  v.grid.spacing = core::Vec3::Constant(0.2);
  v.data.assign(static_cast<size_t>(v.grid.voxel_count()), 20);
  for (int64_t k = 2; k < 38; ++k)
    for (int64_t j = 0; j < 32; ++j)
      for (int64_t i = 0; i < 32; ++i)
        if (std::hypot(i - 16.0, j - 16.0) < 4.5) v.at(i, j, k) = 200;
  fs::create_directories(dir_.path() / "data/ct");
  volume::write_volume(volume::AnyVolume(v), (dir_.path() / "data/ct/tube.nrrd").string());
  flower::CtSession session;
  session.voxel_mm = 0.2;
  session.threshold = 100;
  session.stem.control_points = {core::Vec3(3.2, 3.2, 1.0), core::Vec3(3.2, 3.2, 4.0), core::Vec3(3.2, 3.2, 7.0)};
  flower::write_ct_session(session, (dir_.path() / "data/ct/session.json").string());

  const auto open = post("/api/ct/open", {{"path", "data/ct/tube.nrrd"}});
  ASSERT_EQ(open->status, 200) << open->body;
  const json info = body(open);
  EXPECT_EQ(info["dims"], json::array({32, 32, 40}));
  EXPECT_DOUBLE_EQ(info["spacing"][0].get<double>(), 0.2);
  EXPECT_EQ(info["min"].get<double>(), 20.0);
  EXPECT_EQ(info["max"].get<double>(), 200.0);
  EXPECT_EQ(info["session"], "data/ct/session.json");

  // An axial slice: 32 x 32 pixels, a pixel a voxel, the steps 0.2 mm along i and j.
  const auto slice = post("/api/ct/section", {{"path", "data/ct/tube.nrrd"}, {"axis", 2}, {"index", 20}});
  ASSERT_EQ(slice->status, 200) << slice->body;
  const json s = body(slice);
  EXPECT_EQ(s["width"], 32);
  EXPECT_EQ(s["height"], 32);
  const std::vector<uint8_t> png = core::base64_decode(s["png"].get<std::string>());
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_NEAR(s["origin"][2].get<double>(), 4.0, 1e-9);
  EXPECT_NEAR(std::hypot(s["right"][0].get<double>(), s["right"][1].get<double>()), 0.2, 1e-9);
  const auto point = post("/api/ct/point", {{"path", "data/ct/tube.nrrd"}, {"axis", 2}, {"index", 20}, {"x", 16}, {"y", 16}});
  ASSERT_EQ(point->status, 200) << point->body;
  EXPECT_NEAR(body(point)["point"][2].get<double>(), 4.0, 1e-9);
  EXPECT_EQ(body(point)["value"].get<double>(), 200.0) << "the tube's centre";
  const auto plane = post("/api/ct/section", {{"path", "data/ct/tube.nrrd"},
                                              {"plane", {{"center", {3.2, 3.2, 4}}, {"right", {1, 0, 0}}, {"down", {0, 0, -1}}, {"width", 64}, {"height", 48}, {"pitch", 0.1}}}});
  ASSERT_EQ(plane->status, 200) << plane->body;
  EXPECT_EQ(body(plane)["width"], 64);
  EXPECT_NEAR(body(plane)["down"][2].get<double>(), -0.1, 1e-9);

  // The session as a job: the stem and the receptacle it ends in.
  const auto start = post("/api/jobs/ct-fit", {{"path", "data/ct/tube.nrrd"}, {"session", json::parse(flower::ct_session_to_json(session))}});
  ASSERT_EQ(start->status, 202) << start->body;
  const std::string id = body(start)["id"];
  json state;
  for (int i = 0; i < 600; ++i) {
    state = body(client_->Get(("/api/jobs/" + id).c_str()));
    if (state["state"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(state["state"], "done") << state.dump();
  const auto result = client_->Get(("/api/jobs/" + id + "/result").c_str());
  ASSERT_EQ(result->status, 200);
  const flower::Plant fitted = io::gltf_from_bytes(std::vector<uint8_t>(result->body.begin(), result->body.end()));
  EXPECT_EQ(fitted.count(flower::OrganKind::Stem), 1);
  EXPECT_EQ(fitted.count(flower::OrganKind::Receptacle), 1);
  EXPECT_GT(triangles_of(fitted), 100);

  // The auto mode as a job, on a stalk standing on the volume's floor: the session it finds (a
  // stem up the stalk's axis), each organ's confidence, and the flower fitted from it.
  for (int64_t k = 0; k < 2; ++k)
    for (int64_t j = 0; j < 32; ++j)
      for (int64_t i = 0; i < 32; ++i)
        if (std::hypot(i - 16.0, j - 16.0) < 4.5) v.at(i, j, k) = 200;
  volume::write_volume(volume::AnyVolume(v), (dir_.path() / "data/ct/stalk.nrrd").string());
  const auto auto_start = post("/api/jobs/ct-auto", {{"path", "data/ct/stalk.nrrd"}});
  ASSERT_EQ(auto_start->status, 202) << auto_start->body;
  const std::string auto_id = body(auto_start)["id"];
  for (int i = 0; i < 600; ++i) {
    state = body(client_->Get(("/api/jobs/" + auto_id).c_str()));
    if (state["state"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(state["state"], "done") << state.dump();
  const auto auto_result = client_->Get(("/api/jobs/" + auto_id + "/result").c_str());
  ASSERT_EQ(auto_result->status, 200);
  const json found = json::parse(auto_result->body);
  const flower::CtSession found_session = flower::ct_session_from_json(found["session"].dump());
  EXPECT_EQ(found_session.volume, "stalk.nrrd");
  ASSERT_GE(found_session.stem.control_points.size(), 2u);
  for (const core::Vec3& p : found_session.stem.control_points) {
    EXPECT_NEAR(p.x(), 3.2, 0.15) << "on the stalk's axis";
    EXPECT_NEAR(p.y(), 3.2, 0.15);
  }
  ASSERT_FALSE(found["found"].empty());
  EXPECT_EQ(found["found"][0]["kind"], "stem");
  const flower::Plant auto_plant = io::gltf_from_bytes(core::base64_decode(found["glb"].get<std::string>()));
  EXPECT_EQ(auto_plant.count(flower::OrganKind::Stem), 1);
  EXPECT_EQ(post("/api/jobs/ct-auto", {{"path", "data/ct/none.nrrd"}})->status, 404);

  // Refused by name: outside the folders, no session, a bad axis, a point off the section.
  EXPECT_EQ(post("/api/ct/open", {{"path", "data/../secret.txt"}})->status, 403);
  EXPECT_EQ(post("/api/ct/open", {{"path", "data/sub/missing.nrrd"}})->status, 404);
  EXPECT_EQ(post("/api/jobs/ct-fit", {{"path", "data/ct/tube.nrrd"}})->status, 400);
  EXPECT_EQ(post("/api/ct/section", {{"path", "data/ct/tube.nrrd"}, {"axis", 5}})->status, 400);
  EXPECT_EQ(post("/api/ct/point", {{"path", "data/ct/tube.nrrd"}, {"axis", 2}, {"x", 99}, {"y", 0}})->status, 400);
}

TEST_F(StudioTest, PhotoPanelFitsAPhotoOfADataFolder) {
  // A drawn flower: six elliptic petals round a yellow disc on a plain background.
  core::Image im(240, 220, core::Vec4(0.92, 0.93, 0.9, 1));
  const core::Vec2 o(120.5, 110.5);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const core::Vec2 d = core::Vec2(x + 0.5, y + 0.5) - o;
      if (d.norm() < 13) {
        im.set(x, y, core::Vec4(0.95, 0.8, 0.1, 1));
        continue;
      }
      for (int k = 0; k < 6; ++k) {
        const double a = 2 * M_PI * k / 6 + 0.2;
        const double along = d.dot(core::Vec2(std::cos(a), std::sin(a))) - 45, across = d.dot(core::Vec2(-std::sin(a), std::cos(a)));
        if (along * along / (45.0 * 45.0) + across * across / (26.0 * 26.0) <= 1.0) {
          im.set(x, y, core::Vec4(0.8, 0.15, 0.3, 1));
          break;
        }
      }
    }
  std::filesystem::create_directories(dir_.path() / "data/photo");
  core::write_png(im, (dir_.path() / "data/photo/drawn.png").string());
  const auto fit = post("/api/photo/fit", {{"path", "data/photo/drawn.png"}});
  ASSERT_EQ(fit->status, 200) << fit->body;
  const json r = body(fit);
  EXPECT_EQ(r["petals"], 6);
  EXPECT_EQ(r["session_used"], "automatic");
  EXPECT_LT(std::hypot(r["analysis"]["centre"][0].get<double>() - o.x(), r["analysis"]["centre"][1].get<double>() - o.y()), 3.0);
  const core::Image overlay = core::decode_image(core::base64_decode(r["overlay_png"].get<std::string>()));
  EXPECT_EQ(overlay.width, 240);
  EXPECT_EQ(io::gltf_from_bytes(core::base64_decode(r["glb"].get<std::string>())).count(flower::OrganKind::Petal), 6);
  // The centre clicked replaces the one found.
  const auto moved = post("/api/photo/fit", {{"path", "data/photo/drawn.png"}, {"centre", {118, 112}}});
  ASSERT_EQ(moved->status, 200) << moved->body;
  EXPECT_EQ(body(moved)["analysis"]["centre"], json::array({118.0, 112.0}));
  // Refused by name: a missing photo, a centre that is no point, a blank photo.
  EXPECT_EQ(post("/api/photo/fit", {{"path", "data/photo/missing.png"}})->status, 404);
  EXPECT_EQ(post("/api/photo/fit", {{"path", "data/photo/drawn.png"}, {"centre", "middle"}})->status, 400);
  core::write_png(core::Image(64, 64, core::Vec4(0.5, 0.5, 0.5, 1)), (dir_.path() / "data/photo/blank.png").string());
  const auto blank = post("/api/photo/fit", {{"path", "data/photo/blank.png"}});
  EXPECT_EQ(blank->status, 400);
  EXPECT_NE(blank->body.find("no flower found"), std::string::npos) << blank->body;
}

// Random routes, bodies and queries: malformed JSON, wrong types, NaN-like text, huge numbers,
// paths that try to leave. Every answer is below 500, none holds the file outside, and the
// server answers afterwards.
TEST_F(StudioTest, ABoundedFuzzOfTheApiKeepsTheServerUp) {
  std::mt19937 rng(7);
  const std::vector<std::string> posts = {"/api/flower", "/api/bloom", "/api/export", "/api/garden", "/api/structure/inflorescence",
                                          "/api/structure/floral", "/api/structure/component", "/api/structure/sketch",
                                          "/api/params/save?name=f.json", "/api/files/upload?name=f.bin", "/api/ct/open",
                                          "/api/ct/section", "/api/ct/point", "/api/jobs/ct-fit", "/api/jobs/ct-auto", "/api/photo/fit"};
  const std::vector<std::string> gets = {"/api/files/raw?path=", "/api/files?path=", "/api/params/load?path=", "/api/presets/",
                                         "/api/jobs/", "/"};
  const std::vector<std::string> bodies = {
      "", "{", "[]", "null", "{\"params\": {\"petal.width\": \"NaN\"}}", "{\"params\": {\"petal.width\": 1e308}}",
      "{\"count\": -5}", "{\"count\": 1.5}", "{\"seed\": -1}", "{\"edits\": [\"Hs=nan\"]}", "{\"edits\": 7}",
      "{\"edits\": [\"engraft@999=umbel\"]}", "{\"kind\": \"petal\", \"strokes\": [[[1e300, 0], [0, 1]]]}",
      "{\"diagram\": {\"whorls\": [{\"count\": 100000}]}}", "{\"diagram\": {\"type\": \"fractal\"}}", "{\"format\": null}",
      "{\"presets\": [1, 2]}", "{\"frames\": 1000}", "\xff\xfe\x00garbage", "{\"params\": {\"petals\": {\"layer_x_num\": [1]}}}",
      "{\"path\": \"data/sub/params.json\"}", "{\"path\": \"data/sub/params.json\", \"axis\": 9}", "{\"path\": \"../x.nrrd\", \"session\": {}}",
      "{\"path\": \"data/sub\", \"plane\": {\"center\": [0, 0]}}"};
  const std::vector<std::string> paths = {"..", "../..", "data/../../etc/passwd", "%2e%2e/secret.txt", "data/dir-out",
                                          "data/dir-out/secret.txt", "/etc/passwd", "data//sub", "data/./sub",
                                          "uploads/%00", std::string(5000, 'a'), "data/link-out.txt", "lily", "1"};
  int answered = 0;
  const int rounds = test::cases(160, 100);
  for (int i = 0; i < rounds; ++i) {
    const httplib::Result r = [&] {
      if (rng() % 2) {
        std::string b = bodies[rng() % bodies.size()];
        if (rng() % 3 == 0 && !b.empty()) b[rng() % b.size()] = static_cast<char>(rng() % 256);  // one byte flipped
        return client_->Post(posts[rng() % posts.size()].c_str(), b, "application/json");
      }
      return client_->Get((gets[rng() % gets.size()] + url_encode(paths[rng() % paths.size()])).c_str());
    }();
    ASSERT_TRUE(r) << "request " << i << " got no answer";
    EXPECT_LT(r->status, 500) << "request " << i << ": " << r->body.substr(0, 200);
    EXPECT_EQ(r->body.find("outside the data folder"), std::string::npos) << "request " << i;
    EXPECT_EQ(r->body.find("root:x:"), std::string::npos) << "request " << i;
    ++answered;
  }
  EXPECT_EQ(answered, rounds);
  EXPECT_EQ(client_->Get("/api/info")->status, 200);
}

TEST(StudioJobs, AFullQueueRefusesAndFinishedJobsAreForgottenInOrder) {
  studio::Jobs jobs(1, 2);
  std::atomic<bool> go{false};
  const std::string a = jobs.start("wait", [&](const core::ProgressFn& p) {
    while (!go) {
      if (!p(0.5)) throw core::Cancelled();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return studio::JobOutput{{1, 2, 3}, "application/octet-stream", "x.bin", "three bytes"};
  });
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(jobs.start("second", [](const core::ProgressFn&) { return studio::JobOutput{}; }).empty());  // one at a time
  go = true;
  studio::JobStatus s;
  for (int i = 0; i < 500 && jobs.status(a, s) && s.state == studio::JobState::Running; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(s.state, studio::JobState::Done);
  EXPECT_EQ(s.message, "three bytes");
  studio::JobOutput out;
  ASSERT_TRUE(jobs.take(a, out));
  EXPECT_EQ(out.bytes, (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_FALSE(jobs.take(a, out));  // once
  const std::string b = jobs.start("fails", [](const core::ProgressFn&) -> studio::JobOutput { throw InputError("no such thing"); });
  for (int i = 0; i < 500 && jobs.status(b, s) && s.state == studio::JobState::Running; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(s.state, studio::JobState::Failed);
  EXPECT_EQ(s.message, "no such thing");
}

TEST(StudioFolders, PathsAreCheckedPartByPart) {
  EXPECT_TRUE(studio::is_inside("/a/b/c", "/a/b"));
  EXPECT_TRUE(studio::is_inside("/a/b", "/a/b"));
  EXPECT_FALSE(studio::is_inside("/a/bc", "/a/b"));
  EXPECT_FALSE(studio::is_inside("/a", "/a/b"));
}

TEST(StudioCli, AnthesisStudioRunsTheStudioAndRefusesWhatCannotServe) {
  const test::CliRun help = test::run_cli("studio --help");
  EXPECT_EQ(help.status, 0) << help.out;
  EXPECT_NE(help.out.find("--data"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("127.0.0.1"), std::string::npos) << help.out;
  const test::CliRun bad = test::run_cli("studio --port 99999");
  EXPECT_EQ(bad.status, 2) << bad.out;
  const test::CliRun missing = test::run_cli("studio --data /no/such/folder --port 0");
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("/no/such/folder"), std::string::npos) << missing.out;
  // A front end that is not there: the studio says where it looked and how to build it.
  const test::CliRun noweb = test::run_cli("studio --web /no/such/web --port 0");
  EXPECT_EQ(noweb.status, 2) << noweb.out;
  EXPECT_NE(noweb.out.find("index.html"), std::string::npos) << noweb.out;
}
