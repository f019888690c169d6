#pragma once
// The simulated photo's truth as the photo tests measure against it.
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

// The truth organ that most of a petal's region shows.
inline int organ_of(const synth::Photo& ph, const PetalContour& pc) {
  std::map<int, int> count;
  const std::vector<uint8_t> in = polygon_mask(pc.contour, ph.image.width, ph.image.height);
  for (size_t i = 0; i < in.size(); ++i)
    if (in[i]) ++count[ph.organ[i]];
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
