#include "flower/session.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_reader.h"

namespace anthesis::flower {

using core::Interval;
using core::JsonReader;
using core::Vec2;
using core::Vec3;
using json = nlohmann::json;
// Written in a reading order (format and version first), not the alphabetical one.
using ojson = nlohmann::ordered_json;

namespace {

constexpr const char* kCtFormat = "anthesis-ct-session";
constexpr const char* kPhotoFormat = "anthesis-photo-session";
constexpr const char* kScanFormat = "anthesis-scan-session";
// Bounds a person's session never reaches; they keep a corrupt file from asking for gigabytes.
constexpr size_t kMaxItems = 100000;   // organs, curves, strokes, parts
constexpr size_t kMaxPoints = 1000000; // points of one curve or stroke
constexpr double kUnitTolerance = 1e-6;

// ---- writing

ojson vec(const Vec2& v) { return ojson::array({v.x(), v.y()}); }
ojson vec(const Vec3& v) { return ojson::array({v.x(), v.y(), v.z()}); }

template <typename V>
ojson points(const std::vector<V>& pts) {
  ojson a = ojson::array();
  for (const V& p : pts) a.push_back(vec(p));
  return a;
}

ojson header(const char* format) {
  ojson j;
  j["format"] = format;
  j["version"] = kSessionVersion;
  return j;
}

// ---- reading

// The format and version, checked before anything else so that another file or a newer session
// says so rather than failing on some field.
void check_header(const JsonReader& r, const char* format) {
  const json& j = r.value();
  if (!j.is_object()) throw FormatError(r.path() + ": expected a JSON object (an " + format + "), got " + r.brief());
  const auto f = j.find("format");
  if (f == j.end()) throw FormatError(r.path() + ".format is missing: not an " + format);
  if (!f->is_string() || f->get<std::string>() != format)
    throw FormatError(r.path() + ".format = " + JsonReader(*f, "").brief() + " is not \"" + format + "\"");
  const auto v = j.find("version");
  if (v == j.end()) throw FormatError(r.path() + ".version is missing (this build reads version " + std::to_string(kSessionVersion) + ")");
  const std::string vp = r.path() + ".version = " + JsonReader(*v, "").brief();
  if (!v->is_number_integer()) throw FormatError(vp + " is not a version number");
  // JSON reads non-negative integers as unsigned, negative ones as signed.
  const bool positive = v->is_number_unsigned() && v->get<uint64_t>() >= 1;
  if (!positive) throw FormatError(vp + " is not a version (versions start at 1)");
  if (v->get<uint64_t>() > static_cast<uint64_t>(kSessionVersion))
    throw FormatError(vp + " is newer than this build reads (version " + std::to_string(kSessionVersion) + "); update Anthesis");
}

// A file named in a session: relative to the session's folder, so the folder can move.
std::string relative_path(const JsonReader& r) {
  const std::string p = r.string();
  if (p.empty()) r.fail("expected a file name, got \"\"");
  if (p.find('\0') != std::string::npos) r.fail("a file name holds no NUL character");
  const std::filesystem::path fp(p);
  if (fp.has_root_directory() || fp.has_root_name())
    throw InputError(r.path() + " = " + r.brief() + " must be relative to the session file's folder");
  return p;
}

Vec3 unit_vector(const JsonReader& r) {
  const Vec3 v = r.vec3();
  if (std::abs(v.norm() - 1.0) > kUnitTolerance)
    throw InputError(r.path() + " = " + r.brief() + " has length " + json(v.norm()).dump() + ", not 1 (a unit vector)");
  return v;
}

// A point inside the photo: x in [0, width], y in [0, height].
Vec2 pixel(const JsonReader& r, int width, int height) {
  r.array_size(2, 2, "numbers");
  return Vec2(r.at(size_t{0}).number(Interval::closed(0, width)), r.at(size_t{1}).number(Interval::closed(0, height)));
}

PhotoStroke stroke(const JsonReader& r, int width, int height, size_t min_points = 1) {
  PhotoStroke s(r.array_size(min_points, kMaxPoints, "points"));
  for (size_t i = 0; i < s.size(); ++i) s[i] = pixel(r.at(i), width, height);
  return s;
}

std::vector<PhotoStroke> strokes(const JsonReader& r, int width, int height, size_t min = 0) {
  std::vector<PhotoStroke> out(r.array_size(min, kMaxItems, "strokes"));
  for (size_t i = 0; i < out.size(); ++i) out[i] = stroke(r.at(i), width, height);
  return out;
}

// Rigid: rows of 4, the last [0, 0, 0, 1], the rotation orthonormal with determinant +1.
core::Mat4 rigid(const JsonReader& r) {
  r.array_size(4, 4, "rows");
  core::Mat4 m;
  for (size_t i = 0; i < 4; ++i) m.row(static_cast<Eigen::Index>(i)) = r.at(i).vec4().transpose();
  if (m.row(3) != core::Vec4(0, 0, 0, 1).transpose())
    throw InputError(r.at(3).path() + " = " + r.at(3).brief() + " is not [0, 0, 0, 1], the last row of a rigid transform");
  const core::Mat3 rot = m.block<3, 3>(0, 0);
  if ((rot.transpose() * rot - core::Mat3::Identity()).cwiseAbs().maxCoeff() > kUnitTolerance || rot.determinant() < 0)
    throw InputError(r.path() + " is not rigid: its 3 x 3 part is not a rotation");
  return m;
}

std::string with_path(const std::string& path, const char* message) { return path + ": " + message; }

// Reads a file through `read`, naming the file in every error.
template <typename T, typename F>
T read_file_with(const std::string& path, F&& read) {
  const json j = core::parse_json(core::read_text_file(path), path);
  try {
    return read(JsonReader(j, "session"));
  } catch (const FormatError& e) {
    throw FormatError(with_path(path, e.what()));
  } catch (const InputError& e) {
    throw InputError(with_path(path, e.what()));
  }
}

// Writes a session only when its text reads back as it: checked as any input is, and equal,
// which a NaN or infinity (JSON writes null) is not.
template <typename S, typename F>
void write_file_with(const S& session, const std::string& path, const std::string& text, F&& read_back) {
  try {
    if (!(read_back(text) == session)) throw InputError("the session holds a number JSON cannot keep (NaN or infinity)");
  } catch (const FormatError& e) {
    throw FormatError(with_path(path, e.what()));
  } catch (const InputError& e) {
    throw InputError(with_path(path, e.what()));
  }
  core::write_file_atomic(path, text + "\n");
}

// ---- CT

const std::vector<std::string> kSheetKinds = {"petal", "sepal", "leaf", "bract"};

ojson section_json(const CtSection& s) {
  ojson j;
  if (s.type == CtSection::Type::Plane) {
    j["type"] = "plane";
    j["point"] = vec(s.point);
    j["normal"] = vec(s.normal);
  } else {
    j["type"] = "ellipsoid";
    j["center"] = vec(s.point);
    j["radii"] = vec(s.radii);
  }
  return j;
}

ojson shaft_json(const CtShaft& s) {
  ojson j;
  if (!s.organ.empty()) j["organ"] = s.organ;
  j["control_points"] = points(s.control_points);
  j["head_seeds"] = points(s.head_seeds);
  if (s.head_threshold) j["head_threshold"] = *s.head_threshold;
  return j;
}

CtFrame read_frame(const JsonReader& r) {
  r.check_keys({"receptacle_top", "b1", "b2", "b3"});
  CtFrame f;
  f.receptacle_top = r.at("receptacle_top").vec3();
  f.b1 = unit_vector(r.at("b1"));
  f.b2 = unit_vector(r.at("b2"));
  f.b3 = unit_vector(r.at("b3"));
  if (std::abs(f.b1.dot(f.b2)) > kUnitTolerance) throw InputError(r.path() + ".b2 is not orthogonal to b1");
  if ((f.b1.cross(f.b2) - f.b3).norm() > kUnitTolerance) throw InputError(r.path() + ".b3 is not b1 x b2 (the frame is right-handed)");
  return f;
}

CtSection read_section(const JsonReader& r) {
  CtSection s;
  s.type = static_cast<CtSection::Type>(r.object().at("type").one_of({"plane", "ellipsoid"}));
  if (s.type == CtSection::Type::Plane) {
    r.check_keys({"type", "point", "normal"});
    s.point = r.at("point").vec3();
    s.normal = r.at("normal").vec3();
    if (s.normal.norm() < 1e-12) throw InputError(r.path() + ".normal is a zero vector; a plane needs a normal");
  } else {
    r.check_keys({"type", "center", "radii"});
    s.point = r.at("center").vec3();
    s.radii = r.at("radii").vec3(Interval::above(0));
  }
  return s;
}

CtShaft read_shaft(const JsonReader& r) {
  r.check_keys({"organ", "control_points", "head_seeds", "head_threshold"});
  CtShaft s;
  s.organ = r.string_or("organ", "");
  // Sec. 4.1: "when at least two control points are placed" there is a shaft.
  s.control_points = r.at("control_points").vec3s(2, kMaxPoints);
  if (const auto h = r.find("head_seeds")) s.head_seeds = h->vec3s(0, kMaxPoints);
  if (const auto t = r.find("head_threshold")) s.head_threshold = t->number(Interval::closed(0, 1e9));
  return s;
}

CtSheet read_sheet(const JsonReader& r) {
  r.check_keys({"organ", "kind", "beam_curves", "sheet_top_points"});
  CtSheet s;
  s.organ = r.string_or("organ", "");
  if (const auto k = r.find("kind")) s.kind = *organ_kind_from_name(kSheetKinds[k->one_of(kSheetKinds)]);
  const JsonReader curves = r.at("beam_curves");
  s.beam_curves.resize(curves.array_size(1, kMaxItems, "beam curves"));
  for (size_t i = 0; i < s.beam_curves.size(); ++i) {
    const JsonReader c = curves.at(i);
    c.check_keys({"section", "points"});
    s.beam_curves[i].section = read_section(c.at("section"));
    s.beam_curves[i].points = c.at("points").vec3s(2, kMaxPoints);
  }
  if (const auto t = r.find("sheet_top_points")) s.sheet_top_points = t->vec3s(0, kMaxPoints);
  return s;
}

std::vector<CtShaft> read_shafts(const std::optional<JsonReader>& r, const char* noun) {
  std::vector<CtShaft> out;
  if (!r) return out;
  out.resize(r->array_size(0, kMaxItems, noun));
  for (size_t i = 0; i < out.size(); ++i) out[i] = read_shaft(r->at(i));
  return out;
}

CtSession read_ct(const JsonReader& r) {
  check_header(r, kCtFormat);
  r.check_keys({"format", "version", "units", "volume", "voxel_mm", "threshold", "w_dist_mm", "frame", "stem", "pistils", "stamens",
                "petals"});
  CtSession s;
  r.at("units").one_of({"mm"});
  if (const auto v = r.find("volume")) s.volume = relative_path(*v);
  s.voxel_mm = r.at("voxel_mm").number(Interval::above_up_to(0, 100));
  if (const auto t = r.find("threshold")) s.threshold = t->number();
  s.w_dist_mm = r.number_or("w_dist_mm", 0.0, Interval::closed(0, 1e5));
  s.frame = read_frame(r.at("frame"));
  if (const auto st = r.find("stem")) {
    st->check_keys({"control_points", "split", "top_radius_mm"});
    const JsonReader cp = st->at("control_points");
    s.stem.control_points = cp.vec3s(0, kMaxPoints);
    if (s.stem.control_points.size() == 1) throw InputError(cp.path() + " has 1 point; a shaft passes through none or at least 2");
    s.stem.split = st->number_or("split", 0.5, Interval::closed(0, 0.999));
    if (const auto t = st->find("top_radius_mm")) s.stem.top_radius_mm = t->number(Interval::closed(0, 1e4));
  }
  s.pistils = read_shafts(r.find("pistils"), "pistils");
  s.stamens = read_shafts(r.find("stamens"), "stamens");
  if (const auto p = r.find("petals")) {
    s.petals.resize(p->array_size(0, kMaxItems, "petals"));
    for (size_t i = 0; i < s.petals.size(); ++i) s.petals[i] = read_sheet(p->at(i));
  }
  return s;
}

// ---- photo

PhotoSession read_photo(const JsonReader& r) {
  check_header(r, kPhotoFormat);
  r.check_keys({"format", "version", "units", "image", "width", "height", "centre", "rectangle", "foreground_strokes",
                "background_strokes", "petal_template", "layer_scribbles", "flip_tilt"});
  PhotoSession s;
  r.at("units").one_of({"px"});
  if (const auto i = r.find("image")) s.image = relative_path(*i);
  s.width = static_cast<int>(r.at("width").integer(1, 100000));
  s.height = static_cast<int>(r.at("height").integer(1, 100000));
  s.centre = pixel(r.at("centre"), s.width, s.height);
  if (const auto b = r.find("rectangle")) {
    b->array_size(4, 4, "numbers");
    PixelRect rect;
    rect.min = Vec2(b->at(size_t{0}).number(Interval::closed(0, s.width)), b->at(size_t{1}).number(Interval::closed(0, s.height)));
    rect.max = Vec2(b->at(size_t{2}).number(Interval::closed(0, s.width)), b->at(size_t{3}).number(Interval::closed(0, s.height)));
    if (!(rect.min.x() < rect.max.x() && rect.min.y() < rect.max.y()))
      throw InputError(b->path() + " = " + b->brief() + " is not [x0, y0, x1, y1] with x0 < x1 and y0 < y1");
    s.rectangle = rect;
  }
  if (const auto f = r.find("foreground_strokes")) s.foreground = strokes(*f, s.width, s.height);
  if (const auto b = r.find("background_strokes")) s.background = strokes(*b, s.width, s.height);
  if (const auto t = r.find("petal_template")) s.petal_template = stroke(*t, s.width, s.height, 3);
  if (const auto l = r.find("layer_scribbles")) {
    s.layers.resize(l->array_size(0, kMaxItems, "layers"));
    for (size_t i = 0; i < s.layers.size(); ++i) s.layers[i] = strokes(l->at(i), s.width, s.height, 1);
  }
  s.flip_tilt = r.boolean_or("flip_tilt", false);
  return s;
}

// ---- scan

ojson matrix_rows(const core::Mat4& m) {
  ojson rows = ojson::array();
  for (int i = 0; i < 4; ++i) rows.push_back(ojson::array({m(i, 0), m(i, 1), m(i, 2), m(i, 3)}));
  return rows;
}

ScanSession read_scan(const JsonReader& r) {
  check_header(r, kScanFormat);
  r.check_keys({"format", "version", "units", "reference", "parts", "trunk", "templates"});
  ScanSession s;
  const std::vector<std::string> units = {"mm", "cm", "m"};
  s.units = units[r.at("units").one_of(units)];
  s.reference = relative_path(r.at("reference"));
  if (const auto t = r.find("trunk")) s.trunk = relative_path(*t);
  if (const auto t = r.find("templates")) {
    s.templates.resize(t->array_size(0, kMaxItems, "templates"));
    for (size_t i = 0; i < s.templates.size(); ++i) s.templates[i] = relative_path(t->at(i));
  }
  const JsonReader parts = r.at("parts");
  s.parts.resize(parts.array_size(0, kMaxItems, "parts"));
  for (size_t i = 0; i < s.parts.size(); ++i) {
    const JsonReader p = parts.at(i);
    p.check_keys({"name", "scan", "template", "placement"});
    ScanPart& part = s.parts[i];
    part.name = p.string_or("name", "");
    const auto scan = p.find("scan");
    const auto tmpl = p.find("template");
    if (scan && tmpl) p.fail("gives both a scan and a template; a part has one or the other");
    if (!scan && !tmpl) p.fail("needs a scan (its point cloud) or a template (the index of one in templates)");
    if (scan) part.scan = relative_path(*scan);
    if (tmpl) {
      if (s.templates.empty()) tmpl->fail("names a template, but the session has no templates");
      part.template_index = static_cast<int>(tmpl->integer(0, static_cast<int64_t>(s.templates.size()) - 1));
    }
    part.placement = rigid(p.at("placement"));
  }
  return s;
}

}  // namespace

// ---- public

std::string ct_session_to_json(const CtSession& s) {
  ojson j = header(kCtFormat);
  j["units"] = "mm";
  if (!s.volume.empty()) j["volume"] = s.volume;
  j["voxel_mm"] = s.voxel_mm;
  if (s.threshold) j["threshold"] = *s.threshold;
  j["w_dist_mm"] = s.w_dist_mm;
  j["frame"] = {{"receptacle_top", vec(s.frame.receptacle_top)}, {"b1", vec(s.frame.b1)}, {"b2", vec(s.frame.b2)}, {"b3", vec(s.frame.b3)}};
  j["stem"] = {{"control_points", points(s.stem.control_points)}, {"split", s.stem.split}};
  if (s.stem.top_radius_mm) j["stem"]["top_radius_mm"] = *s.stem.top_radius_mm;
  j["pistils"] = ojson::array();
  for (const CtShaft& p : s.pistils) j["pistils"].push_back(shaft_json(p));
  j["stamens"] = ojson::array();
  for (const CtShaft& p : s.stamens) j["stamens"].push_back(shaft_json(p));
  j["petals"] = ojson::array();
  for (const CtSheet& p : s.petals) {
    ojson e;
    if (!p.organ.empty()) e["organ"] = p.organ;
    e["kind"] = std::string(organ_kind_name(p.kind));
    e["beam_curves"] = ojson::array();
    for (const CtBeamCurve& c : p.beam_curves) e["beam_curves"].push_back({{"section", section_json(c.section)}, {"points", points(c.points)}});
    if (!p.sheet_top_points.empty()) e["sheet_top_points"] = points(p.sheet_top_points);
    j["petals"].push_back(std::move(e));
  }
  return j.dump(1);
}

CtSession ct_session_from_json(const std::string& text, const std::string& what) {
  return read_ct(JsonReader(core::parse_json(text, what), what));
}

std::string photo_session_to_json(const PhotoSession& s) {
  ojson j = header(kPhotoFormat);
  j["units"] = "px";
  if (!s.image.empty()) j["image"] = s.image;
  j["width"] = s.width;
  j["height"] = s.height;
  j["centre"] = vec(s.centre);
  if (s.rectangle) j["rectangle"] = ojson::array({s.rectangle->min.x(), s.rectangle->min.y(), s.rectangle->max.x(), s.rectangle->max.y()});
  auto stroke_list = [](const std::vector<PhotoStroke>& list) {
    ojson a = ojson::array();
    for (const PhotoStroke& st : list) a.push_back(points(st));
    return a;
  };
  if (!s.foreground.empty()) j["foreground_strokes"] = stroke_list(s.foreground);
  if (!s.background.empty()) j["background_strokes"] = stroke_list(s.background);
  if (!s.petal_template.empty()) j["petal_template"] = points(s.petal_template);
  if (!s.layers.empty()) {
    ojson layers = ojson::array();
    for (const auto& layer : s.layers) layers.push_back(stroke_list(layer));
    j["layer_scribbles"] = layers;
  }
  j["flip_tilt"] = s.flip_tilt;
  return j.dump(1);
}

PhotoSession photo_session_from_json(const std::string& text, const std::string& what) {
  return read_photo(JsonReader(core::parse_json(text, what), what));
}

std::string scan_session_to_json(const ScanSession& s) {
  ojson j = header(kScanFormat);
  j["units"] = s.units;
  j["reference"] = s.reference;
  j["parts"] = ojson::array();
  for (const ScanPart& p : s.parts) {
    ojson e;
    if (!p.name.empty()) e["name"] = p.name;
    if (p.template_index >= 0) e["template"] = p.template_index;
    else e["scan"] = p.scan;
    e["placement"] = matrix_rows(p.placement);
    j["parts"].push_back(std::move(e));
  }
  if (!s.trunk.empty()) j["trunk"] = s.trunk;
  if (!s.templates.empty()) j["templates"] = s.templates;
  return j.dump(1);
}

ScanSession scan_session_from_json(const std::string& text, const std::string& what) {
  return read_scan(JsonReader(core::parse_json(text, what), what));
}

CtSession read_ct_session(const std::string& path) { return read_file_with<CtSession>(path, read_ct); }
PhotoSession read_photo_session(const std::string& path) { return read_file_with<PhotoSession>(path, read_photo); }
ScanSession read_scan_session(const std::string& path) { return read_file_with<ScanSession>(path, read_scan); }

void write_ct_session(const CtSession& s, const std::string& path) {
  write_file_with(s, path, ct_session_to_json(s), [](const std::string& t) { return ct_session_from_json(t); });
}
void write_photo_session(const PhotoSession& s, const std::string& path) {
  write_file_with(s, path, photo_session_to_json(s), [](const std::string& t) { return photo_session_from_json(t); });
}
void write_scan_session(const ScanSession& s, const std::string& path) {
  write_file_with(s, path, scan_session_to_json(s), [](const std::string& t) { return scan_session_from_json(t); });
}

std::string session_file(const std::string& session_path, const std::string& relative) {
  const std::filesystem::path folder = std::filesystem::path(session_path).parent_path();
  return (folder / relative).lexically_normal().string();
}

}  // namespace anthesis::flower
