// Simulated CT: organs become distance fields (volume::LevelSet), distances become partial-volume
// occupancy and attenuation, the volume is blurred by the point-spread function and gets
// detector noise. The ground truth (labels, volumes, the user session) comes from the same
// geometry.
#include "synth/ct.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/check.h"
#include "core/error.h"
#include "core/mesh_edges.h"
#include "core/random.h"
#include "synth/photo.h"
#include "volume/filters.h"
#include "volume/level_set.h"

namespace anthesis::synth {
namespace {

using core::Mat3;
using core::Vec3;
using flower::OrganKind;

constexpr double kMmPerMetre = 1000.0;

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

/// A sheet's beam curves and sheet-top point as the careful user clicks them.
flower::CtSheet sheet_session(const std::string& name, OrganKind kind, const core::TriangleMesh& mesh, const Vec3& top, const Vec3& b1,
                              const CtOptions& o) {
  // Beam curves: on ellipsoidal (spherical) sections about the receptacle top for petals
  // that spread out, on planar sections across b1 for upright ones (a tulip's).
  double rmin = 1e300, rmax = 0, hmin = 1e300, hmax = -1e300, radial = 0;
  for (const Vec3& v : mesh.positions) {
    rmin = std::min(rmin, (v - top).norm()), rmax = std::max(rmax, (v - top).norm());
    hmin = std::min(hmin, (v - top).dot(b1)), hmax = std::max(hmax, (v - top).dot(b1));
    radial = std::max(radial, ((v - top) - (v - top).dot(b1) * b1).norm());
  }
  const bool upright = hmax - hmin > radial;
  flower::CtSheet e;
  e.organ = name;
  e.kind = kind;
  for (int c = 0; c < o.beam_curves; ++c) {
    // From near the base to near the tip, as a user who wants the whole petal clicks them.
    const double u = o.beam_curves == 1 ? 0.5 : 0.15 + 0.7 * c / (o.beam_curves - 1);
    flower::CtBeamCurve curve;
    std::vector<Vec3> hits;
    if (upright) {
      const double h = hmin + u * (hmax - hmin);
      hits = crossings(mesh, [&](const Vec3& v) { return (v - top).dot(b1) - h; });
      curve.section.type = flower::CtSection::Type::Plane;
      curve.section.point = top + h * b1;
      curve.section.normal = b1;
    } else {
      const double r = rmin + u * (rmax - rmin);
      hits = crossings(mesh, [&](const Vec3& v) { return (v - top).norm() - r; });
      curve.section.type = flower::CtSection::Type::Ellipsoid;
      curve.section.point = top;
      curve.section.radii = Vec3(r, r, r);
    }
    curve.points = beam_points(hits, top, b1, o.beam_points);
    if (curve.points.empty()) continue;
    e.beam_curves.push_back(std::move(curve));
  }
  // Sec. 4.3's sheet-top point (Fig. 9): the tip, the vertex farthest out along the petal
  // (up b1 for an upright petal, from the receptacle for one that spreads).
  double far = -1e300;
  Vec3 tip = Vec3::Zero();
  for (const Vec3& v : mesh.positions) {
    const double d = upright ? (v - top).dot(b1) : (v - top).norm();
    if (d > far) far = d, tip = v;
  }
  e.sheet_top_points.push_back(tip);
  return e;
}

flower::CtSession make_session(const flower::Plant& p, const std::vector<core::TriangleMesh>& meshes, const volume::Grid& g,
                               const CtOptions& o) {
  flower::CtSession s;
  s.voxel_mm = o.voxel;
  // Sec. 4: the user picks a threshold that covers the whole flower with little air; halfway
  // from the air's level to a sheet's faces, the faintest tissue, does that here.
  s.threshold = (o.air + 0.5 * (o.petal_surface - o.air)) * o.full_scale;
  // Sec. 4.3 "Additional treatment": Table 1's w^dist (20 or 100, read as voxels of d^r); the
  // smaller, for flowers without a rose's crowded receptacle.
  s.w_dist_mm = 20 * o.voxel;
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
  s.frame = {top, b1, b2, b3};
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
      flower::CtShaft e;
      e.organ = name;
      e.control_points = resample(clicks, 4);
      // The head (anther, stigma) sits at the axis's far end; seeds go at its centre, as the
      // paper's user clicks inside the head on a cross section.
      e.head_seeds.push_back(axis.back());
      // Sec. 4.2's threshold, as a careful user sets it: half the contrast between the head and
      // the tissue it touches (the receptacle, a petal's centre), in the volume's units.
      const double own = organ.kind == OrganKind::Pistil ? o.pistil : o.stamen;
      e.head_threshold = 0.5 * std::min(std::abs(own - o.receptacle), std::abs(own - o.petal_center)) * o.full_scale;
      (organ.kind == OrganKind::Pistil ? s.pistils : s.stamens).push_back(std::move(e));
    } else if (flower::is_sheet(organ.kind) && scanned(organ.kind, o.head_only)) {
      flower::CtSheet e = sheet_session(name, organ.kind, mesh, top, b1, o);
      if (!e.beam_curves.empty()) s.petals.push_back(std::move(e));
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
  s.stem.control_points = stem_points;
  // Sec. 4.1's split slider: where the receptacle begins along the axis (0: all receptacle,
  // as in a scan of the head alone).
  if (stem_points.size() >= 2 && receptacle >= 0) {
    double depth = 0;
    for (const Vec3& v : meshes[static_cast<size_t>(receptacle)].positions) depth = std::max(depth, (top - v).dot(b1));
    const double length = (stem_points.back() - stem_points.front()).dot(b1);
    s.stem.split = length > 0 ? std::clamp(1.0 - depth / length, 0.0, 0.99) : 0.0;
  }
  return s;
}

}  // namespace

const core::OptionTable<CtOptions>& ct_option_table() {
  using O = CtOptions;
  static const core::OptionTable<O> table = {
      {"voxel", &O::voxel, 0.01, 10.0, "mm", "Voxel pitch (CT paper Table 1: 0.14-0.27)"},
      {"head_only", &O::head_only, 0, 0, "", "Scan the flower head only, not stems and leaves"},
      {"margin", &O::margin, 0.0, 100.0, "mm", "Air around the scanned organs"},
      {"max_dim", &O::max_dim, 8, 4096, "voxels", "Largest grid along any axis"},
      {"petal_center", &O::petal_center, 0.0, 1.0, "", "Attenuation at a sheet's mid-surface"},
      {"petal_surface", &O::petal_surface, 0.0, 1.0, "", "Attenuation at a sheet's faces"},
      {"stem", &O::stem, 0.0, 1.0, "", "Attenuation of stems"},
      {"receptacle", &O::receptacle, 0.0, 1.0, "", "Attenuation of receptacles"},
      {"pistil", &O::pistil, 0.0, 1.0, "", "Attenuation of pistils"},
      {"stamen", &O::stamen, 0.0, 1.0, "", "Attenuation of stamens"},
      {"other", &O::other, 0.0, 1.0, "", "Attenuation of other organs"},
      {"air", &O::air, 0.0, 1.0, "", "The background's level, fraction of full scale"},
      {"petal_thickness", &O::petal_thickness, 0.01, 20.0, "mm", "Thickness of petals, sepals and bracts"},
      {"leaf_thickness", &O::leaf_thickness, 0.01, 20.0, "mm", "Thickness of leaves"},
      {"psf_sigma", &O::psf_sigma, 0.0, 10.0, "voxels", "Point-spread blur"},
      {"noise", &O::noise, 0.0, 1.0, "", "Detector noise, fraction of full scale"},
      {"full_scale", &O::full_scale, 1, 65535, "", "Output value of attenuation 1"},
      {"contact", &O::contact, 0, 0, "", "Press neighbouring petals into contact (no air between them)"},
      {"contact_reach", &O::contact_reach, 0.0, 50.0, "mm", "Petals closer than this are pressed together"},
      {"beam_curves", &O::beam_curves, 1, 8, "", "Beam curves a petal in the session"},
      {"beam_points", &O::beam_points, 2, 64, "", "Clicked points a beam curve"},
      {"seed", &O::seed, 0, 0, "", "Noise seed"},
  };
  return table;
}

namespace {

/// The scanned region: the organs of the head (or all), plus a margin of air, on a grid of the
/// voxel pitch. Throws InputError for a grid over max_dim along an axis.
volume::Grid scan_grid(const flower::Plant& plant, const std::vector<core::TriangleMesh>& meshes, const CtOptions& o) {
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
      // Options named as the CLI spells them (--voxel, --max-dim); a size far beyond a plant's
      // is more likely a model in the wrong unit than a voxel too fine.
      const double across = region.max[a] - region.min[a];
      throw InputError("ct: " + std::to_string(static_cast<long>(n)) + " voxels along axis " + std::to_string(a) + " (" +
                       core::format_rounded(across, 3) + " mm) at voxel (--voxel) " + core::format_rounded(o.voxel, 3) +
                       " mm exceed max_dim (--max-dim) " + std::to_string(o.max_dim) + "; " +
                       (across > 5000.0 ? "the plant is " + core::format_rounded(across / 1000.0, 3) +
                                              " m across: check the model's unit (--unit mm if it is in millimetres)"
                                        : std::string("raise --voxel or --max-dim")));
    }
    g.dims[static_cast<size_t>(a)] = static_cast<int64_t>(n);
  }
  g.spacing = Vec3::Constant(o.voxel);
  g.origin = region.min;
  return g;
}

