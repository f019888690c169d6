// The JSON reader's error paths, the three session formats (exact round trips, versions, errors
// that name their JSON path) and the sessions synth writes against the truth they come from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_reader.h"
#include "core/random.h"
#include "core/shapes.h"
#include "flower/session.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/ct.h"
#include "synth/photo.h"
#include "synth/scan.h"
#include "test_util.h"

namespace anthesis {
namespace {

using core::Interval;
using core::JsonReader;
using core::Vec2;
using core::Vec3;
using flower::OrganKind;
using nlohmann::json;

// The message of the exception `f` throws, which must be of type E.
template <typename E>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

bool has(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

// ---- JsonReader -------------------------------------------------------------------------------

TEST(JsonReader, ErrorsNameTheFullPathAndTheValue) {
  const json j = json::parse(R"({"voxel_mm": -1, "name": 3, "petals": [{}, {}, {"beams": [[[0, 0, 0], [1, 2]]], "kind": "petl"}],
                                 "count": 1.5, "big": 18446744073709551615, "huge": 4294967299, "x": "abc"})");
  const JsonReader r(j, "session");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").at(2).at("beams").at(0).at(1).vec3(); }),
            "session.petals[2].beams[0][1]: expected 3 numbers, got 2");
  EXPECT_EQ(error_of<InputError>([&] { r.at("voxel_mm").number(Interval::above_up_to(0, 100)); }),
            "session.voxel_mm = -1 is outside (0, 100]");
  EXPECT_EQ(error_of<InputError>([&] { r.at("frame"); }), "session.frame is missing");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").at(1).at("beam_curves"); }), "session.petals[1].beam_curves is missing");
  EXPECT_EQ(error_of<InputError>([&] { r.at("x").number(); }), "session.x: expected a number, got \"abc\"");
  EXPECT_EQ(error_of<InputError>([&] { r.at("name").string(); }), "session.name: expected a string, got 3");
  EXPECT_EQ(error_of<InputError>([&] { r.at("name").boolean(); }), "session.name: expected true or false, got 3");
  EXPECT_EQ(error_of<InputError>([&] { r.at("count").integer(0, 10); }), "session.count: expected a whole number, got 1.5");
  EXPECT_EQ(error_of<InputError>([&] { r.at("huge").integer(0, 1000000); }), "session.huge = 4294967299 is outside [0, 1000000]");
  EXPECT_EQ(error_of<InputError>([&] { r.at("big").integer(); }),
            "session.big = 18446744073709551615 is outside [-9223372036854775808, 9223372036854775807]");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").at(2).at("kind").one_of({"petal", "sepal"}); }),
            "session.petals[2].kind = \"petl\" is not one of petal, sepal (did you mean 'petal'?)");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").at(5); }), "session.petals: has 3 items, no [5]");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").array_size(4, JsonReader::kUnbounded, "petals"); }),
            "session.petals: expected at least 4 petals, got 3");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").array_size(0, 2, "petals"); }), "session.petals: expected at most 2 petals, got 3");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").array_size(1, 2, "petals"); }), "session.petals: expected at most 2 petals, got 3");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").array_size(1, 1, "petals"); }), "session.petals: expected 1 petal, got 3");
  EXPECT_EQ(error_of<InputError>([&] { r.at("x").vec2s(); }), "session.x: expected an array of points, got \"abc\"");
  EXPECT_EQ(error_of<InputError>([&] { r.at("petals").at(0).check_keys({"beams"}); r.at("petals").at(2).check_keys({"beam", "kind"}); }),
            "session.petals[2]: unknown key 'beams' (did you mean 'beam'?); known: beam kind");
  EXPECT_EQ(error_of<InputError>([&] { r.at("x").at("y"); }), "session.x: expected an object, got \"abc\"");
  // Integral floats are whole numbers; an empty root path gives bare keys.
  EXPECT_EQ(JsonReader(json::parse("3.0"), "n").integer(0, 5), 3);
  EXPECT_EQ(error_of<InputError>([&] { JsonReader(j, "").at("nothing"); }), "nothing is missing");
}

