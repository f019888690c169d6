// The structure panel's routes (paper 002): inflorescence and floral diagrams edited by
// gestures (one-line edits, structure/edits.h), the type a diagram has become, organs built
// from two strokes, and whole sketches.
#include "api.h"
#include "core/base64.h"
#include "core/error.h"
#include "io/gltf.h"
#include "structure/document.h"
#include "structure/edits.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"
#include "structure/mapping.h"
#include "structure/sketch.h"

namespace anthesis::studio {
using nlohmann::json;

namespace {

json vec(const core::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

/// The "edits" of a request: a list of one-line edits (at most 200).
std::vector<std::string> edits_of(const json& j) {
  std::vector<std::string> edits;
  if (!j.contains("edits")) return edits;
  if (!j["edits"].is_array() || j["edits"].size() > 200) throw InputError("'edits' must be a list of at most 200 edits");
  for (const json& e : j["edits"]) {
    if (!e.is_string()) throw InputError("each edit is a string such as \"Hs=0.4\"");
    edits.push_back(e.get<std::string>());
  }
  return edits;
}

json layout_json(const structure::InflorescenceDiagram& d) {
  const structure::InflorescenceLayout l = structure::layout(d);
  json axes = json::array(), flowers = json::array();
  for (const structure::DiagramAxis& a : l.axes)
    axes.push_back({{"id", a.id}, {"parent", a.parent}, {"start", vec(a.start)}, {"end", vec(a.end)}, {"stem", a.is_stem}, {"depth", a.depth}});
  for (const structure::DiagramFlower& f : l.flowers)
    flowers.push_back({{"id", f.id}, {"axis", f.axis}, {"base", vec(f.base)}, {"size", f.size}});
  return {{"axes", axes}, {"flowers", flowers}};
}

/// The lily's drawn components, built once: what a floral diagram is previewed with.
const structure::ComponentSet& lily_components() {
  static const structure::ComponentSet set = [] {
    structure::ComponentSet s;
    for (const structure::ComponentSketch& c : structure::example_sketch("lily").components) s.components.push_back(structure::build_component(c));
    return s;
  }();
  return set;
}

structure::Stroke stroke_of(const json& j) {
  if (!j.is_array() || j.size() < 2 || j.size() > 5000) throw InputError("a stroke is a list of 2 to 5000 points [x, y]");
  structure::Stroke s;
  for (const json& p : j) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) throw InputError("a stroke point is [x, y] in millimetres");
    s.points.emplace_back(p[0].get<double>(), p[1].get<double>());
    if (!s.points.back().allFinite() || s.points.back().cwiseAbs().maxCoeff() > 1e5) throw InputError("a stroke point must be finite and within 100 m");
  }
  return s;
}

}  // namespace

void add_structure_routes(httplib::Server& server, Context&) {
  server.Get("/api/structure/inflorescences", [](const httplib::Request&, httplib::Response& res) {
    send_json(res, structure::inflorescence_names());
  });

  // {"name": "raceme"} or {"diagram": {...}}, with "edits": [...] applied as one change.
  server.Post("/api/structure/inflorescence", [](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    structure::InflorescenceDiagram d = j.contains("diagram") ? structure::inflorescence_from_json(j["diagram"].dump(), "diagram")
                                                               : structure::named_inflorescence(string_field(j, "name", "raceme"));
    d = structure::apply_edits(d, edits_of(j));
    structure::check(d);
    json out = layout_json(d);
    out["diagram"] = json::parse(structure::inflorescence_to_json(d));
    out["type"] = structure::derived_type_name(d);
    out["basic_type"] = std::string(structure::inflorescence_type_name(d.type));
    out["branches"] = structure::branch_count(d);
    send_json(res, out);
  });

  // {"diagram": {...}} (default Fig. 5a) with "edits"; the answer holds every element's site
  // and the flower mapped from the lily's components, as base64 GLB.
  server.Post("/api/structure/floral", [](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    structure::FloralDiagram d = j.contains("diagram") ? structure::floral_from_json(j["diagram"].dump(), "diagram") : structure::FloralDiagram{};
    d = structure::apply_edits(d, edits_of(j));
    structure::check(d);
    json sites = json::array();
    for (const structure::FloralSite& s : structure::layout(d))
      sites.push_back({{"kind", std::string(flower::organ_kind_name(s.kind))}, {"whorl", s.whorl}, {"index", s.index},
                       {"base", vec(s.base)}, {"direction", vec(s.direction)}, {"size", s.size}});
    json out = {{"diagram", json::parse(structure::floral_to_json(d))}, {"sites", sites}};
    if (j.value("model", true)) out["glb"] = core::base64_encode(io::gltf_bytes(structure::map_flower(lily_components(), d)));
    send_json(res, out);
  });

  // One organ from its strokes as it is drawn: {"kind": "petal", "strokes": [[[x, y], ...], ...]}
  // in millimetres on the drawing plane (x right, y up).
  server.Post("/api/structure/component", [](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    structure::ComponentSketch c;
    const std::string kind = string_field(j, "kind", "petal");
    const auto k = flower::organ_kind_from_name(kind);
    if (!k) throw InputError("'kind' " + kind.substr(0, 40) + " is not an organ kind");
    c.kind = *k;
    if (!j.contains("strokes") || !j["strokes"].is_array() || j["strokes"].empty() || j["strokes"].size() > 8)
      throw InputError("'strokes' must be a list of 1 to 8 strokes");
    for (const json& s : j["strokes"]) c.strokes.push_back(stroke_of(s));
    c.cup = number_field(j, "cup", 0.0, -1.0, 1.0);
    const structure::Component built = structure::build_component(c);
    flower::Plant p;
    p.name = "sketched " + kind;
    flower::Organ o;
    o.kind = built.kind;
    o.mesh = built.mesh;
    o.material = built.material;
    p.organs.push_back(std::move(o));
    res.set_header("X-Anthesis-Triangles", std::to_string(built.mesh.triangle_count()));
    res.set_header("X-Anthesis-Length-Mm", std::to_string(built.length * 1000.0));
    send_bytes(res, io::gltf_bytes(p), "model/gltf-binary");
  });

  server.Get("/api/structure/sketch/example", [](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.has_param("name") ? req.get_param_value("name") : "lily";
    res.set_content(structure::sketch_to_json(structure::example_sketch(name)), "application/json");
  });

  // A whole sketch document (document.h) into its plant.
  server.Post("/api/structure/sketch", [](const httplib::Request& req, httplib::Response& res) {
    const structure::SketchDocument doc = structure::sketch_from_json(req.body, "sketch");
    const flower::Plant plant = structure::build_plant(doc);
    res.set_header("X-Anthesis-Triangles", std::to_string(plant.triangle_count()));
    res.set_header("X-Anthesis-Organs", std::to_string(plant.organs.size()));
    send_bytes(res, io::gltf_bytes(plant), "model/gltf-binary");
  });
}

}  // namespace anthesis::studio
