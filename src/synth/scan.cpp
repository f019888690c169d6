// Simulated intrusive acquisition (paper 003): rays from virtual scanners against the plant.
#include "synth/scan.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_set>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"
#include "core/raycast.h"

namespace anthesis::synth {
namespace {

using core::Mat3;
using core::Mat4;
using core::Vec3;
using flower::OrganKind;

constexpr double kMm = 1000.0;


bool is_part(OrganKind k) { return k != OrganKind::Stem && k != OrganKind::Receptacle; }

struct Hit {
  Vec3 p, n;
  int mesh;
};

// Casts a grid of rays: `origin_of(a, b)` and `dir_of(a, b)` for a in [0, na), b in [0, nb);
// keeps first hits facing the scanner no more obliquely than `grazing`, with range noise.
// `projector`: where a structured-light scanner's projector sits; a point it cannot light is
// not captured (a triangulation shadow), which is what leaves holes in concave places. Null
// for none.
template <typename O, typename D>
std::vector<Hit> cast_grid(const core::RayCaster& caster, int na, int nb, O&& origin_of, D&& dir_of, double grazing,
                           double noise, core::Random rng, const Vec3* projector = nullptr) {
  std::vector<std::vector<Hit>> rows(static_cast<size_t>(nb));
  tbb::parallel_for(0, nb, [&](int b) {
    core::Random r = rng.fork(static_cast<uint64_t>(b));
    for (int a = 0; a < na; ++a) {
      const Vec3 o = origin_of(a, b);
      const Vec3 d = dir_of(a, b);
      const core::RayHit h = caster.intersect(o, d);
      if (!h.hit) continue;
      Vec3 n = h.normal;
      if (n.dot(d) > 0) n = -n;  // a scanner sees the side facing it
      if (-n.dot(d) < grazing) continue;
      if (projector) {
        const Vec3 p = o + d * h.t;
        const Vec3 to = *projector - p;
        const double len = to.norm();
        if (to.dot(n) <= 0 || caster.occluded(p + n * 1e-4 * len, to / len, len, 0.0)) continue;
      }
      rows[static_cast<size_t>(b)].push_back({o + d * (h.t + noise * r.normal()), n, h.mesh});
    }
  });
  std::vector<Hit> out;
  for (auto& row : rows) out.insert(out.end(), row.begin(), row.end());
  return out;
}

// The part's table frame: origin at its centroid, x along its longest extent, z across its
// thinnest (the side a scanner on the table sees), from the principal axes of its vertices.
Mat4 table_frame(const core::TriangleMesh& m, const Vec3& base, double& length) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : m.positions) c += v;
  c /= static_cast<double>(m.positions.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& v : m.positions) cov += (v - c) * (v - c).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  Vec3 x = eig.eigenvectors().col(2), z = eig.eigenvectors().col(0);
  if ((c - base).dot(x) < 0) x = -x;  // x from the base (where it was cut) to the tip
  Vec3 y = z.cross(x);
  double lo = 1e300, hi = -1e300;
  for (const Vec3& v : m.positions) {
    lo = std::min(lo, (v - c).dot(x));
    hi = std::max(hi, (v - c).dot(x));
  }
  length = hi - lo;
  Mat4 f = Mat4::Identity();  // table -> plant
  f.block<3, 1>(0, 0) = x;
  f.block<3, 1>(0, 1) = y.normalized();
  f.block<3, 1>(0, 2) = x.cross(y.normalized());
  f.block<3, 1>(0, 3) = c;
  return f;
}

Vec3 apply(const Mat4& m, const Vec3& p) { return (m * p.homogeneous()).head<3>(); }

}  // namespace