TEST(JsonReader, OptionalFieldsTakeTheirDefaultsAndNullIsAbsent) {
  const json j = json::parse(R"({"a": 2.5, "b": null, "flag": true, "s": "x", "n": 7})");
  const JsonReader r(j, "opts");
  EXPECT_EQ(r.number_or("a", 1.0), 2.5);
  EXPECT_EQ(r.number_or("b", 1.0), 1.0);
  EXPECT_EQ(r.number_or("c", 1.0), 1.0);
  EXPECT_FALSE(r.has("b"));
  EXPECT_FALSE(r.find("b").has_value());
  EXPECT_TRUE(r.boolean_or("flag", false));
  EXPECT_FALSE(r.boolean_or("other", false));
  EXPECT_EQ(r.string_or("s", "y"), "x");
  EXPECT_EQ(r.integer_or("n", 1, 0, 10), 7);
  EXPECT_EQ(r.integer_or("m", 1, 0, 10), 1);
  // A default is not range-checked; a present value is.
  EXPECT_EQ(error_of<InputError>([&] { r.number_or("a", 0.0, Interval::closed(0, 1)); }), "opts.a = 2.5 is outside [0, 1]");
  EXPECT_EQ(Interval::closed(0, 1).text(), "[0, 1]");
  EXPECT_EQ(Interval::above_up_to(0, 0.2).text(), "(0, 0.2]");
  EXPECT_EQ(Interval::at_least(1).text(), "[1, inf)");
  EXPECT_FALSE(Interval::above(0).contains(0.0));
  EXPECT_FALSE(Interval::finite().contains(std::nan("")));
  // A NaN put in by a program (JSON text cannot hold one) is refused by name.
  json nan = {{"v", std::nan("")}};
  EXPECT_EQ(error_of<InputError>([&] { JsonReader(nan, "p").at("v").number(); }), "p.v is not finite");
}

TEST(JsonReader, ParseErrorsAreFormatErrorsNamingTheFileAndByte) {
  const std::string m = error_of<FormatError>([] { core::parse_json("{\"a\": 1,\n \"b\": }", "dir/session.json"); });
  EXPECT_TRUE(has(m, "dir/session.json: not valid JSON at byte 16")) << m;
  EXPECT_TRUE(has(m, "line 2")) << m;
  EXPECT_FALSE(has(m, "json.exception")) << m;
  EXPECT_TRUE(has(error_of<FormatError>([] { core::parse_json("", "empty.json"); }), "empty.json: not valid JSON at byte 1"));
  EXPECT_EQ(core::parse_json("[1, 2]", "x")[1], 2);
}

// ---- Sessions: real values --------------------------------------------------------------------

// Numbers with long expansions, a subnormal and a negative zero: what an exact round trip must
// keep bit for bit.
flower::CtSession sample_ct() {
  flower::CtSession s;
  s.volume = "scans/ct.nrrd";
  s.voxel_mm = 0.17;
  s.threshold = 148.0 / 3.0;
  s.w_dist_mm = 3.4000000000000004;
  const Vec3 b1 = Vec3(0.1, 1.0, -0.2).normalized();
  const Vec3 b2 = b1.unitOrthogonal();
  s.frame = {Vec3(12.345678901234567, -0.0, 1e-310), b1, b2, b1.cross(b2)};
  s.stem.control_points = {Vec3(1, 2, 3), Vec3(1.0 / 7, 2.0 / 9, 3.0 / 11), Vec3(-4.5e-7, 8e12, core::kPi)};
  flower::CtShaft pistil;
  pistil.organ = "pistil.0";
  pistil.control_points = {Vec3(0, 0, 0), Vec3(0.1, 0.2, 0.3)};
  pistil.head_seeds = {Vec3(0.1, 0.2, 0.31)};
  s.pistils = {pistil};
  flower::CtShaft stamen;  // unlabelled, without seeds
  stamen.control_points = {Vec3(1, 1, 1), Vec3(2, 2, 2), Vec3(3, 3, 3.0000000000000004)};
  s.stamens = {stamen, pistil};
  flower::CtSheet petal;
  petal.organ = "petal.3";
  petal.kind = OrganKind::Sepal;
  flower::CtBeamCurve plane;
  plane.section.type = flower::CtSection::Type::Plane;
  plane.section.point = Vec3(0.5, 0.25, 0.125);
  plane.section.normal = Vec3(0, 2, 0);
  plane.points = {Vec3(1, 0.25, 0), Vec3(2, 0.25, 0.1), Vec3(3, 0.25, 0.3)};
  flower::CtBeamCurve ellipsoid;
  ellipsoid.section.type = flower::CtSection::Type::Ellipsoid;
  ellipsoid.section.point = Vec3(0.1, 0.2, 0.3);
  ellipsoid.section.radii = Vec3(4.1, 5.2, 6.3);
  ellipsoid.points = {Vec3(4.2, 0.2, 0.3), Vec3(0.1, 5.4, 0.3)};
  petal.beam_curves = {plane, ellipsoid};
  petal.sheet_top_points = {Vec3(9, 9, 9)};
  s.petals = {petal};
  flower::CtSheet bare;
  bare.beam_curves = {ellipsoid};
  s.petals.push_back(bare);
  return s;
}

flower::PhotoSession sample_photo() {
  flower::PhotoSession s;
  s.image = "photo.png";
  s.width = 800;
  s.height = 600;
  s.centre = Vec2(401.25, 299.0 / 3.0);
  s.rectangle = flower::PixelRect{Vec2(10.5, 20), Vec2(790, 580.125)};
  s.foreground = {{Vec2(400, 300), Vec2(410, 305.5)}};
  s.background = {{Vec2(1, 1)}, {Vec2(799, 599), Vec2(800, 600)}};
  s.petal_template = {Vec2(400, 300), Vec2(450, 250), Vec2(500, 300), Vec2(450, 350)};
  s.layers = {{{Vec2(420, 310), Vec2(430, 320)}}, {{Vec2(300, 200)}, {Vec2(0.1, 0.2), Vec2(0.3, 0.4)}}};
  s.flip_tilt = true;
  return s;
}

