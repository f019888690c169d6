// Simulated CT: organs become distance fields (OpenVDB), distances become partial-volume
// occupancy and attenuation, the volume is blurred by the point-spread function and gets
// detector noise. The ground truth (labels, volumes, the user session) comes from the same
// geometry.
#include "synth/ct.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <mutex>

#include <nlohmann/json.hpp>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/check.h"
#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/random.h"
#include "synth/photo.h"
#include "volume/filters.h"

namespace anthesis::synth {
namespace {

using core::Vec3;
using flower::OrganKind;

constexpr double kMmPerMetre = 1000.0;

void check_range(double v, double lo, double hi, const char* name) { core::require_range(std::string("ct.") + name, v, lo, hi); }

void check(const CtOptions& o) {
  check_range(o.voxel, 0.01, 10.0, "voxel");
  check_range(o.margin, 0.0, 100.0, "margin");
  check_range(o.max_dim, 8, 4096, "max_dim");
  for (auto [v, n] : {std::pair{o.petal_center, "petal_center"}, {o.petal_surface, "petal_surface"}, {o.stem, "stem"},
                      {o.receptacle, "receptacle"}, {o.pistil, "pistil"}, {o.stamen, "stamen"}, {o.other, "other"},
                      {o.air, "air"}}) {
    check_range(v, 0.0, 1.0, n);
  }
  check_range(o.petal_thickness, 0.01, 20.0, "petal_thickness");
  check_range(o.leaf_thickness, 0.01, 20.0, "leaf_thickness");
  check_range(o.psf_sigma, 0.0, 10.0, "psf_sigma");
  check_range(o.noise, 0.0, 1.0, "noise");
  check_range(o.full_scale, 1, 65535, "full_scale");
  check_range(o.contact_reach, 0.0, 50.0, "contact_reach");
  check_range(o.beam_curves, 1, 8, "beam_curves");
  check_range(o.beam_points, 2, 64, "beam_points");
}

double attenuation_of(OrganKind k, const CtOptions& o) {
  switch (k) {
    case OrganKind::Stem: return o.stem;
    case OrganKind::Receptacle: return o.receptacle;
    case OrganKind::Pistil: return o.pistil;
    case OrganKind::Stamen: return o.stamen;
    default: return o.other;
  }
}

double thickness_of(OrganKind k, const CtOptions& o) { return k == OrganKind::Leaf ? o.leaf_thickness : o.petal_thickness; }

bool scanned(OrganKind k, bool head_only) { return !head_only || (k != OrganKind::Stem && k != OrganKind::Leaf); }

std::vector<core::TriangleMesh> world_meshes_mm(const flower::Plant& p) {
  std::vector<core::TriangleMesh> out = p.world_meshes();
  for (core::TriangleMesh& m : out) {
    for (Vec3& v : m.positions) v *= kMmPerMetre;
    m.normals.clear();
  }
  return out;
}

void to_vdb(const core::TriangleMesh& m, std::vector<openvdb::Vec3s>& pts, std::vector<openvdb::Vec3I>& tris) {
  pts.clear();
  tris.clear();
  for (const Vec3& p : m.positions) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  for (const core::Triangle& t : m.triangles) {
    tris.emplace_back(static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2]));
  }
}

