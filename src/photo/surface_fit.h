#pragma once
/// The underlying flower surface refined (paper 001, Sec. 4.2, Fig. 5-6): each petal's contour
/// back-projected onto the surface of revolution, its main axis (the meridian halving its area),
/// the template contour C_t averaged over the petals aligned on their axes, and the radii of
/// about 20 circles along the generatrix rescaled (their heights kept) so the template's images
/// meet the observed contours, smoothed by a cubic; template and surface alternate while the
/// contour error falls.
#include <vector>

#include "photo/petals.h"
#include "photo/revolution.h"

namespace anthesis::photo {

struct SurfaceFitOptions {
  int circles = 20;            ///< circles along the generatrix whose radii are fitted (Sec. 4.2: about 20)
  int max_rounds = 10;         ///< alternations of template and surface at most
  double min_gain = 0.005;     ///< stop once a round lowers the contour error by less than this fraction
  int contour_samples = 120;   ///< points a petal's contour is resampled to
  int template_samples = 90;   ///< polar samples of the template contour about its centroid
  /// The generatrix as a parametric cubic (z(t), r(t)): each circle's height fitted with its
  /// radius, so a bowl can rise from a flat start and a recurved lily tepal bend back. false: the
  /// paper's circles keep their heights and only r(t) is fitted.
  bool move_heights = true;
  /// With move_heights, the weight (per crossing, against the image's pixels) keeping a circle's
  /// present height: it decides the height where the view along R cannot (a front view).
  double height_prior = 0.05;
  /// A crossing whose observed point lies further than this fraction of its distance from the
  /// circle's centre is left out (near o, where the petals' sides run along the rays).
  double max_jump = 0.5;
};

struct SurfaceFit {
  Revolution surface;          ///< the refined surface (the start's when no round helped)
  /// C_t in a petal's chart: (arc length along the generatrix, arc along the parallel from the
  /// main axis), pixels.
  std::vector<Vec2> template_contour;
  std::vector<double> main_axes;  ///< each petal's main axis X_p, as its angle about R
  std::vector<char> placed;       ///< 1 where the petal's contour back-projected onto the surface (its axis is known)
  /// The contour error (pixels: the mean distance between each petal's contour and the image of
  /// the template placed on its axis, both ways, averaged over petals) of the start and after
  /// each round kept.
  std::vector<double> errors;
  int rounds = 0;              ///< rounds kept (each lowered the error)
};

/// Refines `start` (a cone_revolution) from the petals' contours; `o` is the centre, pixels.
/// `weights` (optional, one a contour point of each petal, Occlusion::weights) make occluded
/// points count less in C_t and the radius fit (Sec. 4.5). Petals whose contour misses the
/// surface are left out of the averages. Throws InputError for options out of range, fewer than
/// 2 petals, or weights for another number of petals.
SurfaceFit fit_surface(const Revolution& start, const std::vector<PetalContour>& petals, const Vec2& o, const SurfaceFitOptions& opt = {},
                       const std::vector<std::vector<double>>* weights = nullptr);

/// The image of the template contour placed on a petal's main axis.
std::vector<Vec2> project_template(const Revolution& surface, const std::vector<Vec2>& template_contour, double main_axis, const Vec2& o);

}  // namespace anthesis::photo