core::Mat4 placement(double angle_deg, const Vec3& axis, const Vec3& move) {
  core::Mat4 m = core::Mat4::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(core::deg_to_rad(angle_deg), axis.normalized()).toRotationMatrix();
  m.block<3, 1>(0, 3) = move;
  return m;
}

flower::ScanSession sample_scan() {
  flower::ScanSession s;
  s.units = "cm";
  s.reference = "reference.ply";
  s.trunk = "trunk/trunk.ply";
  s.templates = {"templates/leaf_a.ply", "templates/leaf_b.ply"};
  flower::ScanPart own;
  own.name = "leaf.0";
  own.scan = "parts/leaf_0.ply";
  own.placement = placement(13.7, Vec3(1, 2, 3), Vec3(0.1, -2.5, 7.0 / 3.0));
  flower::ScanPart reused;
  reused.template_index = 1;
  reused.placement = placement(-4.0, Vec3(0, 0, 1), Vec3(1e-9, 0, 12));
  flower::ScanPart unnamed;
  unnamed.scan = "p.ply";
  s.parts = {own, reused, unnamed};
  return s;
}

TEST(Sessions, CtRoundTripsExactly) {
  const flower::CtSession s = sample_ct();
  const std::string text = flower::ct_session_to_json(s);
  const flower::CtSession back = flower::ct_session_from_json(text);
  EXPECT_TRUE(back == s);
  // Field by field, so a failure says which.
  EXPECT_EQ(back.volume, s.volume);
  EXPECT_EQ(back.voxel_mm, s.voxel_mm);
  ASSERT_TRUE(back.threshold.has_value());
  EXPECT_EQ(*back.threshold, *s.threshold);
  EXPECT_EQ(back.w_dist_mm, s.w_dist_mm);
  EXPECT_EQ(back.frame, s.frame);
  EXPECT_EQ(back.frame.receptacle_top.z(), 1e-310);
  EXPECT_TRUE(std::signbit(back.frame.receptacle_top.y()));
  EXPECT_EQ(back.stem, s.stem);
  EXPECT_EQ(back.pistils, s.pistils);
  EXPECT_EQ(back.stamens, s.stamens);
  ASSERT_EQ(back.petals.size(), 2u);
  EXPECT_EQ(back.petals[0].organ, "petal.3");
  EXPECT_EQ(back.petals[0].kind, OrganKind::Sepal);
  EXPECT_EQ(back.petals[0].beam_curves, s.petals[0].beam_curves);
  EXPECT_EQ(back.petals[0].sheet_top_points, s.petals[0].sheet_top_points);
  EXPECT_EQ(back.petals[1], s.petals[1]);
  EXPECT_EQ(flower::ct_session_to_json(back), text);
  // The header comes first.
  EXPECT_EQ(text.rfind("{\n \"format\": \"anthesis-ct-session\",\n \"version\": 1,\n \"units\": \"mm\"", 0), 0u) << text.substr(0, 80);
  // Without the optional fields.
  flower::CtSession bare;
  bare.voxel_mm = 0.25;
  EXPECT_TRUE(flower::ct_session_from_json(flower::ct_session_to_json(bare)) == bare);
}

TEST(Sessions, PhotoRoundTripsExactly) {
  const flower::PhotoSession s = sample_photo();
  const std::string text = flower::photo_session_to_json(s);
  const flower::PhotoSession back = flower::photo_session_from_json(text);
  EXPECT_TRUE(back == s);
  EXPECT_EQ(back.image, "photo.png");
  EXPECT_EQ(back.width, 800);
  EXPECT_EQ(back.height, 600);
  EXPECT_EQ(back.centre, s.centre);
  ASSERT_TRUE(back.rectangle.has_value());
  EXPECT_EQ(*back.rectangle, *s.rectangle);
  EXPECT_EQ(back.foreground, s.foreground);
  EXPECT_EQ(back.background, s.background);
  EXPECT_EQ(back.petal_template, s.petal_template);
  EXPECT_EQ(back.layers, s.layers);
  EXPECT_TRUE(back.flip_tilt);
  flower::PhotoSession bare;
  bare.width = 1;
  bare.height = 1;
  EXPECT_TRUE(flower::photo_session_from_json(flower::photo_session_to_json(bare)) == bare);
}

TEST(Sessions, ScanRoundTripsExactly) {
  const flower::ScanSession s = sample_scan();
  const std::string text = flower::scan_session_to_json(s);
  const flower::ScanSession back = flower::scan_session_from_json(text);
  EXPECT_TRUE(back == s);
  EXPECT_EQ(back.units, "cm");
  EXPECT_EQ(back.reference, s.reference);
  EXPECT_EQ(back.trunk, s.trunk);
  EXPECT_EQ(back.templates, s.templates);
  ASSERT_EQ(back.parts.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.parts[i].name, s.parts[i].name);
    EXPECT_EQ(back.parts[i].scan, s.parts[i].scan);
    EXPECT_EQ(back.parts[i].template_index, s.parts[i].template_index);
    EXPECT_EQ(back.parts[i].placement, s.parts[i].placement) << i;
  }
}

