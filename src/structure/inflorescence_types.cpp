// The type a diagram is, named as a botanist would name it (paper 002, Fig. 3: the basic types
// and the derived ones), so an editor can say what an edit turned it into.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "structure/inflorescence.h"

namespace anthesis::structure {
namespace {

/// Every branch of the level sessile: no length of its own, by parameter or by edit.
bool all_sessile(const InflorescenceDiagram& d) {
  if (d.params.branch_length > 0.0)
    return std::all_of(d.edits.begin(), d.edits.end(), [](const auto& e) { return e.second.branch_length && *e.second.branch_length == 0.0; }) &&
           static_cast<int>(d.edits.size()) >= branch_count(d);
  return std::none_of(d.edits.begin(), d.edits.end(), [](const auto& e) { return e.second.branch_length && *e.second.branch_length > 0.0; });
}

/// A raceme whose flowers reach one height: their heights spread less than a quarter of the
/// span of the branch roots along the stem.
bool flat_topped(const InflorescenceDiagram& d) {
  if (d.params.degree < 3) return false;
  InflorescenceDiagram level = d;
  level.grafts.clear();
  const InflorescenceLayout l = layout(level);
  double lo = 1e30, hi = -1e30;
  for (const DiagramFlower& f : l.flowers) {
    if (f.id == "stem") continue;
    lo = std::min(lo, f.base.y());
    hi = std::max(hi, f.base.y());
  }
  return hi >= lo && hi - lo < 0.25 * (d.params.degree - 1) * d.params.internode;
}

std::string basic_name(const InflorescenceDiagram& d) {
  switch (d.type) {
    case InflorescenceType::Raceme:
      if (all_sessile(d)) return "spike";
      if (flat_topped(d)) return "corymb";
      return "raceme";
    case InflorescenceType::Umbel: return "umbel";
    case InflorescenceType::Dichasium: return "dichasium";
    case InflorescenceType::Drepanium:
      // One side every node (a sickle), or turning half round each node (a zigzag coil).
      return std::abs(std::fmod(std::abs(d.params.rotation_angle), 360.0) - 180.0) < 30.0 ? "cincinnus" : "drepanium";
  }
  return "raceme";
}

std::string plural(const std::string& name) { return name.back() == 'm' ? name.substr(0, name.size() - 2) + "a" : name + "s"; }

}  // namespace

std::string derived_type_name(const InflorescenceDiagram& d) {
  const std::string base = basic_name(d);
  if (d.grafts.empty()) return base;
  std::set<std::string> kinds;
  for (const Graft& g : d.grafts) kinds.insert(derived_type_name(g.diagram));
  if (kinds.size() > 1) return base + " of mixed inflorescences";
  const std::string child = *kinds.begin();
  if (d.type == InflorescenceType::Raceme && child == "raceme") {
    // Branches that shorten and carry fewer flowers upward: the pyramid of a panicle.
    bool shrinking = d.params.length_ratio < 0.9;
    for (size_t i = 1; i < d.grafts.size() && shrinking; ++i)
      shrinking = d.grafts[i].diagram.params.degree <= d.grafts[i - 1].diagram.params.degree;
    return shrinking ? "panicle" : "compound-raceme";
  }
  if (base == child && (base == "umbel" || base == "raceme")) return "compound-" + base;
  return base + "-of-" + plural(child);
}

}  // namespace anthesis::structure
