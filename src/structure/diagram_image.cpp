#include "structure/diagram_image.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace anthesis::structure {

namespace {

using core::Vec2;
using core::Vec3;
constexpr double kPi = std::numbers::pi;

/// One symbol: where it sits (centre, azimuth), how big, and what it is.
struct Symbol {
  flower::OrganKind kind;
  double azimuth;  ///< radians, 0 at the top, clockwise
  double radius;   ///< of its ring, in units of the diagram's radius
  double span;     ///< angular half-width, radians
  double thick;    ///< radial half-thickness
};

/// Signed distance to an annular sector of ring radius r, half-thickness t and half-angle a
/// centred at azimuth 0, with round ends (a crescent's outline).
double crescent(const Vec2& p, double r, double t, double a) {
  const double ang = std::atan2(p.x(), -p.y());  // 0 at the top, clockwise
  const double rho = p.norm();
  if (std::abs(ang) <= a) return std::abs(rho - r) - t;
  const double end = a * (ang > 0 ? 1.0 : -1.0);
  const Vec2 tip(r * std::sin(end), -r * std::cos(end));
  return (p - tip).norm() - t;
}

/// Coverage of a pixel by a shape of signed distance d (pixels), anti-aliased over a pixel.
double cover(double d) { return std::clamp(0.5 - d, 0.0, 1.0); }

Vec3 ink(flower::OrganKind k) {
  switch (k) {
    case flower::OrganKind::Sepal: return Vec3(0.18, 0.42, 0.16);
    case flower::OrganKind::Petal: return Vec3(0.78, 0.25, 0.45);
    case flower::OrganKind::Stamen: return Vec3(0.80, 0.55, 0.08);
    default: return Vec3(0.20, 0.35, 0.18);
  }
}

}  // namespace

