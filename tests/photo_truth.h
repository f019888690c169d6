#pragma once
// The simulated photo's truth as the photo tests measure against it.
#include <map>

#include "photo/petals.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/photo.h"

namespace anthesis::photo::test_truth {

// A plant point in the photo's camera frame, pixels, the flower centre at the origin (what
// PhotoFit's camera frame is).
inline core::Vec3 camera_pixels(const synth::Photo& ph, const core::Vec3& p) {
  const double k = ph.camera.height / (2.0 * ph.camera.half_height);
  const core::Vec3 d = p - ph.centre_point;
  return k * core::Vec3(d.dot(ph.camera.right), d.dot(ph.camera.up), -d.dot(ph.camera.forward));
}

// The truth organ that most of a petal's region shows.
inline int organ_of(const synth::Photo& ph, const PetalContour& pc) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Vec2& q : pc.contour) x0 = std::min(x0, q.x()), y0 = std::min(y0, q.y()), x1 = std::max(x1, q.x()), y1 = std::max(y1, q.y());
  std::map<int, int> count;
  for (int y = std::max(0, static_cast<int>(y0)); y < std::min(ph.image.height, static_cast<int>(y1) + 1); ++y)
    for (int x = std::max(0, static_cast<int>(x0)); x < std::min(ph.image.width, static_cast<int>(x1) + 1); ++x) {
      const bool in = inside_polygon(Vec2(x + 0.5, y + 0.5), pc.contour);
      if (in) ++count[ph.organ[static_cast<size_t>(y) * ph.image.width + x]];
    }
  int best = -1, most = 0;
  for (const auto& [o, c] : count)
    if (o >= 0 && c > most) most = c, best = o;
  return best;
}

// A preset's flower (seed 1) and its simulated photo, square, at an elevation.
struct Case {
  flower::Plant truth;
  synth::Photo photo;
};

inline Case simulated(const char* preset, double elevation, int side) {
  Case c;
  c.truth = procedural::generate_flower(procedural::preset_params(preset), 1);
  synth::PhotoOptions po;
  po.width = po.height = side;
  po.elevation = elevation;
  c.photo = synth::simulate_photo(c.truth, po);
  return c;
}

}  // namespace anthesis::photo::test_truth