const core::OptionTable<ScanOptions>& scan_option_table() {
  using O = ScanOptions;
  static const core::OptionTable<O> table = {
      {"spacing", &O::spacing, 0.01, 100, "mm", "Sample spacing on the surface"},
      {"noise", &O::noise, 0, 100, "mm", "Range noise"},
      {"views", &O::views, 1, 64, "", "Reference views on a ring (plus one from above)"},
      {"elevation", &O::elevation, -89, 89, "degrees", "The ring's elevation above the horizon"},
      {"grazing", &O::grazing, 0, 0.99, "", "Hits turned further from the ray than this cosine are lost"},
      {"baseline", &O::baseline, 0, 2, "", "Projector-to-camera offset, fraction of the scanner's distance"},
      {"bend", &O::bend, 0, 2, "", "Droop of a cut part's tip, fraction of its length"},
      {"max_angle", &O::max_angle, 0, 180, "degrees", "Initial placement: rotation bound"},
      {"max_offset", &O::max_offset, 0, 1000, "mm", "Initial placement: offset bound of the part's centre"},
      {"max_rays", &O::max_rays, 1000, 2'000'000'000, "rays", "Refuse a scan that would cast more rays"},
      {"seed", &O::seed, 0, 0, "", "Noise and placement seed"},
  };
  return table;
}

namespace {

// The reference views' geometry: each at 2.5 times the plant's radius (the scanner's working
// range is what its field of view needs), n x n rays spaced so neighbouring samples lie
// `spacing` apart at the plant's centre.
struct ReferenceViews {
  double radius, dist, half;
  double n;  // rays along a side; a double, as a plant in the wrong unit makes it huge
};
ReferenceViews reference_views(const core::Bounds& all, const ScanOptions& o) {
  ReferenceViews r;
  r.radius = std::max(0.5 * all.diagonal(), 1.0);
  r.dist = 2.5 * r.radius;
  r.half = std::asin(r.radius / r.dist);
  r.n = std::max(8.0, std::ceil(2 * std::tan(r.half) * r.dist / o.spacing));
  return r;
}

// The one-sided scan of a cut part: orthographic rays `spacing` apart over its box.
std::pair<double, double> part_grid(const core::Bounds& b, const ScanOptions& o) {
  return {std::ceil(b.extent().x() / o.spacing) + 1, std::ceil(b.extent().y() / o.spacing) + 1};
}

// The reference scan: perspective views on a ring and one from above.
void reference_scan(const std::vector<core::TriangleMesh>& meshes, const core::Bounds& all, const ScanOptions& o, const core::Random& rng,
                    PlantScan& scan) {
  const core::RayCaster caster(meshes);
  const Vec3 centre = all.center();
  const ReferenceViews views = reference_views(all, o);
  const double dist = views.dist, half = views.half;
  const int n = static_cast<int>(views.n);
  std::vector<Vec3> eyes;
  for (int v = 0; v < o.views; ++v) {
    const double az = 2 * core::kPi * v / o.views, el = core::deg_to_rad(o.elevation);
    eyes.push_back(centre + dist * Vec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)));
  }
  eyes.push_back(centre + dist * Vec3(0.01, 1, 0).normalized());
  std::vector<Hit> hits;
  for (size_t v = 0; v < eyes.size(); ++v) {
    const Vec3 fwd = (centre - eyes[v]).normalized();
    const Vec3 right = (std::abs(fwd.y()) > 0.999 ? fwd.cross(Vec3::UnitX()) : fwd.cross(Vec3::UnitY())).normalized(), up = right.cross(fwd);
    const Vec3 projector = eyes[v] + o.baseline * dist * right;
    const double step = 2 * std::tan(half) / n;
    auto view_hits = cast_grid(
        caster, n, n, [&](int, int) { return eyes[v]; },
        [&](int a, int b) { return Vec3((fwd + right * ((a + 0.5) * step - std::tan(half)) + up * (std::tan(half) - (b + 0.5) * step)).normalized()); },
        o.grazing, o.noise, rng.fork(1000 + v), &projector);
    hits.insert(hits.end(), view_hits.begin(), view_hits.end());
  }
  // Registered views overlap: keep one point a cell of the sample spacing.
  std::unordered_set<uint64_t> cells;
  for (const Hit& h : hits) {
    const Vec3 q = (h.p - all.min) / o.spacing;
    const auto key = (static_cast<uint64_t>(std::max(0.0, q.x())) & 0x1FFFFF) | ((static_cast<uint64_t>(std::max(0.0, q.y())) & 0x1FFFFF) << 21) |
                     ((static_cast<uint64_t>(std::max(0.0, q.z())) & 0x1FFFFF) << 42);
    if (!cells.insert(key).second) continue;
    scan.reference.positions.push_back(h.p);
    scan.reference.normals.push_back(h.n);
    scan.reference_organ.push_back(h.mesh);
  }
}