TEST(Sessions, RandomDoublesRoundTripBitForBit) {
  core::Random rng(7);
  flower::CtSession s;
  s.voxel_mm = rng.uniform(0.01, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 2000; ++i) {
    // Magnitudes from 1e-300 to 1e300.
    const double scale = std::pow(10.0, rng.uniform(-300, 300));
    pts.push_back(Vec3(rng.normal(), rng.normal(), rng.normal()) * scale);
  }
  s.stem.control_points = pts;
  const flower::CtSession back = flower::ct_session_from_json(flower::ct_session_to_json(s));
  ASSERT_EQ(back.stem.control_points.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(back.stem.control_points[i], pts[i]) << i;
}

TEST(Sessions, FormatAndVersionAreChecked) {
  const std::string ct = flower::ct_session_to_json(sample_ct());
  // Another session's format.
  std::string m = error_of<FormatError>([&] { flower::photo_session_from_json(ct); });
  EXPECT_EQ(m, "session.format = \"anthesis-ct-session\" is not \"anthesis-photo-session\"");
  m = error_of<FormatError>([&] { flower::scan_session_from_json(flower::photo_session_to_json(sample_photo())); });
  EXPECT_TRUE(has(m, "is not \"anthesis-scan-session\"")) << m;
  // A future version.
  json j = json::parse(ct);
  j["version"] = 2;
  m = error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); });
  EXPECT_EQ(m, "session.version = 2 is newer than this build reads (version 1); update Anthesis");
  j["version"] = 18446744073709551615ULL;
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); }), "is newer than this build reads"));
  j["version"] = 0;
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); }), "session.version = 0 is not a version"));
  j["version"] = -3;
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); }), "session.version = -3 is not a version"));
  j["version"] = "1";
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); }), "session.version = \"1\" is not a version number"));
  j.erase("version");
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); }), "session.version is missing"));
  j.erase("format");
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json(j.dump()); }), "session.format is missing"));
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json("[1, 2]"); }), "expected a JSON object"));
  EXPECT_TRUE(has(error_of<FormatError>([&] { flower::ct_session_from_json("{\"format\": "); }), "not valid JSON at byte"));
}

// Applies `edit` to the JSON of `text` and returns the InputError message reading it gives.
template <typename Read>
std::string edited_error(const std::string& text, const std::function<void(json&)>& edit, Read&& read) {
  json j = json::parse(text);
  edit(j);
  return error_of<InputError>([&] { read(j.dump()); });
}