// The true volume of a closed organ made of several overlapping closed parts (a pistil's style,
// ovary and stigma lobes): the volume of their union, not the sum. Each column (x, y) of pitch
// h across the bounding box gets every part's crossings; by parity they give inside intervals,
// whose union's length is exact along z. A single part is its mesh volume.
double union_volume(const core::TriangleMesh& welded, double h) {
  const std::vector<core::TriangleMesh> parts = core::split_components(welded);
  if (parts.size() <= 1) return std::abs(welded.volume());
  const core::Bounds b = welded.bounds();
  const Vec3 e = b.extent();
  while ((e.x() / h) * (e.y() / h) > 4e6) h *= 1.5;
  const int nx = static_cast<int>(std::ceil(e.x() / h)) + 1, ny = static_cast<int>(std::ceil(e.y() / h)) + 1;
  // Column centres are offset by an odd fraction so no column runs exactly along a mesh edge.
  const double ox = b.min.x() + 0.4137 * h, oy = b.min.y() + 0.3719 * h;
  std::vector<std::vector<std::pair<double, int>>> columns(static_cast<size_t>(nx) * static_cast<size_t>(ny));
  for (int c = 0; c < static_cast<int>(parts.size()); ++c) {
    const auto& m = parts[static_cast<size_t>(c)];
    for (const core::Triangle& t : m.triangles) {
      const Vec3& p0 = m.positions[static_cast<size_t>(t[0])];
      const Vec3& p1 = m.positions[static_cast<size_t>(t[1])];
      const Vec3& p2 = m.positions[static_cast<size_t>(t[2])];
      const double det = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
      if (std::abs(det) < 1e-300) continue;  // seen edge-on: a vertical line meets it nowhere inside
      const int a0 = std::max(0, static_cast<int>(std::floor((std::min({p0.x(), p1.x(), p2.x()}) - ox) / h)));
      const int a1 = std::min(nx - 1, static_cast<int>(std::ceil((std::max({p0.x(), p1.x(), p2.x()}) - ox) / h)));
      const int c0 = std::max(0, static_cast<int>(std::floor((std::min({p0.y(), p1.y(), p2.y()}) - oy) / h)));
      const int c1 = std::min(ny - 1, static_cast<int>(std::ceil((std::max({p0.y(), p1.y(), p2.y()}) - oy) / h)));
      for (int cy = c0; cy <= c1; ++cy)
        for (int ax = a0; ax <= a1; ++ax) {
          const double x = ox + ax * h, y = oy + cy * h;
          const double u = ((x - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (y - p0.y())) / det;
          const double v = ((p1.x() - p0.x()) * (y - p0.y()) - (x - p0.x()) * (p1.y() - p0.y())) / det;
          if (u < 0 || v < 0 || u + v > 1) continue;
          columns[static_cast<size_t>(cy) * static_cast<size_t>(nx) + static_cast<size_t>(ax)].emplace_back(
              p0.z() + u * (p1.z() - p0.z()) + v * (p2.z() - p0.z()), c);
        }
    }
  }
  double length = 0;
  std::vector<std::pair<double, double>> spans;
  for (auto& col : columns) {
    if (col.empty()) continue;
    std::sort(col.begin(), col.end(), [](const auto& l, const auto& r) { return l.second != r.second ? l.second < r.second : l.first < r.first; });
    spans.clear();
    for (size_t n = 0; n < col.size();) {
      size_t end = n;
      while (end < col.size() && col[end].second == col[n].second) ++end;
      for (size_t q = n; q + 1 < end; q += 2) spans.emplace_back(col[q].first, col[q + 1].first);
      n = end;
    }
    std::sort(spans.begin(), spans.end());
    double lo = -1e300, hi = -1e300;
    for (const auto& [s0, s1] : spans) {
      if (s0 > hi) {
        if (hi > lo) length += hi - lo;
        lo = s0;
        hi = s1;
      } else {
        hi = std::max(hi, s1);
      }
    }
    if (hi > lo) length += hi - lo;
  }
  return length * h * h;
}

// The dense accumulators: attenuation (max over organs, so overlapping organ bases are not
// denser than either), and the organ that fills each voxel most.
struct Accumulator {
  volume::Volume<float> att;
  volume::Volume<float> best;  // occupancy of the labelled organ
  volume::Volume<uint16_t> labels;

  void add(int64_t n, float a, float occ, uint16_t label, std::atomic<int64_t>& filled) {
    const auto at = static_cast<size_t>(n);
    if (occ >= 0.5f) filled.fetch_add(1, std::memory_order_relaxed);
    if (a > att.data[at]) att.data[at] = a;
    if (occ >= 0.5f && occ > best.data[at]) {
      best.data[at] = occ;
      labels.data[at] = label;
    }
  }
};

// --- session: what a careful user of the CT method would click ----------------------------

nlohmann::json point_json(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

std::vector<Vec3> skeleton_mm(const flower::Plant& p, int i) {
  std::vector<Vec3> pts;
  const auto& s = p.organs[static_cast<size_t>(i)].skeleton;
  if (!s || s->points.size() < 2) return pts;
  const core::Mat4 m = p.world_matrix(i);
  for (const Vec3& q : s->points) pts.push_back((m * q.homogeneous()).head<3>() * kMmPerMetre);
  return pts;
}

// `count` points evenly spaced by arc length along a polyline.
std::vector<Vec3> resample(const std::vector<Vec3>& pts, int count) {
  core::Polyline line;
  line.points = pts;
  const double len = line.length();
  std::vector<Vec3> out;
  for (int n = 0; n < count; ++n) out.push_back(line.point_at(len * n / std::max(1, count - 1)));
  return out;
}

bool inside_grid(const volume::Grid& g, const Vec3& p) {
  const Vec3 idx = g.index_of(p);
  for (int a = 0; a < 3; ++a) {
    if (idx[a] < 0 || idx[a] > static_cast<double>(g.dims[static_cast<size_t>(a)] - 1)) return false;
  }
  return true;
}

// Where the sheet crosses a section: the zero set of `f` (signed, per vertex) along mesh edges.
template <typename F>
std::vector<Vec3> crossings(const core::TriangleMesh& m, F&& f) {
  std::vector<double> v(m.positions.size());
  for (size_t n = 0; n < v.size(); ++n) v[n] = f(m.positions[n]);
  std::vector<Vec3> out;
  std::vector<std::pair<int, int>> seen;
  for (const core::Triangle& t : m.triangles) {
    for (int e = 0; e < 3; ++e) {
      int a = t[static_cast<size_t>(e)], b = t[static_cast<size_t>((e + 1) % 3)];
      if (a > b) std::swap(a, b);
      const double fa = v[static_cast<size_t>(a)], fb = v[static_cast<size_t>(b)];
      if ((fa < 0) == (fb < 0)) continue;
      seen.emplace_back(a, b);
    }
  }
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  for (auto [a, b] : seen) {
    // Regula falsi along the edge: exact on planes, and on spheres within 1e-9 mm.
    const Vec3 pa = m.positions[static_cast<size_t>(a)], pb = m.positions[static_cast<size_t>(b)];
    double lo = 0, hi = 1, flo = v[static_cast<size_t>(a)], fhi = v[static_cast<size_t>(b)];
    double t = flo / (flo - fhi);
    for (int it = 0; it < 30; ++it) {
      const double ft = f(Vec3(pa * (1 - t) + pb * t));
      if (std::abs(ft) < 1e-10) break;
      if ((ft < 0) == (flo < 0)) {
        lo = t;
        flo = ft;
      } else {
        hi = t;
        fhi = ft;
      }
      t = lo + (hi - lo) * flo / (flo - fhi);
    }
    out.push_back(pa * (1 - t) + pb * t);
  }
  return out;
}

// Orders the crossing points along the curve (by their angle about b1, seen from the section's
// centre, which is how a petal's cross-section curve runs) and keeps `count` of them.
std::vector<Vec3> beam_points(std::vector<Vec3> pts, const Vec3& centre, const Vec3& b1, int count) {
  if (pts.size() < 2) return {};
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Vec3 radial = mean - centre - (mean - centre).dot(b1) * b1;
  if (radial.norm() < 1e-9) radial = b1.unitOrthogonal();
  radial.normalize();
  const Vec3 tangent = b1.cross(radial);
  std::sort(pts.begin(), pts.end(), [&](const Vec3& a, const Vec3& b) { return (a - mean).dot(tangent) < (b - mean).dot(tangent); });
  std::vector<Vec3> out;
  for (int n = 0; n < count; ++n) {
    // Clicks fall a little inside the ends, as a person clicks on a visible curve.
    const double u = 0.05 + 0.9 * n / std::max(1, count - 1);
    out.push_back(pts[static_cast<size_t>(std::lround(u * static_cast<double>(pts.size() - 1)))]);
  }
  return out;
}

std::string make_session(const flower::Plant& p, const std::vector<core::TriangleMesh>& meshes, const volume::Grid& g,
                         const CtOptions& o) {
  nlohmann::json s;
  s["format"] = "anthesis-ct-session";
  s["units"] = "mm";
  s["voxel_mm"] = o.voxel;
  // The receptacle's frame (paper 000 Fig. 4b): b1 along the receptacle axis, at its top.
  Vec3 b1, top;
  receptacle_top(p, top, b1);
  top *= kMmPerMetre;
  int receptacle = -1;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
    if (p.organs[static_cast<size_t>(i)].kind == OrganKind::Receptacle && !meshes[static_cast<size_t>(i)].empty()) {
      receptacle = i;
      break;
    }
  }
  const Vec3 b2 = b1.unitOrthogonal(), b3 = b1.cross(b2);
  s["frame"] = {{"receptacle_top", point_json(top)}, {"b1", point_json(b1)}, {"b2", point_json(b2)}, {"b3", point_json(b3)}};
  s["stem"] = nlohmann::json::object();
  s["pistils"] = nlohmann::json::array();
  s["stamens"] = nlohmann::json::array();
  s["petals"] = nlohmann::json::array();
  std::vector<Vec3> stem_points;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
    const auto& organ = p.organs[static_cast<size_t>(i)];
    const auto& mesh = meshes[static_cast<size_t>(i)];
    if (mesh.empty()) continue;
    const std::string name = p.organ_name(i);
    if (organ.kind == OrganKind::Stem || organ.kind == OrganKind::Pistil || organ.kind == OrganKind::Stamen) {
      std::vector<Vec3> axis = skeleton_mm(p, i);
      if (axis.size() < 2) continue;
      std::vector<Vec3> clicks;
      for (const Vec3& q : resample(axis, 100)) {
        if (inside_grid(g, q)) clicks.push_back(q);
      }
      if (organ.kind == OrganKind::Stem) {
        if (clicks.size() >= 2) stem_points = resample(clicks, 4);
        continue;
      }
      if (clicks.size() < 2) continue;
      clicks = resample(clicks, 4);
      nlohmann::json e{{"organ", name}, {"control_points", nlohmann::json::array()}, {"head_seeds", nlohmann::json::array()}};
      for (const Vec3& q : clicks) e["control_points"].push_back(point_json(q));
      // The head (anther, stigma) sits at the axis's far end; seeds go at its centre, as the
      // paper's user clicks inside the head on a cross section.
      e["head_seeds"].push_back(point_json(axis.back()));
      s[organ.kind == OrganKind::Pistil ? "pistils" : "stamens"].push_back(e);
    } else if (flower::is_sheet(organ.kind) && scanned(organ.kind, o.head_only)) {
      // Beam curves: on ellipsoidal (spherical) sections about the receptacle top for petals
      // that spread out, on planar sections across b1 for upright ones (a tulip's).
      double rmin = 1e300, rmax = 0, hmin = 1e300, hmax = -1e300;
      for (const Vec3& v : mesh.positions) {
        rmin = std::min(rmin, (v - top).norm());
        rmax = std::max(rmax, (v - top).norm());
        hmin = std::min(hmin, (v - top).dot(b1));
        hmax = std::max(hmax, (v - top).dot(b1));
      }
      double radial = 0;
      for (const Vec3& v : mesh.positions) radial = std::max(radial, ((v - top) - (v - top).dot(b1) * b1).norm());
      const bool upright = hmax - hmin > radial;
      nlohmann::json e{{"organ", name}, {"kind", std::string(flower::organ_kind_name(organ.kind))},
                       {"beam_curves", nlohmann::json::array()}};
      for (int c = 0; c < o.beam_curves; ++c) {
        const double u = o.beam_curves == 1 ? 0.5 : 0.3 + 0.5 * c / (o.beam_curves - 1);
        nlohmann::json curve;
        std::vector<Vec3> hits;
        if (upright) {
          const double h = hmin + u * (hmax - hmin);
          hits = crossings(mesh, [&](const Vec3& v) { return (v - top).dot(b1) - h; });
          curve["section"] = {{"type", "plane"}, {"point", point_json(top + h * b1)}, {"normal", point_json(b1)}};
        } else {
          const double r = rmin + u * (rmax - rmin);
          hits = crossings(mesh, [&](const Vec3& v) { return (v - top).norm() - r; });
          curve["section"] = {{"type", "ellipsoid"}, {"center", point_json(top)}, {"radii", {r, r, r}}};
        }
        const std::vector<Vec3> pts = beam_points(hits, top, b1, o.beam_points);
        if (pts.empty()) continue;
        curve["points"] = nlohmann::json::array();
        for (const Vec3& q : pts) curve["points"].push_back(point_json(q));
        e["beam_curves"].push_back(curve);
      }
      if (!e["beam_curves"].empty()) s["petals"].push_back(e);
    }
  }
  // The stem and receptacle are one shaft in the paper (Sec. 4.1): its control points run up
  // the part of the stem inside the volume and end at the receptacle's top.
  if (receptacle >= 0) {
    if (stem_points.empty()) {
      double depth = 0;
      for (const Vec3& v : meshes[static_cast<size_t>(receptacle)].positions) depth = std::max(depth, (top - v).dot(b1));
      stem_points.push_back(top - depth * b1);
    }
    stem_points.push_back(top);
  }
  if (stem_points.size() >= 2) stem_points = resample(stem_points, 5);
  s["stem"]["control_points"] = nlohmann::json::array();
  for (const Vec3& q : stem_points) s["stem"]["control_points"].push_back(point_json(q));
  return s.dump(1);
}

}  // namespace

