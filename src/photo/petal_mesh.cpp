// The template petal mesh, its joint fit to every petal and each petal's own fit (paper 001,
// Sec. 4.3-4.5).
#include "photo/petal_mesh.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/mean_value_deform.h"
#include "core/mesh_edges.h"
#include "core/planar_mesh.h"

namespace anthesis::photo {

namespace {

double wrap(double a) { return std::remainder(a, 2 * M_PI); }
double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The petal frame (X_p, Y_p, Z_p) in the camera frame.
struct PetalFrame {
  Vec3 x, y, z;
};

PetalFrame petal_frame(const Revolution& s, double main_axis) {
  const Vec3 r = s.axis.normalized();
  const Vec3 x = std::cos(main_axis) * s.e1() + std::sin(main_axis) * s.e2();
  const Vec3 y = x.cross(r);
  return {x, y, y.cross(x)};
}

Vec3 to_camera(const PetalFrame& f, const Vec3& l) { return l.x() * f.x + l.y() * f.y + l.z() * f.z; }

// A point of C_t's chart (arc length s, arc w along the parallel from the main axis) in the
// petal frame: (r cos a, -r sin a, h) with a = w / r, since Y_p = X_p x R points against the
// angle's increase.
Vec3 chart_to_local(const Revolution& s, const Vec2& chart) {
  const Vec2 zr = s.profile_at(std::max(0.0, chart.x()));
  const double r = zr.y();
  const double a = r > 1e-9 ? std::clamp(chart.y() / r, -M_PI, M_PI) : 0.0;
  return Vec3(r * std::cos(a), -r * std::sin(a), zr.x());
}

struct Target {
  Vec2 point = Vec2::Zero();
  double weight = 0;
  bool found = false;
};

// Fig. 7(b): where the closed contour meets the line through q across the tangent, nearest q
// (at most `reach` away); its occlusion weight interpolated along the contour's segment.
Target find_target(const Vec2& q, const Vec2& tangent, const std::vector<Vec2>& contour, const std::vector<double>* weights, double reach) {
  Target out;
  if (tangent.norm() < 1e-12) return out;
  const Vec2 n(-tangent.y() / tangent.norm(), tangent.x() / tangent.norm());
  double best = reach;
  for (size_t i = 0; i < contour.size(); ++i) {
    const size_t j = (i + 1) % contour.size();
    const Vec2 a = contour[i], e = contour[j] - a;
    const double den = cross2(n, e);
    if (std::abs(den) < 1e-12) continue;
    const Vec2 w = a - q;
    const double t = cross2(w, e) / den, u = cross2(w, n) / den;
    if (u < 0 || u > 1 || std::abs(t) >= best) continue;
    best = std::abs(t);
    out.point = q + t * n;
    out.weight = weights && weights->size() == contour.size() ? (1 - u) * (*weights)[i] + u * (*weights)[j] : 1.0;
    out.found = true;
  }
  return out;
}

// Each boundary vertex's tangent in the image: its neighbours along the loop.
Vec2 loop_tangent(const std::vector<Vec2>& q, const std::vector<int>& loop, size_t k) {
  const size_t m = loop.size();
  return q[static_cast<size_t>(loop[(k + 1) % m])] - q[static_cast<size_t>(loop[(k + m - 1) % m])];
}

// Laplacian smoothing along the closed loop of new boundary locations.
void smooth_loop(std::vector<Vec3>& p, int steps) {
  const size_t m = p.size();
  for (int it = 0; it < steps && m >= 3; ++it) {
    std::vector<Vec3> next(m);
    for (size_t k = 0; k < m; ++k) next[k] = 0.5 * p[k] + 0.25 * (p[(k + m - 1) % m] + p[(k + 1) % m]);
    p.swap(next);
  }
}

// Rotation by `angle` about the unit axis `u` through the origin (Rodrigues).
Vec3 rotate(const Vec3& p, const Vec3& u, double angle) {
  return p * std::cos(angle) + u.cross(p) * std::sin(angle) + u * u.dot(p) * (1 - std::cos(angle));
}

}  // namespace

Vec3 petal_to_camera(const Revolution& surface, double main_axis, const Vec3& local) {
  return to_camera(petal_frame(surface, main_axis), local);
}

namespace {

// The template mesh from C_t: meshed in its chart, each vertex placed on the surface.
void build_template(const Revolution& surface, const std::vector<Vec2>& tmpl, const PetalMeshOptions& opt, PetalMeshFit& out) {
  if (tmpl.size() < 3) throw InputError("petal mesh: the template contour has " + std::to_string(tmpl.size()) + " points");
  const double length = closed_length(tmpl);
  const double step = std::max(opt.mesh_edge * length, 1e-6);
  const std::vector<Vec2> outline = resample_loop(tmpl, std::max(16, static_cast<int>(std::lround(length / step))));
  core::PlanarMeshOptions mo;
  mo.max_edge = 1.5 * step;
  const core::PlanarMesh pm = core::mesh_polygon(outline, {}, mo);
  out.template_chart = pm.points;
  for (const Vec2& c : pm.points) out.template_mesh.add_vertex(chart_to_local(surface, c));
  out.template_mesh.triangles = pm.triangles;
  const std::vector<std::vector<int>> loops = core::boundary_loops(out.template_mesh);
  if (loops.empty()) throw InputError("petal mesh: the template mesh has no boundary");
  out.boundary = *std::max_element(loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  out.tip = out.boundary.front();
  for (int v : out.boundary)
    if (out.template_chart[static_cast<size_t>(v)].x() > out.template_chart[static_cast<size_t>(out.tip)].x()) out.tip = v;
}

// Sec. 4.3: each round finds every boundary vertex's targets on every petal's contour, moves the
// vertex to the place whose images best meet them (least squares over the petals), smooths
// those places along the boundary and deforms the mesh toward them (Eq. 1).
void joint_fit(const Revolution& surface, const SurfaceFit& fit, const Partition& part, const Occlusion& occ, double radius,
               const PetalMeshOptions& opt, PetalMeshFit& out) {
  const Vec2 o = part.centre;
  const core::MeanValueEncoding code = core::encode_mean_value(out.template_mesh);
  std::vector<Vec3> l = out.template_mesh.positions, best_l = l;
  double best = std::numeric_limits<double>::infinity();
  const size_t m = out.boundary.size();
  for (int round = 0; round <= opt.joint_rounds; ++round) {
    std::vector<Eigen::Matrix3d> a(m, Eigen::Matrix3d::Zero());
    std::vector<Eigen::Vector3d> b(m, Eigen::Vector3d::Zero());
    std::vector<double> wsum(m, 0.0);
    double err = 0, err_w = 0;
    for (size_t p = 0; p < part.petals.size(); ++p) {
      if (!fit.placed[p]) continue;
      const PetalFrame f = petal_frame(surface, fit.main_axes[p]);
      Eigen::Matrix<double, 2, 3> proj;
      proj << f.x.x(), f.y.x(), f.z.x(), -f.x.y(), -f.y.y(), -f.z.y();
      std::vector<Vec2> q(l.size());
      for (size_t i = 0; i < l.size(); ++i) q[i] = project_to_image(to_camera(f, l[i]), o);
      const std::vector<double>* w = p < occ.weights.size() ? &occ.weights[p] : nullptr;
      for (size_t k = 0; k < m; ++k) {
        const size_t v = static_cast<size_t>(out.boundary[k]);
        const Target t = find_target(q[v], loop_tangent(q, out.boundary, k), part.petals[p].contour, w, opt.reach * radius);
        if (!t.found || t.weight <= 0) continue;
        a[k] += t.weight * proj.transpose() * proj;
        b[k] += t.weight * proj.transpose() * (t.point - o);
        wsum[k] += t.weight;
        err += t.weight * (q[v] - t.point).norm();
        err_w += t.weight;
      }
    }
    if (!(err_w > 0)) break;
    err /= err_w;
    if (!(err < best * (1 - opt.min_gain))) break;
    best = err;
    best_l = l;
    out.joint_errors.push_back(err);
    if (round == opt.joint_rounds) break;
    // The least-squares place of each boundary vertex; a little of its present place keeps the
    // depth a front view cannot see.
    std::vector<Vec3> place(m);
    for (size_t k = 0; k < m; ++k) {
      const Vec3 now = l[static_cast<size_t>(out.boundary[k])];
      const double lambda = 1e-3 * wsum[k] + 1e-9;
      place[k] = (a[k] + lambda * Eigen::Matrix3d::Identity()).ldlt().solve(b[k] + lambda * now);
    }
    smooth_loop(place, opt.smoothing_steps);
    std::vector<core::SoftTarget> targets;
    for (size_t k = 0; k < m; ++k)
      if (wsum[k] > 0) targets.push_back({out.boundary[k], place[k], opt.w_con});
    if (targets.empty()) break;
    l = core::deform_mean_value(code, l, targets, {opt.w_geo, 2});
  }
  out.template_mesh.positions = best_l;
}

// The template's length along the generatrix: its farthest vertex's arc length.
double template_length(const PetalMeshFit& out) {
  double length = 0;
  for (const Vec2& c : out.template_chart) length = std::max(length, c.x());
  return length;
}

// E_occ's fixed targets for petal p, from its starting copy `c0` (camera frame).
std::vector<core::SoftTarget> occlusion_targets(const Revolution& surface, const Partition& part, const Occlusion& occ, size_t p,
                                                double main_axis, const std::vector<Vec3>& c0, const PetalMeshOptions& opt,
                                                PetalMeshFit& out) {
  std::vector<core::SoftTarget> targets;
  if (p >= occ.hidden_sides.size() || opt.w_occ <= 0) return targets;
  if (occ.hidden_sides[p] >= 2) {
    targets.push_back({out.tip, c0[static_cast<size_t>(out.tip)] - Vec3(0, 0, opt.occ_push * template_length(out)), opt.w_occ});
    out.moves[p] = OcclusionMove::pushed_back;
  } else if (occ.hidden_sides[p] == 1) {
    // The hidden side: where the junction whose back this petal is lies about R from its axis
    // (a positive chart arc is a positive angle).
    double side = 0;
    for (const Junction& j : occ.junctions) {
      if (j.back != static_cast<int>(p)) continue;
      const Vec2 v = part.silhouette[static_cast<size_t>(part.valleys[static_cast<size_t>(j.valley)])];
      const std::optional<Vec3> lifted = surface.lift(Vec2(v.x() - part.centre.x(), part.centre.y() - v.y()));
      if (lifted) side = wrap(surface.chart(*lifted).y() - main_axis) > 0 ? 1 : -1;
    }
    if (side == 0) return targets;
    const Vec3 axis = petal_frame(surface, main_axis).x;
    const double angle = opt.occ_turn * M_PI / 180;
    double dz = 0;
    for (size_t i = 0; i < c0.size(); ++i)
      if (out.template_chart[i].y() * side > 0) dz += rotate(c0[i], axis, angle).z() - c0[i].z();
    const double turn = dz > 0 ? -angle : angle;
    for (size_t i = 0; i < c0.size(); ++i) targets.push_back({static_cast<int>(i), rotate(c0[i], axis, turn), opt.w_occ});
    out.moves[p] = OcclusionMove::turned;
  }
  return targets;
}

// Sec. 4.4-4.5: petal p's copy moved so its projected boundary meets its own contour where
// that is seen, each vertex keeping its depth; the hidden rest is filled by Eq. 1's shape term.
core::TriangleMesh individual_fit(const Revolution& surface, const SurfaceFit& fit, const Partition& part, const Occlusion& occ,
                                  const core::MeanValueEncoding& code, size_t p, double radius, const PetalMeshOptions& opt,
                                  PetalMeshFit& out, int& rounds) {
  const Vec2 o = part.centre;
  const PetalFrame f = petal_frame(surface, fit.main_axes[p]);
  core::TriangleMesh mesh = out.template_mesh;
  for (Vec3& v : mesh.positions) v = to_camera(f, v);
  const std::vector<Vec3> c0 = mesh.positions;
  const std::vector<core::SoftTarget> occ_targets = occlusion_targets(surface, part, occ, p, fit.main_axes[p], c0, opt, out);
  const std::vector<double>* w = p < occ.weights.size() ? &occ.weights[p] : nullptr;
  std::vector<Vec3> c = c0;
  // A turned petal starts from its turned pose (E_occ then holds it there): the shape term's
  // frames follow a rotation only a little each solve, so a soft pull alone turned it by little.
  if (out.moves[p] == OcclusionMove::turned)
    for (const core::SoftTarget& t : occ_targets) c[static_cast<size_t>(t.vertex)] = t.position;
  // "Vertices keeping their depth" (Sec. 4.4): every vertex is held at its starting depth, so
  // the fit moves the petal in the image plane. Left free, the depths took up what the image
  // asked (a rotation-invariant shape term shrinks a petal's image most cheaply by tilting it),
  // and a real sunflower's flat petals came out bent up and down by a fifth of their length.
  // A petal pushed back (E_occ) keeps depths that fall linearly to the push at its tip.
  std::vector<core::SoftTarget> depth_targets;
  if (opt.keep_depth > 0) {
    const double length = template_length(out);
    const double push = out.moves[p] == OcclusionMove::pushed_back ? opt.occ_push * length : 0.0;
    for (size_t i = 0; i < c.size(); ++i) {
      const double ramp = length > 0 ? std::max(0.0, out.template_chart[i].x()) / length : 0.0;
      depth_targets.push_back({static_cast<int>(i), c[i] - Vec3(0, 0, push * ramp), opt.keep_depth, Vec3(0, 0, 1)});
    }
  }
  std::vector<Vec3> best_c = c;
  // The seen boundary's targets at positions x, each the closest point to its vertex that
  // projects onto its target (its depth kept), with weight `weight`; and their mean distance.
  auto contour_targets = [&](const std::vector<Vec3>& x, double weight, std::vector<core::SoftTarget>& targets) {
    std::vector<Vec2> q(x.size());
    for (size_t i = 0; i < x.size(); ++i) q[i] = project_to_image(x[i], o);
    double err = 0;
    int n = 0;
    for (size_t k = 0; k < out.boundary.size(); ++k) {
      const size_t v = static_cast<size_t>(out.boundary[k]);
      const Target t = find_target(q[v], loop_tangent(q, out.boundary, k), part.petals[p].contour, w, opt.reach * radius);
      if (!t.found || t.weight < opt.visible_weight) continue;
      targets.push_back({static_cast<int>(v), Vec3(t.point.x() - o.x(), o.y() - t.point.y(), x[v].z()), weight,
                         depth_targets.empty() ? Vec3(1, 1, 1) : Vec3(1, 1, 0)});
      err += (q[v] - t.point).norm();
      ++n;
    }
    return n ? err / n : std::numeric_limits<double>::quiet_NaN();
  };
  double best = std::numeric_limits<double>::infinity();
  for (int round = 0; round <= opt.individual_rounds; ++round) {
    std::vector<core::SoftTarget> targets = occ_targets;
    targets.insert(targets.end(), depth_targets.begin(), depth_targets.end());
    const double err = contour_targets(c, opt.w_con_individual, targets);
    if (std::isnan(err)) break;
    // E_occ moves the petal off its contour's depth, so the error alone does not stop a fit
    // that has it before its first rounds are done.
    if (!(err < best * (1 - opt.min_gain)) && (occ_targets.empty() || round >= opt.individual_rounds / 2)) break;
    if (err < best) best = err, best_c = c;
    if (round == opt.individual_rounds) break;
    c = core::deform_mean_value(code, c, targets, {opt.w_geo, 2});
    ++rounds;
  }
  mesh.positions = occ_targets.empty() ? best_c : c;
  // Sec. 4.4 ends with each petal deformed to its own contour: the seen boundary is put on it
  // (a strong last pull, `snap_weight`), the shape term carrying the rest along.
  std::vector<core::SoftTarget> targets = occ_targets;
  targets.insert(targets.end(), depth_targets.begin(), depth_targets.end());
  if (opt.snap_weight > 0 && !std::isnan(contour_targets(mesh.positions, opt.snap_weight, targets)))
    mesh.positions = core::deform_mean_value(code, mesh.positions, targets, {opt.w_geo, 3});
  targets.clear();
  const double end = contour_targets(mesh.positions, 1.0, targets);
  out.individual_errors[p] = std::isnan(end) ? 0.0 : end;
  mesh.compute_normals();
  return mesh;
}

}  // namespace

PetalMeshFit fit_petal_meshes(const Revolution& surface, const SurfaceFit& fit, const Partition& partition, const Occlusion& occlusion,
                              const PetalMeshOptions& opt) {
  core::require_range("petal_mesh.mesh_edge", opt.mesh_edge, 0.005, 0.5);
  core::require_range("petal_mesh.w_geo", opt.w_geo, 1e-6, 1e6);
  core::require_range("petal_mesh.w_con", opt.w_con, 1e-6, 1e6);
  core::require_range("petal_mesh.w_con_individual", opt.w_con_individual, 1e-6, 1e6);
  core::require_range("petal_mesh.snap_weight", opt.snap_weight, 0.0, 1e9);
  core::require_range("petal_mesh.keep_depth", opt.keep_depth, 0.0, 1e9);
  core::require_range("petal_mesh.w_occ", opt.w_occ, 0.0, 1e6);
  core::require_range("petal_mesh.joint_rounds", opt.joint_rounds, 0, 1000);
  core::require_range("petal_mesh.individual_rounds", opt.individual_rounds, 0, 1000);
  core::require_range("petal_mesh.min_gain", opt.min_gain, 0.0, 1.0);
  core::require_range("petal_mesh.reach", opt.reach, 0.01, 2.0);
  core::require_range("petal_mesh.smoothing_steps", opt.smoothing_steps, 0, 100);
  core::require_range("petal_mesh.visible_weight", opt.visible_weight, 0.0, 1.0);
  core::require_range("petal_mesh.occ_push", opt.occ_push, 0.0, 2.0);
  core::require_range("petal_mesh.occ_turn", opt.occ_turn, 0.0, 90.0);
  const size_t n = partition.petals.size();
  if (fit.main_axes.size() != n || fit.placed.size() != n)
    throw InputError("petal mesh: the surface fit has " + std::to_string(fit.main_axes.size()) + " main axes for " + std::to_string(n) + " petals");
  PetalMeshFit out;
  build_template(surface, fit.template_contour, opt, out);
  double radius = 0;
  for (const PetalContour& pc : partition.petals) radius += (pc.tip - partition.centre).norm() / static_cast<double>(n);
  joint_fit(surface, fit, partition, occlusion, std::max(radius, 1.0), opt, out);
  out.template_mesh.compute_normals();
  const core::MeanValueEncoding code = core::encode_mean_value(out.template_mesh);
  out.petals.resize(n);
  out.moves.assign(n, OcclusionMove::none);
  out.individual_errors.assign(n, 0.0);
  // The petals one by one in parallel: each writes only its own entries of `out`.
  std::vector<int> rounds(n, 0);
  tbb::parallel_for(size_t{0}, n, [&](size_t p) {
    if (fit.placed[p]) out.petals[p] = individual_fit(surface, fit, partition, occlusion, code, p, std::max(radius, 1.0), opt, out, rounds[p]);
  });
  for (int r : rounds) out.individual_rounds += r;
  return out;
}

}  // namespace anthesis::photo