TEST(Sessions, CtErrorsNameTheJsonPath) {
  const std::string text = flower::ct_session_to_json(sample_ct());
  auto read = [](const std::string& t) { flower::ct_session_from_json(t); };
  // A missing field.
  EXPECT_EQ(edited_error(text, [](json& j) { j.erase("voxel_mm"); }, read), "session.voxel_mm is missing");
  EXPECT_EQ(edited_error(text, [](json& j) { j["frame"].erase("b2"); }, read), "session.frame.b2 is missing");
  EXPECT_EQ(edited_error(text, [](json& j) { j["petals"][1].erase("beam_curves"); }, read), "session.petals[1].beam_curves is missing");
  // A wrong type.
  EXPECT_EQ(edited_error(text, [](json& j) { j["frame"]["b1"][0] = "x"; }, read), "session.frame.b1[0]: expected a number, got \"x\"");
  EXPECT_EQ(edited_error(text, [](json& j) { j["pistils"] = 3; }, read), "session.pistils: expected an array of pistils, got 3");
  EXPECT_EQ(edited_error(text, [](json& j) { j["petals"][0]["organ"] = false; }, read), "session.petals[0].organ: expected a string, got false");
  // An out-of-range number.
  EXPECT_EQ(edited_error(text, [](json& j) { j["voxel_mm"] = -1; }, read), "session.voxel_mm = -1 is outside (0, 100]");
  EXPECT_EQ(edited_error(text, [](json& j) { j["petals"][0]["beam_curves"][1]["section"]["radii"][2] = 0; }, read),
            "session.petals[0].beam_curves[1].section.radii[2] = 0 is outside (0, inf)");
  EXPECT_EQ(edited_error(text, [](json& j) { j["w_dist_mm"] = -0.5; }, read), "session.w_dist_mm = -0.5 is outside [0, 100000]");
  // An array of the wrong length.
  EXPECT_EQ(edited_error(text, [](json& j) { j["petals"][0]["beam_curves"][0]["points"][1] = {1, 2}; }, read),
            "session.petals[0].beam_curves[0].points[1]: expected 3 numbers, got 2");
  EXPECT_EQ(edited_error(text, [](json& j) { j["pistils"][0]["control_points"].erase(1); }, read),
            "session.pistils[0].control_points: expected at least 2 points, got 1");
  EXPECT_TRUE(has(edited_error(text, [](json& j) { j["stem"]["control_points"].erase(0); j["stem"]["control_points"].erase(0); }, read),
                  "session.stem.control_points has 1 point; a shaft passes through none or at least 2"));
  // An unknown key, with a did-you-mean.
  std::string m = edited_error(text, [](json& j) { j["petals"][0]["beam_curvs"] = json::array(); }, read);
  EXPECT_TRUE(has(m, "session.petals[0]: unknown key 'beam_curvs' (did you mean 'beam_curves'?)")) << m;
  m = edited_error(text, [](json& j) { j["voxel_m"] = 0.2; }, read);
  EXPECT_TRUE(has(m, "session: unknown key 'voxel_m' (did you mean 'voxel_mm'?); known: format version units")) << m;
  // Enumerations, frames and paths.
  EXPECT_EQ(edited_error(text, [](json& j) { j["petals"][0]["kind"] = "sepl"; }, read),
            "session.petals[0].kind = \"sepl\" is not one of petal, sepal, leaf, bract (did you mean 'sepal'?)");
  EXPECT_EQ(edited_error(text, [](json& j) { j["units"] = "m"; }, read), "session.units = \"m\" is not one of mm (did you mean 'mm'?)");
  EXPECT_EQ(edited_error(text, [](json& j) { j["petals"][0]["beam_curves"][0]["section"]["type"] = "sphere"; }, read),
            "session.petals[0].beam_curves[0].section.type = \"sphere\" is not one of plane, ellipsoid");
  EXPECT_TRUE(has(edited_error(text, [](json& j) { j["frame"]["b2"] = j["frame"]["b1"]; }, read), "session.frame.b2 is not orthogonal to b1"));
  EXPECT_TRUE(has(edited_error(text, [](json& j) { j["frame"]["b1"] = {0, 2, 0}; }, read), "session.frame.b1 = [0,2,0] has length 2.0, not 1 (a unit vector)"));
  EXPECT_EQ(edited_error(text, [](json& j) { j["volume"] = "/data/ct.nrrd"; }, read),
            "session.volume = \"/data/ct.nrrd\" must be relative to the session file's folder");
}

TEST(Sessions, PhotoAndScanErrorsNameTheJsonPath) {
  const std::string photo = flower::photo_session_to_json(sample_photo());
  auto read_photo = [](const std::string& t) { flower::photo_session_from_json(t); };
  EXPECT_EQ(edited_error(photo, [](json& j) { j.erase("centre"); }, read_photo), "session.centre is missing");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["centre"][0] = 900; }, read_photo), "session.centre[0] = 900 is outside [0, 800]");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["width"] = 0; }, read_photo), "session.width = 0 is outside [1, 100000]");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["width"] = 800.5; }, read_photo), "session.width: expected a whole number, got 800.5");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["rectangle"] = {1, 2, 3}; }, read_photo), "session.rectangle: expected 4 numbers, got 3");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["rectangle"] = {5, 2, 3, 4}; }, read_photo),
            "session.rectangle = [5,2,3,4] is not [x0, y0, x1, y1] with x0 < x1 and y0 < y1");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["layer_scribbles"][1][1][0] = {0.1}; }, read_photo),
            "session.layer_scribbles[1][1][0]: expected 2 numbers, got 1");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["layer_scribbles"][1] = json::array(); }, read_photo),
            "session.layer_scribbles[1]: expected at least 1 stroke, got 0");
  EXPECT_EQ(edited_error(photo, [](json& j) { j["flip_tilt"] = 1; }, read_photo), "session.flip_tilt: expected true or false, got 1");
  EXPECT_TRUE(has(edited_error(photo, [](json& j) { j["flip_tlit"] = true; }, read_photo), "unknown key 'flip_tlit' (did you mean 'flip_tilt'?)"));
  EXPECT_EQ(edited_error(photo, [](json& j) { j["units"] = "pixels"; }, read_photo), "session.units = \"pixels\" is not one of px");

  const std::string scan = flower::scan_session_to_json(sample_scan());
  auto read_scan = [](const std::string& t) { flower::scan_session_from_json(t); };
  EXPECT_EQ(edited_error(scan, [](json& j) { j.erase("reference"); }, read_scan), "session.reference is missing");
  EXPECT_EQ(edited_error(scan, [](json& j) { j["parts"][0]["placement"][2] = {0, 0, 1}; }, read_scan),
            "session.parts[0].placement[2]: expected 4 numbers, got 3");
  EXPECT_EQ(edited_error(scan, [](json& j) { j["parts"][0]["placement"][0][0] = 2; }, read_scan),
            "session.parts[0].placement is not rigid: its 3 x 3 part is not a rotation");
  EXPECT_EQ(edited_error(scan, [](json& j) { j["parts"][0]["placement"][3] = {0, 0, 0, 2}; }, read_scan),
            "session.parts[0].placement[3] = [0,0,0,2] is not [0, 0, 0, 1], the last row of a rigid transform");
  EXPECT_EQ(edited_error(scan, [](json& j) { j["parts"][1]["template"] = 2; }, read_scan), "session.parts[1].template = 2 is outside [0, 1]");
  EXPECT_TRUE(has(edited_error(scan, [](json& j) { j["parts"][1]["scan"] = "x.ply"; }, read_scan), "session.parts[1]: gives both"));
  EXPECT_TRUE(has(edited_error(scan, [](json& j) { j["parts"][2].erase("scan"); }, read_scan), "session.parts[2]: needs a scan"));
  EXPECT_EQ(edited_error(scan, [](json& j) { j["units"] = "inch"; }, read_scan), "session.units = \"inch\" is not one of mm, cm, m");
  EXPECT_TRUE(has(edited_error(scan, [](json& j) { j["parts"][0]["placment"] = 1; }, read_scan), "(did you mean 'placement'?)"));
  EXPECT_EQ(edited_error(scan, [](json& j) { j["templates"][0] = ""; }, read_scan), "session.templates[0]: expected a file name, got \"\"");
}

