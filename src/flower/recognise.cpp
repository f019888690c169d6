// Organs by shape: principal extents sort a part into shaft, sheet or body; its place (at the
// head or not) names the organ.
#include "flower/recognise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/mesh_edges.h"
#include "core/point_cloud.h"

namespace anthesis::flower {
namespace {

using core::TriangleMesh;

enum class Shape { Shaft, Sheet, Body };

struct Part {
  TriangleMesh mesh;  // plant coordinates
  Material material;
  Shape shape = Shape::Body;
  Vec3 centroid = Vec3::Zero();
  Vec3 axis = Vec3::UnitY();  // the longest principal direction
  Vec3 extent = Vec3::Zero(); // along the principal axes, descending
  double low = 0, high = 0;   // lowest and highest y
  int rims = 0;               // boundary loops after welding equal positions
  int tip_of = -1;            // a body at a shaft's end: that shaft
  OrganKind kind = OrganKind::Other;
};

// Extents along the principal axes of the vertices, longest first.
void measure(Part& p) {
  const auto& v = p.mesh.positions;
  const core::PrincipalAxes pa = core::principal_axes(v);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& x : v) {
    const Vec3 q = pa.axes.transpose() * (x - pa.centroid);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  p.centroid = pa.centroid;
  p.axis = pa.axes.col(0);
  p.extent = hi - lo;
  p.low = std::numeric_limits<double>::infinity();
  p.high = -p.low;
  for (const Vec3& x : v) {
    p.low = std::min(p.low, x.y());
    p.high = std::max(p.high, x.y());
  }
  // Rims tell a sheet from a tube better than extents do, as a bent tube or a cupped petal has
  // no small extent: a sheet has one rim, an open tube two (its ends), a closed part none.
  TriangleMesh welded = p.mesh;
  welded.weld_exact();
  p.rims = static_cast<int>(core::boundary_loops(welded).size());
  const double e1 = p.extent[0], e2 = std::max(p.extent[1], 1e-12), e3 = p.extent[2];
  if (p.rims == 1 || (p.rims == 0 && e3 < 0.3 * e2)) p.shape = Shape::Sheet;
  else if (e1 > 3 * e2 || p.rims >= 2) p.shape = Shape::Shaft;
  else p.shape = Shape::Body;
}

double nearest(const TriangleMesh& m, const std::vector<Vec3>& qs) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec3& x : m.positions)
    for (const Vec3& q : qs) best = std::min(best, (x - q).squaredNorm());
  return std::sqrt(best);
}

bool green(const Material& m) {
  const Vec4& c = m.base_color;
  return c.y() > 1.15 * c.x() && c.y() > 1.15 * c.z();
}

Vec3 top_of(const Part& p) {
  Vec3 best = p.mesh.positions.front();
  for (const Vec3& x : p.mesh.positions)
    if (x.y() > best.y()) best = x;
  return best;
}

// Where the flower's organs meet, as points: the stem's top and the receptacle (the body
// nearest it), else the highest body, else the centre of the sheets above the plant's middle.
// Marks the receptacle.
std::vector<Vec3> head_of(std::vector<Part>& parts, int stem, double low, double height) {
  int body = -1;
  if (stem >= 0) {
    const Vec3 top = top_of(parts[static_cast<size_t>(stem)]);
    double best = 0.05 * height;
    for (size_t i = 0; i < parts.size(); ++i) {
      // A body, or a closed flat one: a capitulum's disc.
      if (parts[i].shape != Shape::Body && !(parts[i].shape == Shape::Sheet && parts[i].rims == 0)) continue;
      const double d = nearest(parts[i].mesh, {top});
      if (d < best) best = d, body = static_cast<int>(i);
    }
    std::vector<Vec3> head{top};
    if (body >= 0) {
      parts[static_cast<size_t>(body)].kind = OrganKind::Receptacle;
      head.insert(head.end(), parts[static_cast<size_t>(body)].mesh.positions.begin(), parts[static_cast<size_t>(body)].mesh.positions.end());
    }
    return head;
  }
  for (size_t i = 0; i < parts.size(); ++i)
    if (parts[i].shape == Shape::Body && (body < 0 || parts[i].high > parts[static_cast<size_t>(body)].high)) body = static_cast<int>(i);
  if (body >= 0) {
    parts[static_cast<size_t>(body)].kind = OrganKind::Receptacle;
    return parts[static_cast<size_t>(body)].mesh.positions;
  }
  Vec3 sum = Vec3::Zero();
  double weight = 0;
  for (const Part& p : parts) {
    if (p.shape != Shape::Sheet || p.centroid.y() < low + 0.5 * height) continue;
    sum += p.centroid * p.mesh.area();
    weight += p.mesh.area();
  }
  return {weight > 0 ? Vec3(sum / weight) : parts.front().centroid};
}