/// Part `i` cut off, bent by its own weight and placed casually; scanned by scan_cut_part. Its
/// cut_order is set once the reference scan shows which parts lie outermost.
PartScan cut_part(const flower::Plant& plant, const std::vector<core::TriangleMesh>& meshes, int i, const ScanOptions& o,
                  const core::Random& rng) {
  PartScan part;
  part.organ = i;
  part.name = plant.organ_name(i);
  part.in_place = meshes[static_cast<size_t>(i)];
  // Where it was cut: the organ's own origin, where it attaches to its parent.
  const Vec3 base = apply(plant.world_matrix(i), Vec3::Zero()) * kMm;
  part.pose = table_frame(part.in_place, base, part.length_mm);
  const Mat4 to_table = part.pose.inverse();
  // The bend: with its support gone the part droops along -z of the table frame, smoothly
  // from its base to its tip (a cantilever's quadratic profile).
  part.deformed = part.in_place;
  double x0 = 1e300;
  for (Vec3& v : part.deformed.positions) {
    v = apply(to_table, v);
    x0 = std::min(x0, v.x());
  }
  for (Vec3& v : part.deformed.positions) {
    const double s = (v.x() - x0) / std::max(part.length_mm, 1e-9);
    v.z() -= o.bend * part.length_mm * s * s;
  }
  // A casual placement: the true pose turned about the part's centre by a random axis and an
  // angle up to max_angle, and moved up to max_offset.
  core::Random r = rng.fork(9000 + static_cast<uint64_t>(i));
  part.angle_deg = r.uniform(0.3, 1.0) * o.max_angle;
  const Vec3 axis = r.unit_vector();
  const Vec3 move = r.unit_vector() * r.uniform(0.3, 1.0) * o.max_offset;
  part.offset_mm = move.norm();
  Mat4 turn = Mat4::Identity();
  turn.block<3, 3>(0, 0) = Eigen::AngleAxisd(core::deg_to_rad(part.angle_deg), axis).toRotationMatrix();
  const Vec3 c = part.pose.block<3, 1>(0, 3);
  Mat4 about = Mat4::Identity();
  about.block<3, 1>(0, 3) = c + move;
  Mat4 back = Mat4::Identity();
  back.block<3, 1>(0, 3) = -c;
  part.initial = about * turn * back * part.pose;
  return part;
}

/// The cut part scanned from one side, from above the table (+z).
void scan_cut_part(PartScan& part, const ScanOptions& o, const core::Random& rng) {
  std::vector<core::TriangleMesh> one{part.deformed};
  const core::RayCaster caster(one);
  const core::Bounds b = part.deformed.bounds();
  const auto [ga, gb] = part_grid(b, o);
  const double top = b.max.z() + 10.0;
  const auto hits = cast_grid(
      caster, static_cast<int>(ga), static_cast<int>(gb), [&](int a, int bb) { return Vec3(b.min.x() + a * o.spacing, b.min.y() + bb * o.spacing, top); },
      [&](int, int) { return Vec3(0, 0, -1); }, o.grazing, o.noise, rng.fork(5000 + static_cast<uint64_t>(part.organ)));
  for (const Hit& h : hits) {
    part.points.positions.push_back(h.p);
    part.points.normals.push_back(h.n);
  }
}

/// Refuses, before a ray is cast, a scan over max_rays.
void check_ray_budget(const core::Bounds& all, const std::vector<PartScan>& parts, const ScanOptions& o) {
  const ReferenceViews views = reference_views(all, o);
  double rays = views.n * views.n * (o.views + 1);
  for (const PartScan& p : parts) {
    const auto [ga, gb] = part_grid(p.deformed.bounds(), o);
    rays += ga * gb;
  }
  if (rays <= o.max_rays) return;
  const Vec3 size = all.extent() / kMm;
  throw InputError("scan: " + core::format_rounded(rays, 3) + " rays for a plant " + core::format_rounded(size.maxCoeff(), 3) +
                   " m across at spacing (--spacing) " + core::format_number(o.spacing) + " mm exceed max_rays (--max-rays) " +
                   core::format_number(o.max_rays) + "; raise --spacing or --max-rays, or check the model's unit (--unit)");
}

}  // namespace