TEST(Sessions, FilesAreWrittenCheckedAndResolvedFromTheirFolder) {
  test::ScratchDir dir;
  const std::string path = dir.file("session.json");
  flower::write_ct_session(sample_ct(), path);
  EXPECT_TRUE(flower::read_ct_session(path) == sample_ct());
  EXPECT_EQ(flower::session_file(path, flower::read_ct_session(path).volume), dir.file("scans/ct.nrrd"));
  EXPECT_EQ(flower::session_file("session.json", "../a/b.ply"), "../a/b.ply");
  flower::write_photo_session(sample_photo(), dir.file("photo.json"));
  EXPECT_TRUE(flower::read_photo_session(dir.file("photo.json")) == sample_photo());
  flower::write_scan_session(sample_scan(), dir.file("scan.json"));
  EXPECT_TRUE(flower::read_scan_session(dir.file("scan.json")) == sample_scan());
  // Errors from a file name it; an invalid session is not written.
  core::write_file_atomic(dir.file("bad.json"), std::string(R"({"format": "anthesis-ct-session", "version": 1, "units": "mm"})"));
  EXPECT_EQ(error_of<InputError>([&] { flower::read_ct_session(dir.file("bad.json")); }), dir.file("bad.json") + ": session.voxel_mm is missing");
  flower::CtSession bad = sample_ct();
  bad.voxel_mm = std::nan("");
  EXPECT_TRUE(has(error_of<InputError>([&] { flower::write_ct_session(bad, dir.file("nan.json")); }), "voxel_mm"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("nan.json")));
  // JSON has no NaN: an optional field holding one would silently vanish, so writing refuses.
  bad = sample_ct();
  bad.threshold = std::nan("");
  EXPECT_TRUE(has(error_of<InputError>([&] { flower::write_ct_session(bad, dir.file("nan.json")); }), "NaN or infinity"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("nan.json")));
}

// ---- Synth's sessions against the truth ---------------------------------------------------------

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5), brute force
// over a mesh: independent of the code that placed the clicks.
double point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * vb * denom + ac * vc * denom)).norm();
}

double mesh_distance(const core::TriangleMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const core::Triangle& t : m.triangles)
    best = std::min(best, point_triangle(p, m.positions[static_cast<size_t>(t[0])], m.positions[static_cast<size_t>(t[1])],
                                         m.positions[static_cast<size_t>(t[2])]));
  return best;
}

int organ_named(const flower::Plant& p, const std::string& name) {
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i)
    if (p.organ_name(i) == name) return i;
  return -1;
}