/// Level sets on the scan's grid: voxel (i, j, k) of the field is voxel (i, j, k) of the volume.
/// Organs outside the scanned region are rasterised too (and clipped), so the field is not
/// bounded by the grid's size.
volume::LevelSetOptions field_options(const volume::Grid& g, double half_band) {
  return {.voxel = g.spacing.x(), .origin = g.origin, .half_band = half_band, .max_voxels_across = 1 << 24};
}

/// A sheet is a slab of its thickness about the mid-surface, brightest at the middle: its
/// unsigned distance, as partial-volume occupancy and attenuation. Returns the slab's volume.
double scan_sheet(const core::TriangleMesh& mesh, const core::TriangleMesh& welded, const std::vector<std::vector<int>>& loops,
                  double t, const volume::Grid& g, const CtOptions& o, uint16_t label, Accumulator& acc, std::atomic<int64_t>& filled) {
  // The slab is every point within t/2 of the sheet (Steiner's formula): area x t, plus the
  // half-round rim along the boundary, pi/8 t^2 a unit of boundary length.
  double rim = 0;
  for (const auto& loop : loops) {
    for (size_t n = 0; n < loop.size(); ++n) {
      rim += (welded.positions[static_cast<size_t>(loop[n])] - welded.positions[static_cast<size_t>(loop[(n + 1) % loop.size()])]).norm();
    }
  }
  const float pitch = static_cast<float>(o.voxel);
  const float half = static_cast<float>(0.5 * t);
  const float band = static_cast<float>((0.5 * t + 1.5 * o.voxel) / o.voxel);
  const volume::LevelSet udf = volume::LevelSet::unsigned_distance(mesh, field_options(g, band), "ct");
  const float centre = static_cast<float>(o.petal_center), surface = static_cast<float>(o.petal_surface);
  udf.for_each_in_band([&](int i, int j, int k, float d) {
    if (!g.contains(i, j, k)) return;
    const float occ = std::clamp(0.5f - (d - half) / pitch, 0.0f, 1.0f);
    if (occ <= 0) return;
    const float r = d / half;
    const float a = occ * (surface + (centre - surface) * std::max(0.0f, 1.0f - r * r));
    acc.add(acc.att.index(i, j, k), a, occ, label, filled);
  });
  return mesh.area() * t + core::kPi / 8 * rim * t * t;
}