core::Image draw_floral_diagram(const FloralDiagram& d, int size) {
  check(d);
  if (size < 64 || size > 8192) throw InputError("floral diagram image: size = " + std::to_string(size) + " is outside [64, 8192]");
  // Rings from the outside in: sepals, petals, stamens, each kind in its own order.
  std::vector<int> order;
  for (const flower::OrganKind k : {flower::OrganKind::Sepal, flower::OrganKind::Petal, flower::OrganKind::Stamen})
    for (int w = 0; w < static_cast<int>(d.whorls.size()); ++w)
      if (d.whorls[static_cast<size_t>(w)].kind == k) order.push_back(w);
  const int rings = static_cast<int>(order.size());
  const double inner = 0.34, outer = 0.80;
  std::vector<double> ring_radius(d.whorls.size(), 0.5);
  for (int i = 0; i < rings; ++i)
    ring_radius[static_cast<size_t>(order[static_cast<size_t>(i)])] = rings == 1 ? 0.6 : outer - (outer - inner) * i / (rings - 1.0);
  const double spacing = rings > 1 ? (outer - inner) / (rings - 1.0) : 0.3;
  std::vector<Symbol> symbols;
  for (const FloralSite& s : layout(d)) {
    if (s.whorl < 0) continue;
    const Whorl& w = d.whorls[static_cast<size_t>(s.whorl)];
    Symbol sym;
    sym.kind = s.kind;
    sym.azimuth = std::atan2(s.direction.x(), -s.direction.z());  // +z of the flower toward the viewer: down the page
    sym.radius = ring_radius[static_cast<size_t>(s.whorl)];
    const double step = kPi / std::max(1, w.count);  // half the angle between members
    if (s.kind == flower::OrganKind::Stamen) {
      sym.span = std::min(0.5 * step, 0.09 / sym.radius);
      sym.thick = std::min(0.045, 0.35 * spacing);
    } else {
      sym.thick = std::min(0.05, 0.3 * spacing);
      sym.span = std::max(0.2 * step, 0.85 * step - 1.6 * sym.thick / sym.radius);  // the round ends kept apart
    }
    symbols.push_back(sym);
  }
  const double pistil_r = 0.16;
  int carpels = 3;  // the diagram does not say; three, as in the lilies and tulips it was drawn for
  if (find_whorl(d, flower::OrganKind::Petal) >= 0 && d.whorls[static_cast<size_t>(find_whorl(d, flower::OrganKind::Petal))].count % 5 == 0)
    carpels = 5;

  core::Image img(size, size, core::Vec4(0.97, 0.97, 0.95, 1.0));
  const double R = 0.5 * size;  // the diagram's radius, pixels
  const double px = 1.0 / R;    // a pixel, in diagram units
  tbb::parallel_for(0, size, [&](int y) {
    for (int x = 0; x < size; ++x) {
      const Vec2 p((x + 0.5 - R) / R, (y + 0.5 - R) / R);
      Vec3 c(0.97, 0.97, 0.95);
      auto paint = [&](const Vec3& colour, double coverage) { c = (1.0 - coverage) * c + coverage * colour; };
      // The mother axis: a small ring at the top.
      paint(Vec3(0.3, 0.3, 0.3), cover((std::abs((p - Vec2(0, -0.93)).norm() - 0.035) - 0.008) / px));
      for (const Symbol& s : symbols) {
        // The point in the symbol's frame: its azimuth turned to the top.
        const double ca = std::cos(s.azimuth), sa = std::sin(s.azimuth);
        const Vec2 q(ca * p.x() + sa * p.y(), -sa * p.x() + ca * p.y());
        if (s.kind == flower::OrganKind::Stamen) {
          // Two lobes (thecae) side by side along the ring, each with its pollen sac line.
          const Vec2 centre(0, -s.radius);
          const double lobe = s.thick;
          for (const double side : {-1.0, 1.0}) {
            const Vec2 lc = centre + Vec2(side * 0.9 * lobe, 0.0);
            const double dl = (q - lc).norm() - lobe;
            paint(ink(s.kind), cover(dl / px));
            paint(Vec3(0.35, 0.22, 0.02), cover((std::abs(dl + 0.35 * lobe) - 0.004) / px));
          }
          continue;
        }
        const double dc = crescent(q, s.radius, s.thick, s.span);
        paint(ink(s.kind), cover(dc / px));
        paint(Vec3(0.15, 0.15, 0.15), cover((std::abs(dc) - 0.005) / px));  // outline
        if (s.kind == flower::OrganKind::Sepal) {  // the keel: a short midrib outward
          const double keel = std::max(std::abs(q.x()) - 0.006, std::abs(q.y() + s.radius + s.thick * 0.6) - s.thick * 0.9);
          paint(Vec3(0.1, 0.25, 0.08), cover(keel / px));
        }
      }
      // The gynoecium: a circle divided into its carpels, an ovule in each.
      const double rho = p.norm();
      paint(ink(flower::OrganKind::Pistil), cover((rho - pistil_r) / px));
      paint(Vec3(0.12, 0.2, 0.1), cover((std::abs(rho - pistil_r) - 0.006) / px));
      for (int k = 0; k < carpels; ++k) {
        const double a = 2.0 * kPi * k / carpels;
        const Vec2 dir(std::sin(a), -std::cos(a));
        const double along = p.dot(dir), off = std::abs(p.x() * dir.y() - p.y() * dir.x());
        if (along > 0.0 && rho < pistil_r) paint(Vec3(0.12, 0.2, 0.1), cover((off - 0.004) / px));
        const double mid = a + kPi / carpels;
        const Vec2 ov = 0.55 * pistil_r * Vec2(std::sin(mid), -std::cos(mid));
        paint(Vec3(0.95, 0.95, 0.85), cover(((p - ov).norm() - 0.025) / px));
      }
      img.set_linear(x, y, Vec3(core::srgb_to_linear(c.x()), core::srgb_to_linear(c.y()), core::srgb_to_linear(c.z())));
    }
  });
  return img;
}

}  // namespace anthesis::structure
