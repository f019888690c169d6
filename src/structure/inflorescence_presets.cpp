// The named inflorescences of paper 002 (Fig. 3): the four basic types, their relatives, and
// compounds built by engrafting one diagram onto the branches of another.
#include <string>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "structure/inflorescence.h"

namespace anthesis::structure {

using core::deg_to_rad;

InflorescenceDiagram named_inflorescence(std::string_view name) {
  using T = InflorescenceType;
  InflorescenceDiagram d;
  auto racemose = [](int n, double hb, double hd) {
    InflorescenceDiagram r;
    r.params.degree = n;
    r.params.base_length = hb;
    r.params.internode = hd;
    return r;
  };
  if (name == "raceme") return d;
  if (name == "umbel") {
    d.type = T::Umbel;
    d.params = {Vec3::Zero(), 0.25, 0.1, 0.01, 0.07, 40.0, 36.0, 0.012, 1.0, 1.0, 10};
    return d;
  }
  if (name == "dichasium") {
    d.type = T::Dichasium;
    d.params = {Vec3::Zero(), 0.2, 0.1, 0.03, 0.06, 40.0, 90.0, 0.016, 0.8, 0.85, 3};
    return d;
  }
  if (name == "drepanium") {
    d.type = T::Drepanium;
    d.params = {Vec3::Zero(), 0.2, 0.1, 0.03, 0.04, 35.0, 0.0, 0.012, 0.88, 0.92, 6};
    return d;
  }
  if (name == "cincinnus") {
    d = named_inflorescence("drepanium");
    d.params.rotation_angle = 180.0;
    return d;
  }
  if (name == "spike") {
    d = racemose(14, 0.08, 0.012);
    d.params.branch_length = 0.0;
    d.params.down_angle = 70.0;
    d.params.flower_size = 0.009;
    d.params.size_ratio = 0.97;
    d.terminal_flower = true;
    return d;
  }
  if (name == "corymb") {
    // Lower branches longer so that every flower reaches the same height (edits per branch).
    d = racemose(6, 0.14, 0.025);
    d.params.down_angle = 35.0;
    d.terminal_flower = true;
    const double top = d.params.stem_height;
    for (int i = 0; i < d.params.degree; ++i) {
      const double root = d.params.base_length + i * d.params.internode;
      BranchEdit e;
      e.branch_length = (top - root) / std::cos(deg_to_rad(d.params.down_angle));
      d.edits.emplace_back(i, e);
    }
    return d;
  }
  if (name == "panicle" || name == "compound-raceme") {
    const bool panicle = name == "panicle";
    d = racemose(5, 0.1, 0.045);
    d.params.branch_length = 0.12;
    d.params.length_ratio = panicle ? 0.78 : 0.95;
    d.params.down_angle = 50.0;
    d.terminal_flower = true;
    for (int i = 0; i < d.params.degree; ++i) {
      InflorescenceDiagram c = racemose(panicle ? 5 - i : 5, 0.08, 0.045);
      c.params.branch_length = 0.06;
      c.params.flower_size = 0.035;
      c.params.down_angle = 45.0;
      c.terminal_flower = true;
      if (panicle && c.params.degree < 2) continue;
      d.grafts.push_back({i, c});
    }
    return d;
  }
  if (name == "compound-umbel") {
    d = named_inflorescence("umbel");
    d.params.degree = 8;
    d.params.rotation_angle = 45.0;
    d.params.branch_length = 0.1;
    d.params.down_angle = 35.0;
    InflorescenceDiagram c = named_inflorescence("umbel");
    c.params.stem_height = 0.1;
    c.params.branch_length = 0.025;
    c.params.flower_size = 0.006;
    c.params.base_length = 0.05;
    for (int i = 0; i < d.params.degree; ++i) d.grafts.push_back({i, c});
    return d;
  }
  if (name == "raceme-of-umbels") {
    d = racemose(5, 0.1, 0.045);
    d.params.branch_length = 0.09;
    d.terminal_flower = false;
    InflorescenceDiagram c = named_inflorescence("umbel");
    c.params.degree = 6;
    c.params.rotation_angle = 60.0;
    c.params.stem_height = 0.15;
    c.params.branch_length = 0.05;
    c.params.flower_size = 0.02;
    for (int i = 0; i < d.params.degree; ++i) d.grafts.push_back({i, c});
    return d;
  }
  if (name == "drepanium-of-dichasia") {
    d = named_inflorescence("drepanium");
    d.params.degree = 4;
    d.params.branch_length = 0.08;
    InflorescenceDiagram c = named_inflorescence("dichasium");
    c.params.degree = 2;
    c.params.stem_height = 0.12;
    for (int i = 0; i < d.params.degree; ++i) d.grafts.push_back({i, c});
    return d;
  }
  const std::vector<std::string> names = inflorescence_names();
  std::string msg = "unknown inflorescence '" + std::string(name) + "'" + core::did_you_mean(name, names) + "; known:";
  for (const std::string& n : names) msg += " " + n;
  throw InputError(msg);
}

std::vector<std::string> inflorescence_names() {
  return {"raceme", "umbel",        "dichasium",       "drepanium",       "spike",     "corymb",
          "panicle", "compound-raceme", "compound-umbel", "cincinnus", "raceme-of-umbels", "drepanium-of-dichasia"};
}

}  // namespace anthesis::structure
