#include "structure/document.h"

#include <cmath>
#include <functional>

#include "core/check.h"
#include "core/error.h"
#include "structure/diagram_json.h"

namespace anthesis::structure {

using core::Vec2;
using flower::OrganKind;
using nlohmann::json;

namespace {

View view_from_json(const json& j, const View& fallback, const std::string& what) {
  detail::check_keys(j, {"matrix", "units"}, what);
  View v = fallback;
  if (j.contains("matrix")) {
    const json& m = j["matrix"];
    if (!m.is_array() || m.size() != 16) throw InputError(what + ".matrix must be 16 numbers (column-major 4x4)");
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) {
        const json& x = m[static_cast<size_t>(c * 4 + r)];
        if (!x.is_number()) throw InputError(what + ".matrix must be 16 numbers");
        v.matrix(r, c) = x.get<double>();
      }
    if (!v.matrix.allFinite()) throw InputError(what + ".matrix is not finite");
    if (!is_rigid(v.matrix)) throw InputError(what + ".matrix must be rigid (a rotation and a translation): a view, not a projection");
  }
  v.units = detail::number(j, "units", v.units, what);
  if (!(v.units > 0)) throw InputError(what + ".units must be > 0");
  return v;
}

json view_json(const View& v) {
  json m = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m.push_back(v.matrix(r, c));
  return {{"matrix", m}, {"units", v.units}};
}

std::vector<Vec2> points_from_json(const json& j, const std::string& what) {
  if (!j.is_array()) throw InputError(what + " must be an array of [x, y] points");
  std::vector<Vec2> pts;
  for (size_t i = 0; i < j.size(); ++i) {
    const json& p = j[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      throw InputError(what + "[" + std::to_string(i) + "] must be [x, y]");
    pts.emplace_back(p[0].get<double>(), p[1].get<double>());
    if (!pts.back().allFinite()) throw InputError(what + "[" + std::to_string(i) + "] is not finite");
  }
  if (pts.size() > 100000) throw InputError(what + " has more than 100,000 points");
  return pts;
}

// ---- Built-in strokes: a hand's tremor is two small sines a stroke.

using Profile = std::function<Vec2(double)>;

std::vector<Vec2> draw(const Profile& f, int n, double tremor, double phase) {
  std::vector<Vec2> pts;
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    const double end_fade = std::sin(core::kPi * t);  // a hand starts and stops on its mark
    const Vec2 p = f(t);
    pts.push_back(p + tremor * end_fade * Vec2(std::sin(7.3 * t * core::kPi + phase) + 0.5 * std::sin(17.0 * t + 2 * phase),
                                               0.5 * std::cos(5.1 * t * core::kPi + phase)));
  }
  return pts;
}

ComponentSketch sheet(OrganKind kind, const std::string& name, double length, double width, double cup, double asym,
                      double phase) {
  ComponentSketch s;
  s.kind = kind;
  s.name = name;
  s.cup = cup;
  auto half = [=](double t) { return 0.5 * width * std::pow(std::sin(core::kPi * t), 0.8) * (1.0 - 0.3 * t) / 0.83; };
  s.strokes.push_back({draw([=](double t) { return Vec2(-half(t), length * t); }, 24, 0.12, phase), {}});
  s.strokes.push_back({draw([=](double t) { return Vec2(half(t) * (1.0 + asym), length * t); }, 24, 0.12, phase + 1.7), {}});
  return s;
}

ComponentSketch revolution(OrganKind kind, const std::string& name, double height, const std::function<double(double)>& radius,
                           double phase) {
  ComponentSketch s;
  s.kind = kind;
  s.name = name;
  s.strokes.push_back({draw([=](double t) { return Vec2(-radius(t), height * t); }, 30, 0.04, phase), {}});
  s.strokes.push_back({draw([=](double t) { return Vec2(1.03 * radius(t), height * t); }, 30, 0.04, phase + 2.1), {}});
  return s;
}

ComponentSketch stamen(double length, double anther_half_length, double bend, double phase) {
  ComponentSketch s;
  s.kind = OrganKind::Stamen;
  s.name = "stamen";
  s.radius_bottom = 0.0006 * length / 40.0;
  s.radius_top = 0.0004 * length / 40.0;
  s.strokes.push_back({draw([=](double t) { return Vec2(bend * t * t, length * t); }, 20, 0.05, phase), {}});
  const Vec2 c(bend, length + anther_half_length * 0.55);
  std::vector<Vec2> outline;
  for (int i = 0; i < 28; ++i) {
    const double a = 2.0 * core::kPi * i / 28;
    outline.push_back(c + Vec2(0.32 * anther_half_length * std::cos(a), anther_half_length * std::sin(a)));
  }
  s.strokes.push_back({outline, {}});
  return s;
}

ComponentSketch stem(double height, double lean, double r0, double r1) {
  ComponentSketch s;
  s.kind = OrganKind::Stem;
  s.name = "stem";
  s.radius_bottom = r0;
  s.radius_top = r1;
  s.strokes.push_back({draw([=](double t) { return Vec2(lean * t * t, height * t); }, 40, 0.3, 0.4), {}});
  return s;
}

std::vector<ComponentSketch> lily_components() {
  std::vector<ComponentSketch> c;
  c.push_back(sheet(OrganKind::Petal, "tepal", 62.0, 27.0, 0.12, 0.04, 0.3));
  c.back().color = core::Vec4(0.93, 0.36, 0.52, 1.0);
  c.push_back(stamen(40.0, 4.2, 4.0, 0.9));
  c.push_back(revolution(OrganKind::Pistil, "pistil", 46.0, [](double t) {
    const double h = 46.0 * t;
    if (h <= 38.0) return 1.4 - 0.7 * h / 38.0;
    const double s = (h - 38.0) / 8.0;
    return (0.7 + 1.6 * std::pow(std::sin(core::kPi * s), 0.7)) * std::sqrt(std::max(0.0, 1.0 - s * s));
  }, 1.3));
  c.push_back(revolution(OrganKind::Receptacle, "receptacle", 8.0,
                         [](double t) { return 3.2 * std::pow(std::sin(core::kPi * (0.15 + 0.85 * t)), 0.6); }, 2.2));
  c.push_back(stem(280.0, 10.0, 0.0032, 0.0022));
  return c;
}

FloralDiagram lily_diagram() {
  FloralDiagram d;
  d.whorls = {Whorl{OrganKind::Petal, 0.0025, 0.062, 0.0, -28.0, 3, {}},
              Whorl{OrganKind::Petal, 0.0020, 0.058, 60.0, -34.0, 3, {}},
              Whorl{OrganKind::Stamen, 0.0012, 0.042, 30.0, -62.0, 6, {}}};
  d.pistil_size = 0.046;
  return d;
}

}  // namespace