TEST(SynthSessions, CtSessionReadsBackAndLiesOnTheTruth) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("default"), 2);
  synth::CtOptions o;
  o.voxel = 0.3;
  o.noise = 0;
  const synth::CtScan scan = synth::simulate_ct(plant, o);
  const flower::CtSession s = flower::ct_session_from_json(flower::ct_session_to_json(scan.session));
  EXPECT_TRUE(s == scan.session);
  EXPECT_EQ(s.voxel_mm, 0.3);
  // One sheet entry for every petal and sepal of the plant (the head is scanned, not leaves).
  int sheets = 0;
  for (const auto& organ : plant.organs) sheets += flower::is_sheet(organ.kind) && organ.kind != OrganKind::Leaf;
  ASSERT_GT(sheets, 0);
  EXPECT_EQ(static_cast<int>(s.petals.size()), sheets);
  EXPECT_EQ(static_cast<int>(s.stamens.size()), plant.count(OrganKind::Stamen));
  EXPECT_EQ(static_cast<int>(s.pistils.size()), plant.count(OrganKind::Pistil));
  // The threshold lies between the air and the faintest tissue.
  ASSERT_TRUE(s.threshold.has_value());
  EXPECT_GT(*s.threshold, o.air * o.full_scale);
  EXPECT_LT(*s.threshold, o.petal_surface * o.full_scale);
  // Within the paper's click budget (Table 1): 12.4 control points and about 4.6 beams a petal.
  size_t clicks = 0, beams = 0;
  for (const flower::CtSheet& sheet : s.petals) {
    beams += sheet.beam_curves.size();
    clicks += sheet.sheet_top_points.size();
    for (const flower::CtBeamCurve& c : sheet.beam_curves) clicks += c.points.size();
  }
  EXPECT_LE(static_cast<double>(clicks) / static_cast<double>(s.petals.size()), 12.4);
  EXPECT_LE(static_cast<double>(beams) / static_cast<double>(s.petals.size()), 4.6);
  // Every beam point lies within a voxel of its organ's true surface (in mm), and on its section.
  for (const flower::CtSheet& sheet : s.petals) {
    const int index = organ_named(plant, sheet.organ);
    ASSERT_GE(index, 0) << sheet.organ;
    EXPECT_EQ(sheet.kind, plant.organs[static_cast<size_t>(index)].kind);
    core::TriangleMesh m = plant.world_mesh(index);
    for (Vec3& v : m.positions) v = synth::ct_point(v);
    EXPECT_EQ(static_cast<int>(sheet.beam_curves.size()), o.beam_curves) << sheet.organ;
    for (const flower::CtBeamCurve& c : sheet.beam_curves) {
      EXPECT_EQ(static_cast<int>(c.points.size()), o.beam_points);
      for (const Vec3& q : c.points) {
        EXPECT_LT(mesh_distance(m, q), o.voxel) << sheet.organ;
        if (c.section.type == flower::CtSection::Type::Ellipsoid) EXPECT_NEAR((q - c.section.point).norm(), c.section.radii.x(), 1e-6);
        else EXPECT_NEAR((q - c.section.point).dot(c.section.normal.normalized()), 0.0, 1e-6);
      }
    }
  }
  // Pistil and stamen control points and seeds lie inside the scanned grid and near their organ.
  for (const auto* shafts : {&s.pistils, &s.stamens})
    for (const flower::CtShaft& sh : *shafts) {
      const int index = organ_named(plant, sh.organ);
      ASSERT_GE(index, 0) << sh.organ;
      core::TriangleMesh m = plant.world_mesh(index);
      for (Vec3& v : m.positions) v = synth::ct_point(v);
      const core::Bounds b = m.bounds();
      for (const Vec3& q : sh.control_points) EXPECT_LT((q - q.cwiseMax(b.min).cwiseMin(b.max)).norm(), o.voxel) << sh.organ;
      ASSERT_EQ(sh.head_seeds.size(), 1u);
    }
  // The frame sits on the receptacle's top, b1 along its axis.
  Vec3 top, axis;
  synth::receptacle_top(scan.truth, top, axis);
  EXPECT_LT((s.frame.receptacle_top - synth::ct_point(top)).norm(), 1e-9);
  EXPECT_LT((s.frame.b1 - synth::ct_vector(axis)).norm(), 1e-12);
  ASSERT_GE(s.stem.control_points.size(), 2u);
  EXPECT_LT((s.stem.control_points.back() - s.frame.receptacle_top).norm(), 1e-9);
}

TEST(SynthSessions, PhotoSessionClicksTheTruthCentreAndBoxesTheHead) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  synth::PhotoOptions o;
  o.width = test::cases(200, 100);
  o.height = test::cases(160, 80);
  o.elevation = 70;
  const synth::Photo photo = synth::simulate_photo(plant, o);
  const flower::PhotoSession s = flower::photo_session_from_json(flower::photo_session_to_json(photo.session));
  EXPECT_TRUE(s == photo.session);
  EXPECT_EQ(s.image, "photo.png");
  EXPECT_EQ(s.width, o.width);
  EXPECT_EQ(s.height, o.height);
  EXPECT_EQ(s.centre, photo.centre_pixel);
  EXPECT_FALSE(s.flip_tilt);  // seen from above, the tulip faces the camera
  // The box holds every pixel of the head.
  ASSERT_TRUE(s.rectangle.has_value());
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const int organ = photo.organ[static_cast<size_t>(y) * o.width + x];
      if (organ < 0) continue;
      const OrganKind k = plant.organs[static_cast<size_t>(organ)].kind;
      if (k == OrganKind::Stem || k == OrganKind::Leaf) continue;
      EXPECT_TRUE(x >= s.rectangle->min.x() && x + 1 <= s.rectangle->max.x() && y >= s.rectangle->min.y() && y + 1 <= s.rectangle->max.y());
    }
  // From below, the flower's axis points away from the camera: the tilt flag says so.
  o.elevation = -60;
  EXPECT_TRUE(synth::simulate_photo(plant, o).session.flip_tilt);
}

