// The sheet primitive (paper 000, Sec. 4.3 and 5.2): the curve network, the surface's
// initialisation by multiple shortest paths (Fig. 11), offsets and inflation.
#include "ct/sheet.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "core/error.h"

namespace anthesis::ct {
namespace {

double length(const std::vector<Vec3>& p) {
  double l = 0.0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

/// Resampled to exactly `count` points at equal arc length, both ends kept exactly.
std::vector<Vec3> resample_count(const std::vector<Vec3>& p, int count) {
  if (p.size() < 2 || count < 2) return {p.front(), p.back()};
  std::vector<double> s(p.size(), 0.0);
  for (size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  std::vector<Vec3> out;
  out.reserve(static_cast<size_t>(count));
  out.push_back(p.front());
  size_t j = 0;
  for (int k = 1; k + 1 < count; ++k) {
    const double t = s.back() * k / (count - 1);
    while (j + 2 < p.size() && s[j + 1] < t) ++j;
    const double span = s[j + 1] - s[j];
    const double u = span > 0 ? (t - s[j]) / span : 0.0;
    out.push_back(p[j] + u * (p[j + 1] - p[j]));
  }
  out.push_back(p.back());
  return out;
}

int count_for(double len, double spacing) { return std::max(2, static_cast<int>(std::lround(len / spacing)) + 1); }

/// The angle of p about b1, from b2 towards b3.
double angle(const SheetFrame& f, const Vec3& p) {
  const Vec3 d = p - f.top;
  return std::atan2(d.dot(f.b3), d.dot(f.b2));
}

/// A difference of angles in (-pi, pi].
double wrap(double a) {
  while (a > core::kPi) a -= 2 * core::kPi;
  while (a <= -core::kPi) a += 2 * core::kPi;
  return a;
}

/// Vertices welded by position: the network's points are the same doubles in every loop.
struct Welder {
  core::TriangleMesh mesh;
  std::map<std::tuple<double, double, double>, int> index;
  int at(const Vec3& p, const core::Vec2& uv) {
    const auto key = std::make_tuple(p.x(), p.y(), p.z());
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    const int v = mesh.add_vertex(p);
    mesh.uvs.push_back(uv);
    index.emplace(key, v);
    return v;
  }
};

/// One four-sided loop (Fig. 11): bottom and top run left to right, left and right bottom to
/// top; they meet at the corners. Vertical shortest paths (M = I, in V_f) join corresponding
/// points of the bottom and the top (the paper's index formula when their counts differ), each
/// resampled to the sides' count; the grid of their points is triangulated, a quad whose two
/// bottom (or top) corners are one point becoming a triangle. v0, v1: the loop's span of v.
void mesh_loop(const Metric& identity, const std::vector<Vec3>& bottom, const std::vector<Vec3>& top, const std::vector<Vec3>& left,
               const std::vector<Vec3>& right, double v0, double v1, const SheetOptions& opt, Welder& w) {
  const int nv = count_for(std::max(length(left), length(right)), opt.spacing);
  const int nb = static_cast<int>(bottom.size()), nt = static_cast<int>(top.size());
  const int k = std::max(nb, nt);
  // The paper's correspondence (1-based): j = floor((N_b - 2)/(N_t - 2) (i - 2) + 2) for the
  // longer curve's i, ends pinned to ends.
  auto partner = [](int i, int n_long, int n_short) {
    if (i == 0) return 0;
    if (i == n_long - 1) return n_short - 1;
    if (n_short <= 2 || n_long <= 2) return static_cast<int>(std::lround(i * (n_short - 1.0) / (n_long - 1.0)));
    const int one = static_cast<int>(std::floor(static_cast<double>(n_short - 2) / (n_long - 2) * (i + 1 - 2) + 2));
    return std::clamp(one - 1, 0, n_short - 1);
  };
  std::vector<std::vector<Vec3>> columns(static_cast<size_t>(k));
  CurveOptions co = opt.curve;
  const std::vector<Vec3> left_n = resample_count(left, nv), right_n = resample_count(right, nv);
  for (int c = 0; c < k; ++c) {
    const int ib = nb >= nt ? c : partner(c, nt, nb), it = nt >= nb ? c : partner(c, nb, nt);
    const Vec3 a = bottom[static_cast<size_t>(ib)], b = top[static_cast<size_t>(it)];
    std::vector<Vec3> path;
    if (c == 0) {
      path = left;
    } else if (c == k - 1) {
      path = right;
    } else if (opt.transfinite_init) {
      // Coons' bilinearly blended patch of the four sides: what a smooth (thin-plate-like)
      // surface spanning the network starts from, blind to the volume.
      const double u = static_cast<double>(c) / (k - 1);
      const Vec3 b00 = bottom.front(), b10 = bottom.back(), t01 = top.front(), t11 = top.back();
      for (int r = 0; r < nv; ++r) {
        const double v = static_cast<double>(r) / (nv - 1);
        path.push_back((1 - v) * a + v * b + (1 - u) * left_n[static_cast<size_t>(r)] + u * right_n[static_cast<size_t>(r)] -
                       ((1 - u) * (1 - v) * b00 + u * (1 - v) * b10 + (1 - u) * v * t01 + u * v * t11));
      }
    } else {
      path = shortest_voxel_path(identity, a, b, co);
      path.front() = a;  // the network's own points, not their snapped voxels
      if (path.size() < 2) path.push_back(b); else path.back() = b;
    }
    columns[static_cast<size_t>(c)] = resample_count(path, nv);
  }
  std::vector<std::vector<int>> id(static_cast<size_t>(k), std::vector<int>(static_cast<size_t>(nv)));
  for (int c = 0; c < k; ++c)
    for (int r = 0; r < nv; ++r)
      id[static_cast<size_t>(c)][static_cast<size_t>(r)] =
          w.at(columns[static_cast<size_t>(c)][static_cast<size_t>(r)],
               core::Vec2(static_cast<double>(c) / (k - 1), v0 + (v1 - v0) * r / (nv - 1)));
  auto tri = [&](int a, int b, int c) {
    if (a != b && b != c && a != c) w.mesh.add_triangle(a, b, c);
  };
  for (int c = 0; c + 1 < k; ++c)
    for (int r = 0; r + 1 < nv; ++r) {
      const int a = id[static_cast<size_t>(c)][static_cast<size_t>(r)], b = id[static_cast<size_t>(c + 1)][static_cast<size_t>(r)];
      const int d = id[static_cast<size_t>(c)][static_cast<size_t>(r + 1)], e = id[static_cast<size_t>(c + 1)][static_cast<size_t>(r + 1)];
      tri(a, b, e);
      tri(a, e, d);
    }
}

/// The first and last vertex of each loop's boundary-curve piece, control point c to c + 1.
std::vector<Vec3> piece(const CurveFit& f, size_t from, size_t to) {
  const size_t a = static_cast<size_t>(f.fixed[from]), b = static_cast<size_t>(f.fixed[to]);
  if (a <= b) return {f.points.begin() + static_cast<std::ptrdiff_t>(a), f.points.begin() + static_cast<std::ptrdiff_t>(b) + 1};
  std::vector<Vec3> out(f.points.begin() + static_cast<std::ptrdiff_t>(b), f.points.begin() + static_cast<std::ptrdiff_t>(a) + 1);
  std::reverse(out.begin(), out.end());
  return out;
}

/// A polyline cut at fractions of its length (0 < t0 < t1 < 1) into three.
std::array<std::vector<Vec3>, 3> thirds(const std::vector<Vec3>& p) {
  const std::vector<Vec3> fine = resample_count(p, std::max<int>(7, static_cast<int>(p.size()) * 3));
  const size_t n = fine.size(), a = (n - 1) / 3, b = 2 * (n - 1) / 3;
  return {std::vector<Vec3>(fine.begin(), fine.begin() + static_cast<std::ptrdiff_t>(a) + 1),
          std::vector<Vec3>(fine.begin() + static_cast<std::ptrdiff_t>(a), fine.begin() + static_cast<std::ptrdiff_t>(b) + 1),
          std::vector<Vec3>(fine.begin() + static_cast<std::ptrdiff_t>(b), fine.end())};
}

/// How far a ray from p along d stays in V_f outside `mask`, up to the maximum.
double ray_length(const Preprocessed& pre, const Vec3& p, const Vec3& d, const OrganMask* mask, const SheetOptions& opt) {
  for (double s = opt.ray_step; s <= opt.max_offset; s += opt.ray_step)
    if (!open_voxel(pre, p + s * d, mask)) return std::max(opt.min_offset, s - 0.5 * opt.ray_step);
  return opt.max_offset;
}

}  // namespace

std::vector<Vec3> boundary_control_points(std::vector<std::vector<Vec3>>& beams, const std::vector<Vec3>& sheet_top,
                                          const SheetFrame& frame) {
  for (auto& b : beams) {
    // Clockwise seen from b1's tip: the angle about b1 falls from the first point to the last.
    double turn = 0.0;
    for (size_t i = 1; i < b.size(); ++i) turn += wrap(angle(frame, b[i]) - angle(frame, b[i - 1]));
    if (turn > 0.0) std::reverse(b.begin(), b.end());
  }
  auto dr = [&](const std::vector<Vec3>& b) { return frame.receptacle_distance ? frame.receptacle_distance(b[b.size() / 2]) : 0.0; };
  std::stable_sort(beams.begin(), beams.end(), [&](const auto& x, const auto& y) { return dr(x) < dr(y); });
  std::vector<Vec3> out;
  for (const auto& b : beams) out.push_back(b.front());
  // Sheet-top points from the left end's side to the right's: by the angle turned from the top
  // beam's left end, clockwise.
  std::vector<Vec3> tops = sheet_top;
  if (!beams.empty()) {
    const double a0 = angle(frame, beams.back().front());
    std::stable_sort(tops.begin(), tops.end(), [&](const Vec3& x, const Vec3& y) {
      return wrap(angle(frame, x) - a0) > wrap(angle(frame, y) - a0);
    });
  }
  out.insert(out.end(), tops.begin(), tops.end());
  for (auto it = beams.rbegin(); it != beams.rend(); ++it) out.push_back(it->back());
  return out;
}

SheetFit fit_sheet(const Metric& beam_metric, const Metric& bound_metric, const Metric& surface_metric, const std::vector<BeamInput>& input,
                   const std::vector<Vec3>& sheet_top, const SheetFrame& frame, const OrganMask* mask, const SheetOptions& opt) {
  if (input.empty()) throw InputError("a sheet needs at least one beam curve");
  if (!(opt.spacing >= 0.5 && opt.spacing <= 50)) throw InputError("the sheet's vertex spacing must be in [0.5, 50] voxels");
  const Preprocessed& pre = beam_metric.pre();
  SheetFit out;
  // The beams (Sec. 4.3): active curves in M_beam, kept on their sections.
  for (size_t b = 0; b < input.size(); ++b) {
    if (input[b].points.size() < 2) throw InputError("beam curve " + std::to_string(b) + " has fewer than 2 points");
    const CurveFit f = fit_curve(beam_metric, input[b].points, opt.curve, &input[b].section);
    out.beams.push_back(resample(f.points, opt.spacing));
  }
  // The boundary (Fig. 8): through the beams' ends and the sheet-top points, in M_bound.
  const std::vector<Vec3> control = boundary_control_points(out.beams, sheet_top, frame);
  const CurveFit boundary = fit_curve(bound_metric, control, opt.curve);
  out.boundary = boundary.points;
  const size_t m = out.beams.size(), tops = sheet_top.size();
  // The loops: between successive beams, and the top loop above the last, whose boundary arc is
  // cut in thirds (left, top, right).
  const Metric identity(pre, MetricKind::Identity);
  Welder w;
  const double loops = static_cast<double>(m);
  for (size_t i = 0; i + 1 < m; ++i) {
    const std::vector<Vec3> left = piece(boundary, i, i + 1);
    const size_t ri = m + tops + (m - 1 - i), rj = ri - 1;  // control indices of R_i and R_{i+1}
    const std::vector<Vec3> right = piece(boundary, ri, rj);
    mesh_loop(identity, out.beams[i], out.beams[i + 1], left, right, i / loops, (i + 1) / loops, opt, w);
  }
  {
    const std::vector<Vec3> arc = piece(boundary, m - 1, m + tops);
    auto [left, top, right] = thirds(arc);
    std::reverse(right.begin(), right.end());
    const std::vector<Vec3> top_curve = resample_count(top, count_for(length(top), opt.spacing));
    mesh_loop(identity, out.beams[m - 1], top_curve, left, right, (m - 1) / loops, 1.0, opt, w);
  }
  out.initial = w.mesh;
  // Fixed: the mesh's boundary and the beams (the network the surface interpolates).
  std::vector<char> fixed(w.mesh.positions.size(), 0);
  {
    std::map<std::pair<int, int>, int> edges;
    for (const core::Triangle& t : w.mesh.triangles)
      for (int k = 0; k < 3; ++k) ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    for (const auto& [e, count] : edges)
      if (count == 1) fixed[static_cast<size_t>(e.first)] = fixed[static_cast<size_t>(e.second)] = 1;
    for (const auto& b : out.beams)
      for (const Vec3& p : b) {
        const auto it = w.index.find(std::make_tuple(p.x(), p.y(), p.z()));
        if (it != w.index.end()) fixed[static_cast<size_t>(it->second)] = 1;
      }
  }
  out.surface = w.mesh;
  out.initial_energy = surface_energy(surface_metric, out.surface, fixed, opt.beta);
  out.iterations = descend_surface(surface_metric, out.surface, fixed, opt, out.converged);
  out.energy = surface_energy(surface_metric, out.surface, fixed, opt.beta);
  // Offsets (Sec. 4.3): rays along the normal, front and back, stopped at background, at an
  // organ already fitted, or at the maximum; then the two faces stitched at the rim.
  core::TriangleMesh& s = out.surface;
  s.compute_normals();
  const size_t n = s.positions.size();
  out.front.resize(n);
  out.back.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 nrm = s.normals[i].normalized();
    out.front[i] = ray_length(pre, s.positions[i], nrm, mask, opt);
    out.back[i] = ray_length(pre, s.positions[i], -nrm, mask, opt);
  }
  core::TriangleMesh& solid = out.solid;
  for (size_t i = 0; i < n; ++i) {
    solid.add_vertex(s.positions[i] + out.front[i] * s.normals[i].normalized());
    solid.uvs.push_back(s.uvs[i]);
  }
  for (size_t i = 0; i < n; ++i) {
    solid.add_vertex(s.positions[i] - out.back[i] * s.normals[i].normalized());
    solid.uvs.push_back(s.uvs[i]);
  }
  const int off = static_cast<int>(n);
  std::map<std::pair<int, int>, int> directed;
  for (const core::Triangle& t : s.triangles) {
    solid.add_triangle(t[0], t[1], t[2]);
    solid.add_triangle(t[0] + off, t[2] + off, t[1] + off);
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, count] : directed) {
    if (directed.count({e.second, e.first})) continue;  // interior edge
    const int a = e.first, b = e.second;  // a boundary edge a -> b of the front face
    solid.add_triangle(b, a, a + off);
    solid.add_triangle(b, a + off, b + off);
  }
  if (solid.volume() < 0.0)
    for (core::Triangle& t : solid.triangles) std::swap(t[1], t[2]);
  solid.compute_normals();
  return out;
}

}  // namespace anthesis::ct