CtScan simulate_ct(const flower::Plant& input, const CtOptions& o) {
  check(o);
  input.check();
  if (input.organs.size() > 65535) {
    throw InputError("ct: " + std::to_string(input.organs.size()) + " organs; the uint16 label volume holds 65535");
  }
  CtScan scan;
  scan.truth = input;
  if (o.contact) scan.pressed_vertices = press_into_contact(scan.truth, o.contact_reach, o.petal_thickness);
  const flower::Plant& plant = scan.truth;
  const std::vector<core::TriangleMesh> meshes = world_meshes_mm(plant);

  // The scanned region: the organs of the head (or all), plus a margin of air.
  core::Bounds region;
  bool any = false;
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (!meshes[i].empty() && scanned(plant.organs[i].kind, o.head_only)) {
      region.add(meshes[i].bounds());
      any = true;
    }
  }
  if (!any) {
    for (const auto& m : meshes) region.add(m.bounds());
  }
  if (region.empty()) throw InputError("ct: the plant has no geometry to scan");
  region.min -= Vec3::Constant(o.margin);
  region.max += Vec3::Constant(o.margin);
  volume::Grid g;
  for (int a = 0; a < 3; ++a) {
    const double n = std::ceil((region.max[a] - region.min[a]) / o.voxel) + 1;
    if (n > o.max_dim) {
      throw InputError("ct: " + std::to_string(static_cast<long>(n)) + " voxels along axis " + std::to_string(a) +
                       " at ct.voxel = " + std::to_string(o.voxel) + " mm exceeds ct.max_dim = " + std::to_string(o.max_dim) +
                       "; use a larger voxel");
    }
    g.dims[static_cast<size_t>(a)] = static_cast<int64_t>(n);
  }
  g.spacing = Vec3::Constant(o.voxel);
  g.origin = region.min;

  Accumulator acc{volume::Volume<float>(g, 0.0f), volume::Volume<float>(g, 0.0f), volume::Volume<uint16_t>(g, 0)};
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  auto xform = openvdb::math::Transform::createLinearTransform(o.voxel);
  xform->postTranslate(openvdb::Vec3d(g.origin.x(), g.origin.y(), g.origin.z()));

  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const auto& organ = plant.organs[i];
    const core::TriangleMesh& mesh = meshes[i];
    OrganTruth truth;
    truth.label = static_cast<int>(i) + 1;
    truth.name = plant.organ_name(static_cast<int>(i));
    truth.kind = organ.kind;
    if (mesh.empty()) {
      scan.organs.push_back(truth);
      continue;
    }
    to_vdb(mesh, pts, tris);
    std::atomic<int64_t> filled{0};
    const auto label = static_cast<uint16_t>(truth.label);
    const float pitch = static_cast<float>(o.voxel);
    // An organ whose mesh is open cannot be filled (a foreign file's petal modelled as a plane,
    // a stalk as an uncapped tube): it is scanned as a sheet of the petal thickness.
    core::TriangleMesh welded = mesh;  // UV seams are not edges: for boundaries and volumes
    welded.weld_exact();
    const std::vector<std::vector<int>> loops = core::boundary_loops(welded);
    const bool sheet = flower::is_sheet(organ.kind) || !loops.empty();
    if (sheet) {
      // A sheet is a slab of its thickness about the mid-surface, brightest at the middle.
      const double t = thickness_of(organ.kind, o);
      truth.thickness_mm = t;
      // The slab is every point within t/2 of the sheet (Steiner's formula): area x t, plus the
      // half-round rim along the boundary, pi/8 t^2 a unit of boundary length.
      double rim = 0;
      for (const auto& loop : loops) {
        for (size_t n = 0; n < loop.size(); ++n) {
          rim += (welded.positions[static_cast<size_t>(loop[n])] - welded.positions[static_cast<size_t>(loop[(n + 1) % loop.size()])]).norm();
        }
      }
      truth.volume_mm3 = mesh.area() * t + core::kPi / 8 * rim * t * t;
      const float half = static_cast<float>(0.5 * t);
      const float band = static_cast<float>((0.5 * t + 1.5 * o.voxel) / o.voxel);
      auto udf = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xform, pts, tris, {}, band);
      const float centre = static_cast<float>(o.petal_center), surface = static_cast<float>(o.petal_surface);
      openvdb::tree::LeafManager<const openvdb::FloatTree> leaves(udf->tree());
      leaves.foreach([&](const openvdb::FloatTree::LeafNodeType& leaf, size_t) {
        for (auto it = leaf.cbeginValueOn(); it; ++it) {
          const openvdb::Coord c = it.getCoord();
          if (!g.contains(c.x(), c.y(), c.z())) continue;
          const float d = *it;
          const float occ = std::clamp(0.5f - (d - half) / pitch, 0.0f, 1.0f);
          if (occ <= 0) continue;
          const float r = d / half;
          const float a = occ * (surface + (centre - surface) * std::max(0.0f, 1.0f - r * r));
          acc.add(acc.att.index(c.x(), c.y(), c.z()), a, occ, label, filled);
        }
      });
    } else {
      // A closed organ: the signed distance, negative inside; interior tiles hold -background.
      truth.volume_mm3 = union_volume(welded, 0.25 * o.voxel);
      auto sdf = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, pts, tris, 3.0f);
      const float a_kind = static_cast<float>(attenuation_of(organ.kind, o));
      const core::Bounds b = mesh.bounds();
      const Vec3 lo = g.index_of(b.min), hi = g.index_of(b.max);
      int64_t i0[3], i1[3];
      for (int a = 0; a < 3; ++a) {
        i0[a] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(lo[a])) - 2, 0, g.dims[static_cast<size_t>(a)] - 1);
        i1[a] = std::clamp<int64_t>(static_cast<int64_t>(std::ceil(hi[a])) + 2, 0, g.dims[static_cast<size_t>(a)] - 1);
      }
      tbb::parallel_for(tbb::blocked_range<int64_t>(i0[2], i1[2] + 1), [&](const tbb::blocked_range<int64_t>& r) {
        auto acc_vdb = sdf->getConstAccessor();
        for (int64_t k = r.begin(); k != r.end(); ++k)
          for (int64_t j = i0[1]; j <= i1[1]; ++j)
            for (int64_t ii = i0[0]; ii <= i1[0]; ++ii) {
              const float sd = acc_vdb.getValue(openvdb::Coord(static_cast<int>(ii), static_cast<int>(j), static_cast<int>(k)));
              const float occ = std::clamp(0.5f - sd / pitch, 0.0f, 1.0f);
              if (occ <= 0) continue;
              acc.add(acc.att.index(ii, j, k), occ * a_kind, occ, label, filled);
            }
      });
    }
    truth.filled = filled.load();
    scan.organs.push_back(truth);
  }
  for (uint16_t l : acc.labels.data) {
    if (l) ++scan.organs[static_cast<size_t>(l - 1)].voxels;
  }

  // Air, the point-spread blur and the detector's noise.
  volume::Volume<float>& att = acc.att;
  const float air = static_cast<float>(o.air);
  for (float& a : att.data) a = std::max(a, air);
  if (o.psf_sigma > 0) att = volume::gaussian_smooth(att, {o.psf_sigma * o.voxel, 3.0});
  scan.ct = volume::Volume<uint16_t>::uninitialized(g);
  const core::Random rng(o.seed);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, g.dims[2]), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      core::Random slice = rng.fork(static_cast<uint64_t>(k));  // the same noise whatever the threads
      const size_t begin = static_cast<size_t>(att.index(0, 0, k)), end = begin + static_cast<size_t>(g.dims[0] * g.dims[1]);
      for (size_t n = begin; n < end; ++n) {
        const double v = (att.data[n] + (o.noise > 0 ? o.noise * slice.normal() : 0.0)) * o.full_scale;
        scan.ct.data[n] = static_cast<uint16_t>(std::clamp(std::lround(v), 0L, 65535L));
      }
    }
  });
  scan.labels = std::move(acc.labels);
  scan.session_json = make_session(plant, meshes, g, o);
  return scan;
}

}  // namespace anthesis::synth
