#include "eval/organs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/mesh_edges.h"

namespace anthesis::eval {
namespace {

using flower::OrganKind;

Vec3 area_centroid(const core::TriangleMesh& m) {
  Vec3 c = Vec3::Zero();
  double total = 0;
  for (int t = 0; t < m.triangle_count(); ++t) {
    const auto& tri = m.triangles[static_cast<size_t>(t)];
    const double a = m.triangle_area(t);
    c += a * (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0;
    total += a;
  }
  return total > 0 ? Vec3(c / total) : Vec3::Zero();
}

// The assignment of rows to columns of least total cost (Hungarian method with potentials,
// O(n^2 m)); rows <= columns. Returns the column of each row.
std::vector<int> assign(const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(cost.size());
  const int m = n ? static_cast<int>(cost[0].size()) : 0;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<size_t>(n) + 1, 0), v(static_cast<size_t>(m) + 1, 0);
  std::vector<int> p(static_cast<size_t>(m) + 1, 0), way(static_cast<size_t>(m) + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<size_t>(m) + 1, inf);
    std::vector<bool> used(static_cast<size_t>(m) + 1, false);
    do {
      used[static_cast<size_t>(j0)] = true;
      const int i0 = p[static_cast<size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[static_cast<size_t>(j)]) continue;
        const double cur = cost[static_cast<size_t>(i0 - 1)][static_cast<size_t>(j - 1)] - u[static_cast<size_t>(i0)] - v[static_cast<size_t>(j)];
        if (cur < minv[static_cast<size_t>(j)]) {
          minv[static_cast<size_t>(j)] = cur;
          way[static_cast<size_t>(j)] = j0;
        }
        if (minv[static_cast<size_t>(j)] < delta) {
          delta = minv[static_cast<size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[static_cast<size_t>(j)]) {
          u[static_cast<size_t>(p[static_cast<size_t>(j)])] += delta;
          v[static_cast<size_t>(j)] -= delta;
        } else {
          minv[static_cast<size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<size_t>(j0)];
      p[static_cast<size_t>(j0)] = p[static_cast<size_t>(j1)];
      j0 = j1;
    } while (j0);
  }
  std::vector<int> row(static_cast<size_t>(n), -1);
  for (int j = 1; j <= m; ++j) {
    if (p[static_cast<size_t>(j)] > 0) row[static_cast<size_t>(p[static_cast<size_t>(j)] - 1)] = j - 1;
  }
  return row;
}

bool is_shaft(OrganKind k) {
  return k == OrganKind::Stem || k == OrganKind::Pistil || k == OrganKind::Stamen || k == OrganKind::Receptacle;
}


}  // namespace

namespace {
std::vector<OrganMatch> match_world(const flower::Plant& truth, const flower::Plant& other, const std::vector<core::TriangleMesh>& wt,
                                    const std::vector<core::TriangleMesh>& wo) {
  std::vector<OrganMatch> out;
  for (OrganKind kind : flower::kAllOrganKinds) {
    std::vector<int> t, o;
    for (int i = 0; i < static_cast<int>(truth.organs.size()); ++i) {
      if (truth.organs[static_cast<size_t>(i)].kind == kind && !wt[static_cast<size_t>(i)].empty()) t.push_back(i);
    }
    for (int i = 0; i < static_cast<int>(other.organs.size()); ++i) {
      if (other.organs[static_cast<size_t>(i)].kind == kind && !wo[static_cast<size_t>(i)].empty()) o.push_back(i);
    }
    // Organ names are a kind and a rank (`petal.3`), which says nothing about which petal a
    // reconstruction's third one is: organs match by least total centroid distance.
    const std::vector<int>& t_rest = t;
    const std::vector<int>& o_left = o;
    if (t_rest.empty() || o_left.empty()) continue;
    // The rest by least total centroid distance; the smaller side is the rows.
    const bool rows_truth = t_rest.size() <= o_left.size();
    const std::vector<int>& rows = rows_truth ? t_rest : o_left;
    const std::vector<int>& cols = rows_truth ? o_left : t_rest;
    std::vector<Vec3> row_centre, col_centre;
    for (int i : rows) row_centre.push_back(area_centroid(rows_truth ? wt[static_cast<size_t>(i)] : wo[static_cast<size_t>(i)]));
    for (int i : cols) col_centre.push_back(area_centroid(rows_truth ? wo[static_cast<size_t>(i)] : wt[static_cast<size_t>(i)]));
    std::vector<std::vector<double>> cost(rows.size(), std::vector<double>(cols.size()));
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t c = 0; c < cols.size(); ++c) cost[r][c] = (row_centre[r] - col_centre[c]).norm();
    const std::vector<int> col = assign(cost);
    for (size_t r = 0; r < rows.size(); ++r) {
      const int ti = rows_truth ? rows[r] : cols[static_cast<size_t>(col[r])];
      const int oi = rows_truth ? cols[static_cast<size_t>(col[r])] : rows[r];
      out.push_back({ti, oi, truth.organ_name(ti), other.organ_name(oi), kind, truth.organ_name(ti) == other.organ_name(oi),
                     cost[r][static_cast<size_t>(col[r])]});
    }
  }
  std::sort(out.begin(), out.end(), [](const OrganMatch& a, const OrganMatch& b) { return a.truth < b.truth; });
  return out;
}
}  // namespace

std::vector<OrganMatch> match_organs(const flower::Plant& truth, const flower::Plant& other) {
  return match_world(truth, other, truth.world_meshes(), other.world_meshes());
}

TopologyCheck check_organ_topology(const core::TriangleMesh& mesh, OrganKind kind) {
  TopologyCheck c;
  core::TriangleMesh welded = mesh;
  welded.weld_exact();
  core::TopologyOptions opt;
  opt.self_intersections = false;
  const core::TopologyReport whole = core::analyze_topology(welded, opt);
  c.components = whole.components;
  c.boundary_loops = whole.boundary_loops;
  c.euler_characteristic = whole.euler_characteristic;
  c.genus_zero = true;
  int most_loops = 0;
  for (const core::TriangleMesh& part : core::split_components(welded)) {
    const core::TopologyReport r = core::analyze_topology(part, opt);
    c.genus_zero = c.genus_zero && r.euler_characteristic == 2 - r.boundary_loops && r.edge_manifold();
    most_loops = std::max(most_loops, r.boundary_loops);
  }
  if (flower::is_sheet(kind)) {
    c.expected = "one disk-like sheet";
    c.ok = c.components == 1 && c.boundary_loops == 1 && c.euler_characteristic == 1 && whole.edge_manifold();
  } else if (is_shaft(kind)) {
    // A shaft is a tube, open or capped; a stamen's or pistil's head may be a part of its own.
    c.expected = "tubes (each part a capped or open tube)";
    c.ok = c.components >= 1 && c.genus_zero && most_loops <= 2;
  } else {
    c.expected = "any";
    c.ok = c.components >= 1;
  }
  return c;
}

OrganEvaluation evaluate_organs(const flower::Plant& truth, const flower::Plant& other, const OrganEvalOptions& opt) {
  const auto wt = truth.world_meshes(), wo = other.world_meshes();
  core::TriangleMesh all_t, all_o;
  for (const auto& m : wt) all_t.append(m);
  for (const auto& m : wo) all_o.append(m);
  if (all_t.empty()) throw InputError("eval: the truth has no triangles");
  if (all_o.empty()) throw InputError("eval: the reconstruction has no triangles");
  OrganEvaluation e;
  e.extent = all_t.bounds().max_extent();
  e.whole = compare_meshes(all_t, all_o, {opt.whole_samples, opt.seed});
  const auto matches = match_world(truth, other, wt, wo);
  std::vector<bool> t_used(truth.organs.size(), false), o_used(other.organs.size(), false);
  for (const OrganMatch& m : matches) {
    OrganScore s;
    s.match = m;
    s.distance = compare_meshes(wt[static_cast<size_t>(m.truth)], wo[static_cast<size_t>(m.other)], {opt.samples, opt.seed});
    s.chamfer_unit = s.distance.chamfer / e.extent;
    s.hausdorff_unit = s.distance.hausdorff / e.extent;
    s.topology = check_organ_topology(wo[static_cast<size_t>(m.other)], m.kind);
    e.organs.push_back(s);
    t_used[static_cast<size_t>(m.truth)] = true;
    o_used[static_cast<size_t>(m.other)] = true;
  }
  for (size_t i = 0; i < truth.organs.size(); ++i) {
    if (!t_used[i] && !wt[i].empty()) e.missing.push_back(truth.organ_name(static_cast<int>(i)));
  }
  for (size_t i = 0; i < other.organs.size(); ++i) {
    if (!o_used[i] && !wo[i].empty()) e.extra.push_back(other.organ_name(static_cast<int>(i)));
  }
  return e;
}

std::string OrganEvaluation::to_json() const {
  nlohmann::json j;
  j["format"] = "anthesis-evaluation";
  j["convention"] = "distances divided by the truth's longest bounding-box side (paper 003's unit cube)";
  j["truth_extent"] = extent;
  j["whole"] = {{"chamfer", whole.chamfer / extent}, {"hausdorff", whole.hausdorff / extent},
                {"completeness_mean", whole.truth_to_other.mean / extent}, {"accuracy_mean", whole.other_to_truth.mean / extent}};
  j["organs"] = nlohmann::json::array();
  for (const OrganScore& s : organs) {
    j["organs"].push_back({{"truth", s.match.truth_name},
                           {"reconstruction", s.match.other_name},
                           {"kind", std::string(flower::organ_kind_name(s.match.kind))},
                           {"same_name", s.match.same_name},
                           {"centre_distance", s.match.centre_distance / extent},
                           {"chamfer", s.chamfer_unit},
                           {"hausdorff", s.hausdorff_unit},
                           {"completeness_mean", s.distance.truth_to_other.mean / extent},
                           {"accuracy_mean", s.distance.other_to_truth.mean / extent},
                           {"topology", {{"components", s.topology.components}, {"boundary_loops", s.topology.boundary_loops},
                                         {"euler_characteristic", s.topology.euler_characteristic},
                                         {"expected", s.topology.expected}, {"ok", s.topology.ok}}}});
  }
  j["missing"] = missing;
  j["extra"] = extra;
  return j.dump(1);
}

std::string OrganEvaluation::to_markdown(const std::string& title) const {
  std::string md = "# " + title + "\n\n";
  char line[512];
  std::snprintf(line, sizeof line,
                "Distances in the unit-cube convention of paper 003: divided by the truth's longest side (%.4g).\n\n"
                "Whole: Chamfer %.5f, Hausdorff %.5f (completeness %.5f, accuracy %.5f).\n\n",
                extent, whole.chamfer / extent, whole.hausdorff / extent, whole.truth_to_other.mean / extent,
                whole.other_to_truth.mean / extent);
  md += line;
  md += "| truth | reconstruction | kind | Chamfer | Hausdorff | topology | expected |\n|---|---|---|---|---|---|---|\n";
  for (const OrganScore& s : organs) {
    std::snprintf(line, sizeof line, "| %s | %s | %s | %.5f | %.5f | %s: %d part%s, %d loop%s, chi %d | %s |\n",
                  s.match.truth_name.c_str(), s.match.other_name.c_str(), std::string(flower::organ_kind_name(s.match.kind)).c_str(),
                  s.chamfer_unit, s.hausdorff_unit, s.topology.ok ? "ok" : "WRONG", s.topology.components,
                  s.topology.components == 1 ? "" : "s", s.topology.boundary_loops, s.topology.boundary_loops == 1 ? "" : "s",
                  s.topology.euler_characteristic, s.topology.expected.c_str());
    md += line;
  }
  if (!missing.empty()) {
    md += "\nMissing from the reconstruction:";
    for (const auto& m : missing) md += " " + m;
    md += "\n";
  }
  if (!extra.empty()) {
    md += "\nNot in the truth:";
    for (const auto& m : extra) md += " " + m;
    md += "\n";
  }
  return md;
}

}  // namespace anthesis::eval