TEST(SynthSessions, PhotoLayerScribblesLieOnPetalsOfTheirLayer) {
  // Seen from above, an upper petal covers half of a lower one: two layers.
  flower::Plant p;
  flower::Organ rec;
  rec.kind = OrganKind::Receptacle;
  rec.mesh = core::icosphere(0.001, 2, Vec3(0.03, 0, 0.03));
  p.organs.push_back(rec);
  for (const Vec3& c : {Vec3(0, 0, 0), Vec3(-0.01, 0.002, 0)}) {
    flower::Organ petal;
    petal.kind = OrganKind::Petal;
    petal.material.double_sided = true;
    core::TriangleMesh m;
    const int cells = 20;
    for (int b = 0; b <= cells; ++b)
      for (int a = 0; a <= cells; ++a) m.add_vertex(c + 0.02 * Vec3(a / double(cells) - 0.5, 0, b / double(cells) - 0.5));
    for (int b = 0; b < cells; ++b)
      for (int a = 0; a < cells; ++a) {
        const int i = b * (cells + 1) + a;
        m.add_triangle(i, i + cells + 2, i + 1);
        m.add_triangle(i, i + cells + 1, i + cells + 2);
      }
    petal.mesh = m;
    p.organs.push_back(petal);
  }
  synth::PhotoOptions o;
  o.width = test::cases(300, 150);
  o.height = test::cases(300, 150);
  o.elevation = 90;
  const synth::Photo photo = synth::simulate_photo(p, o);
  ASSERT_EQ(photo.petals.size(), 2u);
  const flower::PhotoSession s = flower::photo_session_from_json(flower::photo_session_to_json(photo.session));
  ASSERT_EQ(s.layers.size(), 2u);
  int last_layer = -1;
  for (const auto& layer : s.layers) {
    int truth_layer = -1;
    for (const flower::PhotoStroke& st : layer) {
      ASSERT_FALSE(st.empty());
      // Every point is on a pixel where one petal is what shows, and all of a stroke on the same.
      const auto organ_at = [&](const Vec2& q) {
        return photo.organ[static_cast<size_t>(std::floor(q.y())) * o.width + static_cast<size_t>(std::floor(q.x()))];
      };
      const int organ = organ_at(st.front());
      for (const Vec2& q : st) EXPECT_EQ(organ_at(q), organ);
      const auto it = std::find_if(photo.petals.begin(), photo.petals.end(), [&](const synth::PetalTruth& t) { return t.organ == organ; });
      ASSERT_NE(it, photo.petals.end());
      if (truth_layer < 0) truth_layer = it->layer;
      EXPECT_EQ(it->layer, truth_layer);
    }
    EXPECT_GT(truth_layer, last_layer);  // top layer first
    last_layer = truth_layer;
  }
  // A flower whose petals hide none gets no scribbles.
  const flower::Plant tulip = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  synth::PhotoOptions top;
  top.width = 120;
  top.height = 120;
  const synth::Photo tp = synth::simulate_photo(tulip, top);
  bool layered = false;
  for (const auto& t : tp.petals) layered = layered || t.layer > 0;
  EXPECT_EQ(tp.session.layers.empty(), !layered);
}

TEST(SynthSessions, ScanSessionListsPartsInCutOrderWithTheirCasualPlacements) {
  const flower::Plant plant = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  synth::ScanOptions o;
  o.spacing = 2;
  const synth::PlantScan scan = synth::simulate_scan(plant, o);
  const flower::ScanSession s = flower::scan_session_from_json(flower::scan_session_to_json(scan.session()));
  EXPECT_TRUE(s == scan.session());
  EXPECT_EQ(s.units, "mm");
  EXPECT_EQ(s.reference, "reference.ply");
  ASSERT_EQ(s.parts.size(), scan.parts.size());
  const json truth = json::parse(scan.truth_json());
  for (size_t k = 0; k < s.parts.size(); ++k) {
    // The k-th part of the session is the one cut k-th, with the truth's file and placement.
    const auto it = std::find_if(scan.parts.begin(), scan.parts.end(), [&](const synth::PartScan& p) { return p.cut_order == static_cast<int>(k); });
    ASSERT_NE(it, scan.parts.end());
    EXPECT_EQ(s.parts[k].name, it->name);
    EXPECT_EQ(s.parts[k].placement, it->initial);
    EXPECT_EQ(s.parts[k].template_index, -1);
    const auto& tp = truth["parts"][static_cast<size_t>(it - scan.parts.begin())];
    EXPECT_EQ(s.parts[k].scan, tp["scan"].get<std::string>());
    // The placement is the truth's pose moved by at most the bounds of a casual placement.
    const core::Mat4 d = it->initial * it->pose.inverse();
    const double angle = core::rad_to_deg(Eigen::AngleAxisd(core::Mat3(d.block<3, 3>(0, 0))).angle());
    EXPECT_LE(angle, o.max_angle + 1e-9);
    EXPECT_NEAR(angle, it->angle_deg, 1e-6);
  }
}

}  // namespace
}  // namespace anthesis