void classify(std::vector<Part>& parts) {
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const Part& p : parts) {
    low = std::min(low, p.low);
    high = std::max(high, p.high);
  }
  const double height = std::max(high - low, 1e-12);
  int stem = -1;
  for (size_t i = 0; i < parts.size(); ++i) {
    const Part& p = parts[i];
    if (p.shape == Shape::Shaft && p.low < low + 0.1 * height && (stem < 0 || p.extent[0] > parts[static_cast<size_t>(stem)].extent[0]))
      stem = static_cast<int>(i);
  }
  if (stem >= 0) parts[static_cast<size_t>(stem)].kind = OrganKind::Stem;
  const std::vector<Vec3> head = head_of(parts, stem, low, height);
  const Vec3 centre = head.front();
  std::vector<size_t> head_shafts, bodies;
  for (size_t i = 0; i < parts.size(); ++i) {
    Part& p = parts[i];
    if (p.kind != OrganKind::Other) continue;  // the stem and the receptacle
    const bool at_head = nearest(p.mesh, head) < std::max(p.extent[0] / 4, 0.03 * height);
    switch (p.shape) {
      case Shape::Sheet: p.kind = at_head ? (green(p.material) ? OrganKind::Sepal : OrganKind::Petal) : OrganKind::Leaf; break;
      case Shape::Shaft:
        p.kind = at_head ? OrganKind::Stamen : OrganKind::Stem;
        if (at_head) head_shafts.push_back(i);
        break;
      case Shape::Body:
        if (at_head) p.kind = OrganKind::Stamen;  // seated on the receptacle: a floret, an anther
        bodies.push_back(i);
        break;
    }
  }
  // A body touching a shaft of the head is its tip (an anther, a stigma).
  for (size_t b : bodies) {
    for (size_t sh : head_shafts) {
      if (nearest(parts[b].mesh, parts[sh].mesh.positions) < 0.5 * parts[b].extent[0]) {
        parts[b].kind = OrganKind::Stamen;
        parts[b].tip_of = static_cast<int>(sh);
        break;
      }
    }
  }
  // The pistil: the most upright shaft at the head, when it rises near the axis.
  if (head_shafts.size() >= 2) {
    auto upright = [&](size_t i) {
      const Part& p = parts[i];
      const Vec3 lateral(p.centroid.x() - centre.x(), 0, p.centroid.z() - centre.z());
      return std::abs(p.axis.y()) - lateral.norm() / std::max(p.extent[0], 1e-12);
    };
    const size_t best = *std::max_element(head_shafts.begin(), head_shafts.end(), [&](size_t a, size_t b) { return upright(a) < upright(b); });
    if (upright(best) > 0.5) {
      parts[best].kind = OrganKind::Pistil;
      for (Part& p : parts)
        if (p.tip_of == static_cast<int>(best)) p.kind = OrganKind::Pistil;
    }
  }
}

}  // namespace

bool needs_recognition(const Plant& plant) {
  return !plant.organs.empty() &&
         std::all_of(plant.organs.begin(), plant.organs.end(), [](const Organ& o) { return o.kind == OrganKind::Other; });
}

Plant recognise_organs(const Plant& plant, Recognition* report) {
  std::vector<Part> parts;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    for (TriangleMesh& m : core::split_components(plant.world_mesh(i))) {
      if (m.triangles.empty() || m.positions.size() < 3) continue;
      Part p;
      p.mesh = std::move(m);
      p.material = plant.organs[static_cast<size_t>(i)].material;
      measure(p);
      parts.push_back(std::move(p));
    }
  }
  Plant out;
  out.name = plant.name;
  if (!parts.empty()) classify(parts);
  std::map<OrganKind, int> counts;
  for (Part& p : parts) {
    Organ o;
    o.kind = p.kind;
    o.mesh = std::move(p.mesh);
    o.material = p.material;
    o.material.double_sided = o.material.double_sided || is_sheet(p.kind);
    out.add(std::move(o));
    ++counts[p.kind];
  }
  if (report) {
    report->parts = static_cast<int>(parts.size());
    report->recognised = 0;
    report->summary.clear();
    for (OrganKind k : kAllOrganKinds) {
      const auto it = counts.find(k);
      if (it == counts.end() || k == OrganKind::Other) continue;
      report->recognised += it->second;
      if (!report->summary.empty()) report->summary += ", ";
      const std::string name(organ_kind_name(k));
      const std::string plural = k == OrganKind::Leaf ? "leaves" : name + "s";
      report->summary += std::to_string(it->second) + " " + (it->second > 1 ? plural : name);
    }
  }
  return out;
}

}  // namespace anthesis::flower