SketchDocument sketch_from_json(const std::string& text, const std::string& what) {
  const json j = detail::parse(text, what);
  detail::check_keys(j, {"name", "view", "components", "floral_diagram", "inflorescence", "lod", "lod_min_ratio", "sink"}, what);
  SketchDocument doc;
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw InputError(what + ".name must be a string");
    doc.name = j["name"].get<std::string>();
  }
  const View base = j.contains("view") ? view_from_json(j["view"], View{}, what + ".view") : View{};
  if (!j.contains("components") || !j["components"].is_array() || j["components"].empty())
    throw InputError(what + ".components must be a non-empty array");
  for (size_t i = 0; i < j["components"].size(); ++i) {
    const json& c = j["components"][i];
    const std::string w = what + ".components[" + std::to_string(i) + "]";
    detail::check_keys(c, {"kind", "name", "view", "strokes", "radius_bottom", "radius_top", "cup", "inflation", "color"}, w);
    ComponentSketch s;
    const auto kind = c.contains("kind") && c["kind"].is_string() ? flower::organ_kind_from_name(c["kind"].get<std::string>()) : std::nullopt;
    if (!kind) throw InputError(w + ".kind must be stem, pistil, receptacle, stamen, petal or sepal");
    s.kind = *kind;
    if (c.contains("name")) {
      if (!c["name"].is_string()) throw InputError(w + ".name must be a string");
      s.name = c["name"].get<std::string>();
    }
    const View cv = c.contains("view") ? view_from_json(c["view"], base, w + ".view") : base;
    if (!c.contains("strokes") || !c["strokes"].is_array()) throw InputError(w + ".strokes must be an array of strokes");
    for (size_t k = 0; k < c["strokes"].size(); ++k) {
      const json& st = c["strokes"][k];
      const std::string sw = w + ".strokes[" + std::to_string(k) + "]";
      Stroke stroke;
      stroke.view = cv;
      if (st.is_object()) {
        detail::check_keys(st, {"points", "view"}, sw);
        if (!st.contains("points")) throw InputError(sw + ".points is missing");
        stroke.points = points_from_json(st["points"], sw + ".points");
        if (st.contains("view")) stroke.view = view_from_json(st["view"], cv, sw + ".view");
      } else {
        stroke.points = points_from_json(st, sw);
      }
      s.strokes.push_back(std::move(stroke));
    }
    s.radius_bottom = detail::number(c, "radius_bottom", 0.0, w);
    s.radius_top = detail::number(c, "radius_top", 0.0, w);
    core::require_range(w + ".radius_bottom", s.radius_bottom, 0.0, 10.0);
    core::require_range(w + ".radius_top", s.radius_top, 0.0, 10.0);
    s.cup = detail::number(c, "cup", 0.0, w);
    core::require_range(w + ".cup", s.cup, -2.0, 2.0);
    s.inflation = detail::number(c, "inflation", 1.0, w);
    if (!(s.inflation > 0 && s.inflation <= 4)) throw InputError(w + ".inflation = " + std::to_string(s.inflation) + " is outside (0, 4]");
    if (c.contains("color")) {
      const json& col = c["color"];
      if (!col.is_array() || col.size() < 3 || col.size() > 4) throw InputError(w + ".color must be [r, g, b] or [r, g, b, a]");
      core::Vec4 v(1, 1, 1, 1);
      for (size_t k = 0; k < col.size(); ++k) {
        if (!col[k].is_number()) throw InputError(w + ".color must be numbers");
        v[static_cast<int>(k)] = col[k].get<double>();
      }
      s.color = v;
    }
    doc.components.push_back(std::move(s));
  }
  if (j.contains("floral_diagram")) doc.floral = detail::floral_from_json(j["floral_diagram"], what + ".floral_diagram");
  try {
    check(doc.floral);
  } catch (const InputError& e) {
    throw InputError(what + ".floral_diagram: " + e.what());
  }
  if (j.contains("inflorescence") && !j["inflorescence"].is_null()) {
    doc.inflorescence = detail::inflorescence_from_json(j["inflorescence"], what + ".inflorescence");
    try {
      check(*doc.inflorescence);
    } catch (const InputError& e) {
      throw InputError(what + ".inflorescence: " + e.what());
    }
  }
  if (j.contains("lod")) {
    if (!j["lod"].is_boolean()) throw InputError(what + ".lod must be true or false");
    doc.mapping.lod = j["lod"].get<bool>();
  }
  doc.mapping.lod_min_ratio = detail::number(j, "lod_min_ratio", doc.mapping.lod_min_ratio, what);
  doc.mapping.sink = detail::number(j, "sink", doc.mapping.sink, what);
  core::require_range(what + ".sink", doc.mapping.sink, 0.0, 1.0);
  core::require_range(what + ".lod_min_ratio", doc.mapping.lod_min_ratio, 0.01, 1.0);
  return doc;
}

