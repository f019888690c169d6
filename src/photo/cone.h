#pragma once
/// The flower's orientation cone (paper 001, Sec. 4.1, Fig. 4): an ellipse through the petal tips
/// whose minor axis passes through the centre o is, under parallel projection, the image of the
/// cone's base circle; its axis ratio gives the tilt of the flower's axis R from the view
/// direction, and the side of o its ellipse centre lies on gives R's direction in the image.
#include <vector>

#include "core/types.h"

namespace anthesis::photo {

using core::Vec2;
using core::Vec3;

struct ConeOptions {
  /// The ellipse is the image of two circles mirrored in the image plane: false, R points toward
  /// the camera (the flower faces it, we look into it); true, away (PhotoSession::flip_tilt).
  bool flip_tilt = false;
  int max_iterations = 100;   ///< the geometric refinement's Levenberg-Marquardt iterations
  /// The tips' noise is never taken below this (pixels) when the uncertainty is estimated, so four
  /// tips (an exact fit) still report one.
  double min_noise = 0.5;
};

struct Cone {
  Vec2 apex = Vec2::Zero();            ///< o, pixels
  Vec2 ellipse_centre = Vec2::Zero();  ///< e_t's centre, pixels: o + r, r the image of the axis
  double major = 0;                    ///< e_t's semi-axes, pixels: the base circle's radius, and that times cos(tilt)
  double minor = 0;
  Vec2 minor_direction = Vec2(0, 1);   ///< unit, image coordinates, from o toward the ellipse centre (any sign when they coincide)
  /// R in the camera's frame: x right, y up (the image's -y), z toward the camera.
  Vec3 axis = Vec3::UnitZ();
  double tilt = 0;                     ///< degrees between R and the view direction (0: seen from the front)
  double height = 0;                   ///< pixels from o to the base circle's centre along R (0 when tilt is 0)
  /// One standard deviation of R's direction, degrees, from the tips' residual noise carried
  /// through the fit; large for near-front views, where the tilt is ill-conditioned.
  double axis_uncertainty = 0;
  double rms = 0;                      ///< pixels: the tips' root-mean-square distance to the ellipse
  int tips = 0;
  int iterations = 0;
  bool converged = false;
};

/// The cone through `tips` with apex `o`. Throws InputError for fewer than 4 tips (the ellipse
/// with its centre on a line through o has 4 unknowns) or non-finite points.
Cone fit_cone(const std::vector<Vec2>& tips, const Vec2& o, const ConeOptions& opt = {});

/// Pixels of the ellipse e_t, `n` points.
std::vector<Vec2> cone_ellipse(const Cone& c, int n = 64);

}  // namespace anthesis::photo
