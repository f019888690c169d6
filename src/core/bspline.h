#pragma once
/// B-spline curves and tensor-product surfaces (cubic by default), parameterised on [0, 1].
#include <array>
#include <vector>

#include "core/mesh.h"
#include "core/polyline.h"
#include "core/types.h"

namespace anthesis::core {

enum class KnotType {
  Open,     ///< uniform knots; the curve starts and ends inside the control polygon
  Clamped,  ///< end knots repeated degree+1 times; the curve interpolates the end points
  Closed,   ///< periodic: control points wrap around, C2 everywhere for cubics
};

/// The degree + 1 basis functions that are nonzero at knot value u, and their derivatives with
/// respect to u (Piegl & Tiller, The NURBS Book, A2.1 and A2.3): the building block of fitting
/// and of rational curves. Degrees up to 7.
struct BSplineBasis {
  int span = 0;  ///< knots[span] <= u < knots[span + 1], within the valid spans degree .. n - 1
  /// values[k][j]: k-th derivative (k <= 2) of basis function span - degree + j at u.
  std::array<std::array<double, 8>, 3> values{};
};
/// `knots` has n + degree + 1 entries for n control points; u is clamped to
/// [knots[degree], knots[n]]; derivatives above `order` (at most 2) are left zero.
BSplineBasis bspline_basis(const std::vector<double>& knots, int degree, double u, int order = 0);

class BSplineCurve {
 public:
  /// Throws InputError when there are too few control points for the degree (degree + 1, or
  /// degree for closed curves) or a point is not finite.
  BSplineCurve(std::vector<Vec3> control, KnotType type = KnotType::Clamped, int degree = 3);

  Vec3 evaluate(double t) const;                     ///< t in [0, 1], clamped
  Vec3 derivative(double t, int order = 1) const;    ///< d^order C / dt^order, order 1 or 2
  /// `count` points at evenly spaced parameters; for closed curves the end is not repeated.
  std::vector<Vec3> sample(int count) const;
  Polyline polyline(int count) const;

  int degree() const { return degree_; }
  KnotType type() const { return type_; }
  const std::vector<Vec3>& control_points() const { return control_; }
  const std::vector<double>& knots() const { return knots_; }

 private:
  std::vector<Vec3> control_;  ///< for closed curves, with the first `degree` points repeated
  std::vector<double> knots_;
  KnotType type_;
  int degree_;
  double u0_ = 0.0, u1_ = 1.0;  ///< the valid knot domain
  std::vector<Vec3> evaluate_all(double t, int max_order) const;
};

class BSplineSurface {
 public:
  /// Control net of nu x nv points, row-major: control[i * nv + j] is (u index i, v index j).
  BSplineSurface(std::vector<Vec3> control, int nu, int nv, KnotType type_u = KnotType::Clamped,
                 KnotType type_v = KnotType::Clamped, int degree_u = 3, int degree_v = 3);

  Vec3 evaluate(double u, double v) const;
  Vec3 derivative_u(double u, double v) const;
  Vec3 derivative_v(double u, double v) const;
  /// Unit normal du x dv; falls back to a neighbouring parameter where the surface is singular.
  Vec3 normal(double u, double v) const;
  /// Grid of su x sv samples (su, sv >= 2) with UVs (u to the right, v downwards) and normals.
  /// A closed direction wraps around without a duplicated seam, so the mesh is watertight there.
  TriangleMesh tessellate(int su, int sv) const;

  int nu() const { return nu_; }
  int nv() const { return nv_; }

 private:
  struct Basis {
    int span;
    std::vector<double> n[2];  ///< basis values and first derivatives, degree + 1 each
  };
  struct Dir {
    std::vector<double> knots;
    int degree;
    int count;  ///< control points in this direction, with the periodic repeats
    KnotType type;
    double u0, u1;
  };
  std::vector<Vec3> control_;  ///< expanded for periodic directions
  int nu_, nv_;                ///< user-facing counts
  Dir du_, dv_;
  Basis basis(const Dir& d, double t) const;
  Vec3 combine(const Basis& bu, int du, const Basis& bv, int dv) const;
};

}  // namespace anthesis::core