std::string sketch_to_json(const SketchDocument& doc) {
  json comps = json::array();
  for (const ComponentSketch& s : doc.components) {
    json strokes = json::array();
    for (const Stroke& st : s.strokes) {
      json pts = json::array();
      for (const Vec2& p : st.points) pts.push_back({p.x(), p.y()});
      strokes.push_back({{"points", pts}, {"view", view_json(st.view)}});
    }
    json c = {{"kind", std::string(flower::organ_kind_name(s.kind))}, {"strokes", strokes}};
    if (!s.name.empty()) c["name"] = s.name;
    if (s.radius_bottom > 0) c["radius_bottom"] = s.radius_bottom;
    if (s.radius_top > 0) c["radius_top"] = s.radius_top;
    if (s.cup != 0) c["cup"] = s.cup;
    if (s.inflation != 1.0) c["inflation"] = s.inflation;
    if (s.color) c["color"] = {(*s.color)[0], (*s.color)[1], (*s.color)[2], (*s.color)[3]};
    comps.push_back(c);
  }
  json j = {{"name", doc.name}, {"components", comps}, {"floral_diagram", detail::floral_json(doc.floral)}, {"lod", doc.mapping.lod},
            {"lod_min_ratio", doc.mapping.lod_min_ratio}, {"sink", doc.mapping.sink}};
  if (doc.inflorescence) j["inflorescence"] = detail::inflorescence_json(*doc.inflorescence);
  return j.dump(1);
}

