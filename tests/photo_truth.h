#pragma once
// The simulated photo's truth as the photo tests measure against it.
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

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

// Calls f(x, y) for each pixel whose centre is inside the closed polygon (even-odd, the same
// crossings as inside_polygon), row by row: a row's crossings sorted, the pixels between each
// odd one and the next. O(rows x edges) where testing each pixel is O(pixels x edges).
template <class F>
void for_pixels_inside(const std::vector<Vec2>& loop, int width, int height, F&& f) {
  if (loop.size() < 3) return;
  double y0 = 1e300, y1 = -1e300;
  for (const Vec2& q : loop) y0 = std::min(y0, q.y()), y1 = std::max(y1, q.y());
  std::vector<double> xs;
  for (int y = std::max(0, static_cast<int>(y0)); y < std::min(height, static_cast<int>(y1) + 1); ++y) {
    const double py = y + 0.5;
    xs.clear();
    for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
      const Vec2 &a = loop[i], &b = loop[j];
      if ((a.y() > py) != (b.y() > py)) xs.push_back((b.x() - a.x()) * (py - a.y()) / (b.y() - a.y()) + a.x());
    }
    std::sort(xs.begin(), xs.end());
    for (size_t k = 1; k < xs.size(); k += 2)
      for (int x = std::max(0, static_cast<int>(std::ceil(xs[k - 1] - 0.5))); x < width && x + 0.5 < xs[k]; ++x) f(x, y);
  }
}

// The truth organ that most of a petal's region shows.
inline int organ_of(const synth::Photo& ph, const PetalContour& pc) {
  std::map<int, int> count;
  for_pixels_inside(pc.contour, ph.image.width, ph.image.height,
                    [&](int x, int y) { ++count[ph.organ[static_cast<size_t>(y) * ph.image.width + x]]; });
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