/// A closed organ: the signed distance, negative inside (interior tiles hold -background), as
/// partial-volume occupancy of the organ kind's attenuation.
void scan_closed(const core::TriangleMesh& mesh, const volume::Grid& g, const CtOptions& o, float attenuation, uint16_t label,
                 Accumulator& acc, std::atomic<int64_t>& filled) {
  const float pitch = static_cast<float>(o.voxel);
  const volume::LevelSet sdf = volume::LevelSet::signed_distance(mesh, field_options(g, 3.0), "ct");
  const core::Bounds b = mesh.bounds();
  const Vec3 lo = g.index_of(b.min), hi = g.index_of(b.max);
  std::array<int64_t, 3> i0{}, i1{};
  for (int a = 0; a < 3; ++a) {
    i0[static_cast<size_t>(a)] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(lo[a])) - 2, 0, g.dims[static_cast<size_t>(a)] - 1);
    i1[static_cast<size_t>(a)] = std::clamp<int64_t>(static_cast<int64_t>(std::ceil(hi[a])) + 2, 0, g.dims[static_cast<size_t>(a)] - 1);
  }
  sdf.for_each_in_box(i0, i1, [&](int64_t i, int64_t j, int64_t k, float sd) {
    const float occ = std::clamp(0.5f - sd / pitch, 0.0f, 1.0f);
    if (occ <= 0) return;
    acc.add(acc.att.index(i, j, k), occ * attenuation, occ, label, filled);
  });
}

/// One organ into the accumulators, with its truth.
OrganTruth scan_organ(const flower::Plant& plant, size_t i, const core::TriangleMesh& mesh, const volume::Grid& g, const CtOptions& o,
                      Accumulator& acc) {
  const auto& organ = plant.organs[i];
  OrganTruth truth;
  truth.label = static_cast<int>(i) + 1;
  truth.name = plant.organ_name(static_cast<int>(i));
  truth.kind = organ.kind;
  if (mesh.empty()) return truth;
  std::atomic<int64_t> filled{0};
  const auto label = static_cast<uint16_t>(truth.label);
  // An organ whose mesh is open cannot be filled (a foreign file's petal modelled as a plane,
  // a stalk as an uncapped tube): it is scanned as a sheet of the petal thickness.
  core::TriangleMesh welded = mesh;  // UV seams are not edges: for boundaries and volumes
  welded.weld_exact();
  const std::vector<std::vector<int>> loops = core::boundary_loops(welded);
  if (flower::is_sheet(organ.kind) || !loops.empty()) {
    truth.thickness_mm = thickness_of(organ.kind, o);
    truth.volume_mm3 = scan_sheet(mesh, welded, loops, truth.thickness_mm, g, o, label, acc, filled);
  } else {
    truth.volume_mm3 = union_volume(welded, 0.25 * o.voxel);
    scan_closed(mesh, g, o, static_cast<float>(attenuation_of(organ.kind, o)), label, acc, filled);
  }
  truth.filled = filled.load();
  return truth;
}