PlantScan simulate_scan(const flower::Plant& plant, const ScanOptions& o) {
  core::check_options(o, scan_option_table(), "scan.");

  plant.check();
  std::vector<core::TriangleMesh> meshes = plant.world_meshes();
  core::Bounds all;
  for (auto& m : meshes) {
    for (Vec3& v : m.positions) v *= kMm;
    m.normals.clear();
    all.add(m.bounds());
  }
  if (all.empty()) throw InputError("scan: the plant has no triangles");
  const core::Random rng(o.seed);
  PlantScan scan;

  // Every organ but stems and receptacles is cut off and bent first (cheap), so the rays of
  // the whole scan are counted before any is cast.
  std::vector<int> part_organs;
  for (int i = 0; i < static_cast<int>(meshes.size()); ++i) {
    if (is_part(plant.organs[static_cast<size_t>(i)].kind) && !meshes[static_cast<size_t>(i)].empty()) part_organs.push_back(i);
  }
  for (int i : part_organs) scan.parts.push_back(cut_part(plant, meshes, i, o, rng));
  check_ray_budget(all, scan.parts, o);

  const core::Progress progress(o.progress);
  reference_scan(meshes, all, o, rng, scan);
  progress.report(0.5);

  // Parts, cut from the outside in: the part the reference scan saw best (points per area)
  // goes first, as a person cuts what is in reach.
  std::vector<int> seen(meshes.size(), 0);
  for (int organ : scan.reference_organ) ++seen[static_cast<size_t>(organ)];
  std::vector<int> by_exposure = part_organs;
  auto exposure = [&](int i) { return seen[static_cast<size_t>(i)] / std::max(1e-9, meshes[static_cast<size_t>(i)].area()); };
  std::stable_sort(by_exposure.begin(), by_exposure.end(), [&](int a, int b) { return exposure(a) > exposure(b); });
  for (size_t k = 0; k < part_organs.size(); ++k) {
    scan.parts[k].cut_order = static_cast<int>(std::find(by_exposure.begin(), by_exposure.end(), part_organs[k]) - by_exposure.begin());
    scan_cut_part(scan.parts[k], o, rng);
    progress.report(0.5 + 0.5 * static_cast<double>(k + 1) / static_cast<double>(part_organs.size()));
  }
  progress.report(1.0);
  return scan;
}

flower::ScanSession PlantScan::session(const std::string& part_prefix) const {
  flower::ScanSession s;
  s.units = "mm";
  s.reference = "reference.ply";
  std::vector<const PartScan*> by_cut;
  for (const PartScan& p : parts) by_cut.push_back(&p);
  std::stable_sort(by_cut.begin(), by_cut.end(), [](const PartScan* a, const PartScan* b) { return a->cut_order < b->cut_order; });
  for (const PartScan* p : by_cut) {
    flower::ScanPart part;
    part.name = p->name;
    part.scan = part_prefix + p->name + ".ply";
    part.placement = p->initial;
    s.parts.push_back(std::move(part));
  }
  // The synthetic plant keeps its stems and receptacles (they are not parts) and no trunk scan
  // is made of them; nor are templates (Fig. 11) used.
  return s;
}

std::string PlantScan::truth_json(const std::string& part_prefix) const {
  auto mat = [](const Mat4& m) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) a.push_back(m(r, c));
    return a;
  };
  nlohmann::json j;
  j["format"] = "anthesis-scan-truth";
  j["units"] = "mm";
  j["reference"] = {{"file", "reference.ply"}, {"points", reference.positions.size()}};
  j["parts"] = nlohmann::json::array();
  for (const PartScan& p : parts) {
    const std::string stem = part_prefix + p.name;
    j["parts"].push_back({{"organ", p.organ},
                          {"name", p.name},
                          {"cut_order", p.cut_order},
                          {"scan", stem + ".ply"},
                          {"deformed", stem + "_deformed.ply"},
                          {"points", p.points.positions.size()},
                          {"length_mm", p.length_mm},
                          {"pose", mat(p.pose)},
                          {"initial_pose", mat(p.initial)},
                          {"placement_angle_deg", p.angle_deg},
                          {"placement_offset_mm", p.offset_mm}});
  }
  return j.dump(1);
}

}  // namespace anthesis::synth
