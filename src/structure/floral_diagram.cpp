#include "structure/floral_diagram.h"

#include <cmath>

#include "core/check.h"
#include "core/error.h"
#include "structure/diagram_json.h"

namespace anthesis::structure {

using core::deg_to_rad;
using core::Vec3;
using flower::OrganKind;

namespace {

const WhorlEdit* find_edit(const Whorl& w, int index) {
  for (const auto& [i, e] : w.edits)
    if (i == index) return &e;
  return nullptr;
}

WhorlEdit& edit_of(Whorl& w, int index) {
  for (auto& [i, e] : w.edits)
    if (i == index) return e;
  w.edits.emplace_back(index, WhorlEdit{});
  return w.edits.back().second;
}

void check_values(const std::string& w, double distance, double size, double rotation, double down) {
  core::require_range(w + ".distance", distance, 0.0, 10.0);
  core::require_range(w + ".size", size, 1e-6, 10.0);
  core::require_range(w + ".rotation", rotation, -360.0, 360.0);
  core::require_range(w + ".down_angle", down, -90.0, 90.0);
}

}  // namespace

void check(const FloralDiagram& d) {
  if (d.whorls.empty()) throw InputError("floral diagram: no rings (whorls)");
  for (size_t k = 0; k < d.whorls.size(); ++k) {
    const Whorl& w = d.whorls[k];
    const std::string name = "whorls[" + std::to_string(k) + "]";
    if (w.kind != OrganKind::Petal && w.kind != OrganKind::Sepal && w.kind != OrganKind::Stamen)
      throw InputError(name + ".kind = " + std::string(flower::organ_kind_name(w.kind)) + " is not petal, sepal or stamen");
    check_values(name, w.distance, w.size, w.rotation, w.down_angle);
    core::require_range(name + ".count", w.count, 1, 200);
    for (size_t k2 = 0; k2 < w.edits.size(); ++k2) {
      const auto& [i, e] = w.edits[k2];
      const std::string en = name + ".edits[" + std::to_string(k2) + "] (element " + std::to_string(i) + ")";
      if (i < 0 || i >= w.count) throw InputError(en + ": the ring has " + std::to_string(w.count) + " elements");
      for (size_t k3 = 0; k3 < k2; ++k3)
        if (w.edits[k3].first == i) throw InputError(en + ": two edits of one element (merge them)");
      check_values(en, e.distance.value_or(w.distance), e.size.value_or(w.size), e.rotation.value_or(w.rotation),
                   e.down_angle.value_or(w.down_angle));
    }
  }
  if (!d.pistil_center.allFinite()) throw InputError("pistil.center is not finite");
  core::require_range("pistil.center", d.pistil_center.norm(), 0.0, 10.0);
  core::require_range("pistil.size", d.pistil_size, 1e-6, 10.0);
}

std::vector<FloralSite> layout(const FloralDiagram& d) {
  check(d);
  std::vector<FloralSite> out;
  const Vec3 centre(d.pistil_center.x(), 0.0, d.pistil_center.y());
  for (size_t k = 0; k < d.whorls.size(); ++k) {
    const Whorl& w = d.whorls[k];
    for (int i = 0; i < w.count; ++i) {
      const WhorlEdit* e = find_edit(w, i);
      const double rot = e && e->rotation ? *e->rotation : w.rotation + 360.0 * i / w.count;
      const double dist = e && e->distance ? *e->distance : w.distance;
      const double down = deg_to_rad(e && e->down_angle ? *e->down_angle : w.down_angle);
      const double a = deg_to_rad(rot);
      // Right-handed about the flower axis (+Y), as the inflorescence's azimuths turn.
      const Vec3 radial(std::cos(a), 0.0, -std::sin(a));
      FloralSite s;
      s.kind = w.kind;
      s.whorl = static_cast<int>(k);
      s.index = i;
      s.base = centre + dist * radial;
      s.direction = (std::cos(down) * radial - std::sin(down) * Vec3::UnitY()).normalized();
      s.normal = (std::sin(down) * radial + std::cos(down) * Vec3::UnitY()).normalized();
      s.size = e && e->size ? *e->size : w.size;
      out.push_back(s);
    }
  }
  FloralSite pistil;
  pistil.kind = OrganKind::Pistil;
  pistil.base = centre;
  pistil.direction = Vec3::UnitY();
  pistil.normal = Vec3::UnitX();
  pistil.size = d.pistil_size;
  out.push_back(pistil);
  return out;
}

std::optional<FloralParam> floral_param_from_name(std::string_view name) {
  if (name == "distance") return FloralParam::Distance;
  if (name == "size") return FloralParam::Size;
  if (name == "rotation") return FloralParam::Rotation;
  if (name == "down_angle") return FloralParam::DownAngle;
  if (name == "count") return FloralParam::Count;
  if (name == "pistil_size") return FloralParam::PistilSize;
  return std::nullopt;
}

FloralDiagram set_parameter(const FloralDiagram& d, int whorl, int element, FloralParam param, double value) {
  if (!std::isfinite(value)) throw InputError("floral diagram: the value is not finite");
  FloralDiagram out = d;
  if (param == FloralParam::PistilSize) {
    out.pistil_size = value;
    check(out);
    return out;
  }
  if (whorl < 0 || whorl >= static_cast<int>(out.whorls.size()))
    throw InputError("floral diagram: ring " + std::to_string(whorl) + " does not exist (there are " +
                     std::to_string(out.whorls.size()) + ")");
  Whorl& w = out.whorls[static_cast<size_t>(whorl)];
  if (element >= 0) {
    if (element >= w.count)
      throw InputError("floral diagram: ring " + std::to_string(whorl) + " has " + std::to_string(w.count) + " elements, not " +
                       std::to_string(element + 1));
    WhorlEdit& e = edit_of(w, element);
    switch (param) {
      case FloralParam::Distance: e.distance = value; break;
      case FloralParam::Size: e.size = value; break;
      case FloralParam::Rotation: e.rotation = value; break;
      case FloralParam::DownAngle: e.down_angle = value; break;
      default: throw InputError("floral diagram: count belongs to a ring, not to one element");
    }
  } else {
    switch (param) {
      case FloralParam::Distance: w.distance = value; break;
      case FloralParam::Size: w.size = value; break;
      case FloralParam::Rotation: w.rotation = value; break;
      case FloralParam::DownAngle: w.down_angle = value; break;
      case FloralParam::Count:
        if (value != std::round(value) || std::abs(value) > 1e6)
          throw InputError("floral diagram: count = " + std::to_string(value) + " must be a whole number");
        w.count = static_cast<int>(value);
        break;
      default: break;
    }
  }
  check(out);
  return out;
}

FloralDiagram move_center(const FloralDiagram& d, const core::Vec2& offset) {
  FloralDiagram out = d;
  out.pistil_center += offset;
  check(out);
  return out;
}

int find_whorl(const FloralDiagram& d, OrganKind kind) {
  for (size_t k = 0; k < d.whorls.size(); ++k)
    if (d.whorls[k].kind == kind) return static_cast<int>(k);
  return -1;
}

namespace detail {

FloralDiagram floral_from_json(const nlohmann::json& j, const std::string& what) {
  check_keys(j, {"whorls", "pistil"}, what);
  FloralDiagram d;
  if (j.contains("whorls")) {
    if (!j["whorls"].is_array()) throw InputError(what + ".whorls must be an array");
    d.whorls.clear();
    for (size_t k = 0; k < j["whorls"].size(); ++k) {
      const nlohmann::json& x = j["whorls"][k];
      const std::string w = what + ".whorls[" + std::to_string(k) + "]";
      check_keys(x, {"kind", "distance", "size", "rotation", "down_angle", "count", "edits"}, w);
      Whorl r;
      if (x.contains("kind")) {
        const auto kind = x["kind"].is_string() ? flower::organ_kind_from_name(x["kind"].get<std::string>()) : std::nullopt;
        if (!kind) throw InputError(w + ".kind = " + x["kind"].dump() + " is not petal, sepal or stamen");
        r.kind = *kind;
      }
      r.distance = number(x, "distance", r.distance, w);
      r.size = number(x, "size", r.size, w);
      r.rotation = number(x, "rotation", r.rotation, w);
      r.down_angle = number(x, "down_angle", r.down_angle, w);
      const double count = number(x, "count", r.count, w);
      if (count != std::round(count) || std::abs(count) > 1e6) throw InputError(w + ".count must be a whole number");
      r.count = static_cast<int>(count);
      if (x.contains("edits")) {
        if (!x["edits"].is_array()) throw InputError(w + ".edits must be an array");
        for (size_t e = 0; e < x["edits"].size(); ++e) {
          const nlohmann::json& y = x["edits"][e];
          const std::string en = w + ".edits[" + std::to_string(e) + "]";
          check_keys(y, {"index", "distance", "size", "rotation", "down_angle"}, en);
          const int index = whole_index(y, "index", en);
          WhorlEdit we;
          if (y.contains("distance")) we.distance = number(y, "distance", 0, en);
          if (y.contains("size")) we.size = number(y, "size", 0, en);
          if (y.contains("rotation")) we.rotation = number(y, "rotation", 0, en);
          if (y.contains("down_angle")) we.down_angle = number(y, "down_angle", 0, en);
          r.edits.emplace_back(index, we);
        }
      }
      d.whorls.push_back(r);
    }
  }
  if (j.contains("pistil")) {
    const nlohmann::json& p = j["pistil"];
    check_keys(p, {"center", "size"}, what + ".pistil");
    if (p.contains("center")) {
      const nlohmann::json& c = p["center"];
      if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number())
        throw InputError(what + ".pistil.center must be [x, z]");
      d.pistil_center = core::Vec2(c[0].get<double>(), c[1].get<double>());
    }
    d.pistil_size = number(p, "size", d.pistil_size, what + ".pistil");
  }
  return d;
}

nlohmann::json floral_json(const FloralDiagram& d) {
  nlohmann::json ws = nlohmann::json::array();
  for (const Whorl& w : d.whorls) {
    nlohmann::json x = {{"kind", std::string(flower::organ_kind_name(w.kind))},
                        {"distance", w.distance},
                        {"size", w.size},
                        {"rotation", w.rotation},
                        {"down_angle", w.down_angle},
                        {"count", w.count}};
    if (!w.edits.empty()) {
      nlohmann::json es = nlohmann::json::array();
      for (const auto& [i, e] : w.edits) {
        nlohmann::json y = {{"index", i}};
        if (e.distance) y["distance"] = *e.distance;
        if (e.size) y["size"] = *e.size;
        if (e.rotation) y["rotation"] = *e.rotation;
        if (e.down_angle) y["down_angle"] = *e.down_angle;
        es.push_back(y);
      }
      x["edits"] = es;
    }
    ws.push_back(x);
  }
  return {{"whorls", ws}, {"pistil", {{"center", {d.pistil_center.x(), d.pistil_center.y()}}, {"size", d.pistil_size}}}};
}

}  // namespace detail

FloralDiagram floral_from_json(const std::string& text, const std::string& what) {
  FloralDiagram d = detail::floral_from_json(detail::parse(text, what), what);
  try {
    check(d);
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
  return d;
}

std::string floral_to_json(const FloralDiagram& d) { return detail::floral_json(d).dump(2); }

}  // namespace anthesis::structure