flower::Plant build_plant(const SketchDocument& doc) {
  ComponentSet set;
  for (const ComponentSketch& s : doc.components) set.components.push_back(build_component(s));
  flower::Plant p = map_plant(set, doc.floral, doc.inflorescence ? &*doc.inflorescence : nullptr, doc.mapping);
  p.name = doc.name;
  return p;
}

SketchDocument example_sketch(const std::string& name) {
  SketchDocument doc;
  if (name == "lily" || name == "lily-panicle") {
    doc.name = name == "lily" ? "sketched lily" : "sketched lily panicle";
    doc.components = lily_components();
    doc.floral = lily_diagram();
    if (name == "lily-panicle") doc.inflorescence = named_inflorescence("panicle");
    return doc;
  }
  if (name == "bellflower-raceme") {
    doc.name = "sketched bellflower raceme";
    doc.components.push_back(sheet(OrganKind::Petal, "bell petal", 30.0, 22.0, 0.3, 0.0, 0.5));
    doc.components.back().color = core::Vec4(0.35, 0.3, 0.85, 1.0);
    doc.components.push_back(sheet(OrganKind::Sepal, "sepal", 12.0, 4.0, 0.0, 0.05, 1.1));
    doc.components.push_back(stamen(14.0, 3.0, 1.0, 0.2));
    doc.components.push_back(revolution(OrganKind::Pistil, "pistil", 20.0,
                                        [](double t) { return 0.9 * (1.0 - 0.5 * t) * std::sqrt(std::max(0.0, 1.0 - std::pow(t, 8.0))); }, 0.8));
    doc.components.push_back(revolution(OrganKind::Receptacle, "ovary", 6.0,
                                        [](double t) { return 3.0 * std::pow(std::sin(core::kPi * (0.1 + 0.9 * t)), 0.5); }, 1.5));
    doc.components.push_back(stem(300.0, -12.0, 0.003, 0.002));
    doc.floral.whorls = {Whorl{OrganKind::Sepal, 0.0028, 0.012, 36.0, 15.0, 5, {}},
                         Whorl{OrganKind::Petal, 0.0022, 0.03, 0.0, -58.0, 5, {}},
                         Whorl{OrganKind::Stamen, 0.0012, 0.014, 36.0, -70.0, 5, {}}};
    doc.floral.pistil_size = 0.02;
    InflorescenceDiagram r = named_inflorescence("raceme");
    r.params.degree = 8;
    r.params.internode = 0.026;
    r.params.down_angle = 105.0;
    r.params.branch_length = 0.03;
    r.params.flower_size = 0.016;
    r.params.length_ratio = 0.95;
    r.terminal_flower = true;
    doc.inflorescence = r;
    return doc;
  }
  const std::vector<std::string> names = example_sketch_names();
  std::string msg = "unknown sketch example '" + name + "'" + core::did_you_mean(name, names) + "; known:";
  for (const std::string& n : names) msg += " " + n;
  throw InputError(msg);
}

std::vector<std::string> example_sketch_names() { return {"lily", "lily-panicle", "bellflower-raceme"}; }

}  // namespace anthesis::structure