/// Air, the point-spread blur and the detector's noise: the attenuation as detector counts.
volume::Volume<uint16_t> expose(volume::Volume<float>& att, const CtOptions& o) {
  const volume::Grid& g = att.grid;
  const float air = static_cast<float>(o.air);
  for (float& a : att.data) a = std::max(a, air);
  if (o.psf_sigma > 0) att = volume::gaussian_smooth(att, {o.psf_sigma * o.voxel, 3.0});
  volume::Volume<uint16_t> ct = volume::Volume<uint16_t>::uninitialized(g);
  const core::Random rng(o.seed);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, g.dims[2]), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      core::Random slice = rng.fork(static_cast<uint64_t>(k));  // the same noise whatever the threads
      const size_t begin = static_cast<size_t>(att.index(0, 0, k)), end = begin + static_cast<size_t>(g.dims[0] * g.dims[1]);
      for (size_t n = begin; n < end; ++n) {
        const double v = (att.data[n] + (o.noise > 0 ? o.noise * slice.normal() : 0.0)) * o.full_scale;
        ct.data[n] = static_cast<uint16_t>(std::clamp(std::lround(v), 0L, 65535L));
      }
    }
  });
  return ct;
}

}  // namespace

namespace {
/// The scan, made in the plant's frame (mm), turned into the CT frame: the grids' origin and
/// direction, and every point and direction of the session.
void to_ct_frame(CtScan& scan) {
  Mat3 turn;
  turn << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // (x, y, z) -> (x, -z, y)
  for (volume::Grid* g : {&scan.ct.grid, &scan.labels.grid}) {
    g->origin = turn * g->origin;
    g->direction = turn * g->direction;
  }
  flower::CtSession& s = scan.session;
  s.frame.receptacle_top = turn * s.frame.receptacle_top;
  for (Vec3* v : {&s.frame.b1, &s.frame.b2, &s.frame.b3}) *v = turn * *v;
  auto points = [&](std::vector<Vec3>& ps) {
    for (Vec3& p : ps) p = turn * p;
  };
  points(s.stem.control_points);
  for (auto* shafts : {&s.pistils, &s.stamens})
    for (flower::CtShaft& sh : *shafts) {
      points(sh.control_points);
      points(sh.head_seeds);
    }
  for (flower::CtSheet& sh : s.petals) {
    points(sh.sheet_top_points);
    for (flower::CtBeamCurve& c : sh.beam_curves) {
      points(c.points);
      c.section.point = turn * c.section.point;
      // A plane's normal turns; an ellipsoid has none (its radii lie along the frame's axes,
      // which turned with it).
      if (c.section.type == flower::CtSection::Type::Plane) c.section.normal = turn * c.section.normal;
    }
  }
}
}  // namespace

CtScan simulate_ct(const flower::Plant& input, const CtOptions& o) {
  core::check_options(o, ct_option_table(), "ct.");
  input.check();
  if (input.organs.size() > 65535) {
    throw InputError("ct: " + std::to_string(input.organs.size()) + " organs; the uint16 label volume holds 65535");
  }
  const core::Progress progress(o.progress);
  CtScan scan;
  scan.truth = input;
  if (o.contact) scan.pressed_vertices = press_into_contact(scan.truth, o.contact_reach, o.petal_thickness);
  const flower::Plant& plant = scan.truth;
  const std::vector<core::TriangleMesh> meshes = world_meshes_mm(plant);
  const volume::Grid g = scan_grid(plant, meshes, o);
  progress.report(0.05);

  Accumulator acc{volume::Volume<float>(g, 0.0f), volume::Volume<float>(g, 0.0f), volume::Volume<uint16_t>(g, 0)};
  for (size_t i = 0; i < meshes.size(); ++i) {
    scan.organs.push_back(scan_organ(plant, i, meshes[i], g, o, acc));
    progress.report(0.05 + 0.75 * static_cast<double>(i + 1) / static_cast<double>(meshes.size()));
  }
  for (uint16_t l : acc.labels.data) {
    if (l) ++scan.organs[static_cast<size_t>(l - 1)].voxels;
  }
  scan.ct = expose(acc.att, o);
  scan.labels = std::move(acc.labels);
  scan.session = make_session(plant, meshes, g, o);
  to_ct_frame(scan);
  progress.report(1.0);
  return scan;
}

}  // namespace anthesis::synth
