#include "structure/edits.h"

#include <cmath>
#include <cstdlib>
#include <vector>

#include "core/error.h"

namespace anthesis::structure {

namespace {

double parse_number(const std::string& s, const std::string& edit) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) throw InputError("edit '" + edit + "': '" + s + "' is not a number");
  return v;
}

std::vector<double> parse_numbers(const std::string& s, size_t count, const std::string& edit) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t comma = s.find(',', pos);
    out.push_back(parse_number(s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos), edit));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (out.size() != count)
    throw InputError("edit '" + edit + "': needs " + std::to_string(count) + " comma-separated numbers, got " + std::to_string(out.size()));
  return out;
}

int parse_index(const std::string& s, const std::string& edit) {
  const double v = parse_number(s, edit);
  if (!(v >= 0 && v <= 1e6) || v != std::floor(v)) throw InputError("edit '" + edit + "': '" + s + "' is not an index (0, 1, ...)");
  return static_cast<int>(v);
}

}  // namespace

InflorescenceDiagram apply_edit(const InflorescenceDiagram& d, std::string_view edit_view, const DiagramResolver& resolve) {
  const std::string edit(edit_view);
  const size_t eq = edit.find('=');
  if (eq == std::string::npos) throw InputError("edit '" + edit + "': expected NAME=VALUE");
  std::string lhs = edit.substr(0, eq);
  const std::string value = edit.substr(eq + 1);
  std::string level;
  if (const size_t colon = lhs.find(':'); colon != std::string::npos) {
    level = lhs.substr(0, colon);
    lhs = lhs.substr(colon + 1);
  }
  int branch = -1;
  if (const size_t at = lhs.find('@'); at != std::string::npos) {
    branch = parse_index(lhs.substr(at + 1), edit);
    lhs = lhs.substr(0, at);
  }
  try {
    if (lhs == "move-bottom") {
      if (!level.empty() || branch >= 0) throw InputError("move-bottom applies to the whole inflorescence");
      return move_stem_bottom(d, parse_number(value, edit));
    }
    if (lhs == "translate") {
      if (!level.empty() || branch >= 0) throw InputError("translate applies to the whole inflorescence");
      const std::vector<double> v = parse_numbers(value, 3, edit);
      return translate(d, Vec3(v[0], v[1], v[2]));
    }
    if (lhs == "drag-flower" || lhs == "drag-flower-all") {
      if (branch < 0) throw InputError("drag-flower needs the branch: drag-flower@B=x,y,z");
      const std::vector<double> v = parse_numbers(value, 3, edit);
      return drag_flower(d, level, branch, Vec3(v[0], v[1], v[2]), lhs == "drag-flower-all");
    }
    if (lhs == "engraft") {
      if (branch < 0) throw InputError("engraft needs the branch: engraft@B=DIAGRAM");
      return engraft(d, level, branch, resolve(value));
    }
    return set_parameter(d, EditTarget{level, branch}, lhs, parse_number(value, edit));
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind("edit '", 0) == 0) throw;
    throw InputError("edit '" + edit + "': " + msg);
  }
}

FloralDiagram apply_edit(const FloralDiagram& d, std::string_view edit_view) {
  const std::string edit(edit_view);
  const size_t eq = edit.find('=');
  if (eq == std::string::npos) throw InputError("edit '" + edit + "': expected RING.PARAM=VALUE");
  const std::string lhs = edit.substr(0, eq), value = edit.substr(eq + 1);
  try {
    if (lhs == "center") {
      const std::vector<double> v = parse_numbers(value, 2, edit);
      return move_center(d, core::Vec2(v[0], v[1]));
    }
    if (lhs == "pistil.size") return set_parameter(d, -1, -1, FloralParam::PistilSize, parse_number(value, edit));
    const size_t dot = lhs.rfind('.');
    if (dot == std::string::npos) throw InputError("expected RING.PARAM (e.g. petal.size)");
    std::string ring = lhs.substr(0, dot);
    const std::string pname = lhs.substr(dot + 1);
    const auto param = floral_param_from_name(pname);
    if (!param || *param == FloralParam::PistilSize)
      throw InputError("'" + pname + "' is not a ring parameter (distance, size, rotation, down_angle, count)");
    int element = -1;
    if (const size_t br = ring.find('['); br != std::string::npos) {
      if (ring.back() != ']') throw InputError("'" + ring + "': an element is written [i]");
      element = parse_index(ring.substr(br + 1, ring.size() - br - 2), edit);
      ring = ring.substr(0, br);
    }
    int whorl = -1;
    if (ring.rfind("ring", 0) == 0) {
      whorl = parse_index(ring.substr(4), edit);
    } else {
      int nth = 0;
      if (const size_t hash = ring.find('#'); hash != std::string::npos) {
        nth = parse_index(ring.substr(hash + 1), edit);
        ring = ring.substr(0, hash);
      }
      const auto kind = flower::organ_kind_from_name(ring);
      if (!kind) throw InputError("'" + ring + "' is not petal, sepal, stamen or ringK");
      for (size_t k = 0; k < d.whorls.size(); ++k)
        if (d.whorls[k].kind == *kind && nth-- == 0) {
          whorl = static_cast<int>(k);
          break;
        }
      if (whorl < 0) throw InputError("the floral diagram has no such " + ring + " ring");
    }
    return set_parameter(d, whorl, element, *param, parse_number(value, edit));
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind("edit '", 0) == 0) throw;
    throw InputError("edit '" + edit + "': " + msg);
  }
}

namespace {
/// Passes over the edits not yet applied, applying each the diagram allows, until none is left
/// or a pass applies none: then the first still refused throws, tried after the others.
template <class Diagram, class Apply>
Diagram apply_together(Diagram d, const std::vector<std::string>& edits, const Apply& apply) {
  std::vector<std::string> left = edits;
  while (!left.empty()) {
    std::vector<std::string> refused;
    std::string errors;
    for (const std::string& e : left) {
      try {
        d = apply(d, e);
      } catch (const InputError& err) {
        errors += (errors.empty() ? "" : "; ") + std::string(err.what());
        refused.push_back(e);
      }
    }
    if (refused.size() == left.size()) {
      if (edits.size() > 1) errors += " (each tried after the other edits too)";
      throw InputError(errors);
    }
    left = std::move(refused);
  }
  return d;
}
}  // namespace

InflorescenceDiagram apply_edits(const InflorescenceDiagram& d, const std::vector<std::string>& edits, const DiagramResolver& resolve) {
  return apply_together(d, edits, [&](const InflorescenceDiagram& x, const std::string& e) { return apply_edit(x, e, resolve); });
}

FloralDiagram apply_edits(const FloralDiagram& d, const std::vector<std::string>& edits) {
  return apply_together(d, edits, [](const FloralDiagram& x, const std::string& e) { return apply_edit(x, e); });
}

}  // namespace anthesis::structure
