// Inflorescence diagrams as JSON, and the helpers the diagram and sketch readers share (through
// the project's one JSON reader, which names the JSON path of every problem).
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "structure/diagram_json.h"
#include "structure/inflorescence.h"

namespace anthesis::structure {

namespace detail {

// The helpers read through the project's one JSON reader (core/json_reader.h), which names the
// JSON path of every problem.

nlohmann::json parse(const std::string& text, const std::string& what) { return core::parse_json(text, what); }

double number(const nlohmann::json& j, const char* key, double fallback, const std::string& what) {
  return core::JsonReader(j, what).number_or(key, fallback);
}

int whole_index(const nlohmann::json& j, const char* key, const std::string& what) {
  return static_cast<int>(core::JsonReader(j, what).at(key).integer(0, 1000000));
}

void check_keys(const nlohmann::json& j, std::initializer_list<const char*> allowed, const std::string& what) {
  core::JsonReader(j, what).check_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

InflorescenceDiagram inflorescence_from_json(const nlohmann::json& j, const std::string& what) {
  check_keys(j, {"preset", "type", "P0", "Hs", "Hb", "Hd", "Lb", "av", "ar", "Rb", "rL", "rR", "N", "terminal_flower", "edits", "grafts"},
             what);
  InflorescenceDiagram d;
  if (j.contains("preset")) {
    if (!j["preset"].is_string()) throw InputError(what + ".preset must be a name");
    d = named_inflorescence(j["preset"].get<std::string>());
  }
  if (j.contains("type")) {
    const auto t = j["type"].is_string() ? inflorescence_type_from_name(j["type"].get<std::string>()) : std::nullopt;
    if (!t) throw InputError(what + ".type = " + j["type"].dump() + " is not raceme, umbel, dichasium or drepanium");
    d.type = *t;
  }
  InflorescenceParams& p = d.params;
  if (j.contains("P0")) {
    const nlohmann::json& r = j["P0"];
    if (!r.is_array() || r.size() != 3) throw InputError(what + ".P0 must be [x, y, z]");
    for (int k = 0; k < 3; ++k) {
      if (!r[static_cast<size_t>(k)].is_number()) throw InputError(what + ".P0 must be [x, y, z]");
      p.root[k] = r[static_cast<size_t>(k)].get<double>();
    }
  }
  p.stem_height = number(j, "Hs", p.stem_height, what);
  p.base_length = number(j, "Hb", p.base_length, what);
  p.internode = number(j, "Hd", p.internode, what);
  p.branch_length = number(j, "Lb", p.branch_length, what);
  p.down_angle = number(j, "av", p.down_angle, what);
  p.rotation_angle = number(j, "ar", p.rotation_angle, what);
  p.flower_size = number(j, "Rb", p.flower_size, what);
  p.length_ratio = number(j, "rL", p.length_ratio, what);
  p.size_ratio = number(j, "rR", p.size_ratio, what);
  const double n = number(j, "N", p.degree, what);
  if (n != std::round(n) || std::abs(n) > 1e6) throw InputError(what + ".N = " + core::format_number(n) + " must be a whole number");
  p.degree = static_cast<int>(n);
  if (j.contains("terminal_flower")) {
    if (!j["terminal_flower"].is_boolean()) throw InputError(what + ".terminal_flower must be true or false");
    d.terminal_flower = j["terminal_flower"].get<bool>();
  }
  if (j.contains("edits")) {
    if (!j["edits"].is_array()) throw InputError(what + ".edits must be an array");
    d.edits.clear();
    for (size_t k = 0; k < j["edits"].size(); ++k) {
      const nlohmann::json& e = j["edits"][k];
      const std::string w = what + ".edits[" + std::to_string(k) + "]";
      check_keys(e, {"branch", "Lb", "av", "ar", "Rb"}, w);
      const int branch = whole_index(e, "branch", w);
      BranchEdit be;
      if (e.contains("Lb")) be.branch_length = number(e, "Lb", 0, w);
      if (e.contains("av")) be.down_angle = number(e, "av", 0, w);
      if (e.contains("ar")) be.rotation_angle = number(e, "ar", 0, w);
      if (e.contains("Rb")) be.flower_size = number(e, "Rb", 0, w);
      d.edits.emplace_back(branch, be);
    }
  }
  if (j.contains("grafts")) {
    if (!j["grafts"].is_array()) throw InputError(what + ".grafts must be an array");
    d.grafts.clear();
    for (size_t k = 0; k < j["grafts"].size(); ++k) {
      const nlohmann::json& g = j["grafts"][k];
      const std::string w = what + ".grafts[" + std::to_string(k) + "]";
      check_keys(g, {"branch", "diagram"}, w);
      const int branch = whole_index(g, "branch", w);
      if (!g.contains("diagram")) throw InputError(w + ".diagram is missing");
      d.grafts.push_back({branch, inflorescence_from_json(g["diagram"], w + ".diagram")});
    }
  }
  return d;
}

nlohmann::json inflorescence_json(const InflorescenceDiagram& d) {
  const InflorescenceParams& p = d.params;
  nlohmann::json j = {{"type", std::string(inflorescence_type_name(d.type))},
                      {"P0", {p.root.x(), p.root.y(), p.root.z()}},
                      {"Hs", p.stem_height},
                      {"Hb", p.base_length},
                      {"Hd", p.internode},
                      {"Lb", p.branch_length},
                      {"av", p.down_angle},
                      {"ar", p.rotation_angle},
                      {"Rb", p.flower_size},
                      {"rL", p.length_ratio},
                      {"rR", p.size_ratio},
                      {"N", p.degree},
                      {"terminal_flower", d.terminal_flower}};
  if (!d.edits.empty()) {
    nlohmann::json es = nlohmann::json::array();
    for (const auto& [i, e] : d.edits) {
      nlohmann::json x = {{"branch", i}};
      if (e.branch_length) x["Lb"] = *e.branch_length;
      if (e.down_angle) x["av"] = *e.down_angle;
      if (e.rotation_angle) x["ar"] = *e.rotation_angle;
      if (e.flower_size) x["Rb"] = *e.flower_size;
      es.push_back(x);
    }
    j["edits"] = es;
  }
  if (!d.grafts.empty()) {
    nlohmann::json gs = nlohmann::json::array();
    for (const Graft& g : d.grafts) gs.push_back({{"branch", g.branch}, {"diagram", inflorescence_json(g.diagram)}});
    j["grafts"] = gs;
  }
  return j;
}

}  // namespace detail

InflorescenceDiagram inflorescence_from_json(const std::string& text, const std::string& what) {
  InflorescenceDiagram d = detail::inflorescence_from_json(detail::parse(text, what), what);
  try {
    check(d);
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
  return d;
}

std::string inflorescence_to_json(const InflorescenceDiagram& d) { return detail::inflorescence_json(d).dump(2); }

}  // namespace anthesis::structure
