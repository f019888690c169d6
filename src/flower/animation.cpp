#include "flower/animation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace anthesis::flower {

namespace {
/// Mesh positions (and normals) plus the weighted morph deltas; the targets dropped.
void bake_morphs(Organ& o, const std::vector<double>& weights) {
  for (size_t k = 0; k < o.morph_targets.size() && k < weights.size(); ++k) {
    const MorphTarget& m = o.morph_targets[k];
    const double w = weights[k];
    if (w == 0.0) continue;
    for (size_t v = 0; v < o.mesh.positions.size() && v < m.positions.size(); ++v) o.mesh.positions[v] += w * m.positions[v];
    for (size_t v = 0; v < o.mesh.normals.size() && v < m.normals.size(); ++v) o.mesh.normals[v] += w * m.normals[v];
  }
  for (core::Vec3& n : o.mesh.normals)
    if (n.norm() > 0.0) n.normalize();
  o.morph_targets.clear();
  o.morph_weights.clear();
}
}  // namespace

Plant posed_at(const Plant& plant, double seconds, int index) {
  if (!std::isfinite(seconds)) throw InputError("time = " + std::to_string(seconds) + " is not a finite number of seconds");
  Plant out = plant;
  out.animations.clear();
  std::vector<std::vector<double>> weights(out.organs.size());
  for (size_t i = 0; i < out.organs.size(); ++i) weights[i] = out.organs[i].morph_weights;
  if (!plant.animations.empty()) {
    if (index < 0 || index >= static_cast<int>(plant.animations.size()))
      throw InputError("animation " + std::to_string(index) + " of " + std::to_string(plant.animations.size()));
    const Animation& a = plant.animations[static_cast<size_t>(index)];
    if (!a.times.empty()) {
      const double t = std::clamp(seconds, a.times.front(), a.times.back());
      const size_t hi = std::min<size_t>(a.times.size() - 1, static_cast<size_t>(std::upper_bound(a.times.begin(), a.times.end(), t) - a.times.begin()));
      const size_t lo = hi == 0 ? 0 : hi - 1;
      const double span = a.times[hi] - a.times[lo];
      const double f = span > 0.0 ? std::clamp((t - a.times[lo]) / span, 0.0, 1.0) : 0.0;
      for (const AnimationChannel& c : a.channels) {
        if (c.organ < 0 || c.organ >= static_cast<int>(out.organs.size())) continue;
        Organ& o = out.organs[static_cast<size_t>(c.organ)];
        const size_t w = static_cast<size_t>(a.width(c, plant));
        if (w == 0 || c.values.size() < w * a.times.size()) continue;
        auto key = [&](size_t k, size_t j) { return c.values[k * w + j]; };
        switch (c.path) {
          case AnimationChannel::Path::Translation:
          case AnimationChannel::Path::Scale: {
            core::Vec3 v;
            for (int j = 0; j < 3; ++j) v[j] = (1.0 - f) * key(lo, j) + f * key(hi, j);
            (c.path == AnimationChannel::Path::Translation ? o.local.translation : o.local.scale) = v;
            break;
          }
          case AnimationChannel::Path::Rotation: {
            const core::Quat q0(key(lo, 3), key(lo, 0), key(lo, 1), key(lo, 2)), q1(key(hi, 3), key(hi, 0), key(hi, 1), key(hi, 2));
            o.local.rotation = q0.normalized().slerp(f, q1.normalized()).normalized();
            break;
          }
          case AnimationChannel::Path::Weights: {
            std::vector<double>& ws = weights[static_cast<size_t>(c.organ)];
            ws.assign(w, 0.0);
            for (size_t j = 0; j < w; ++j) ws[j] = (1.0 - f) * key(lo, j) + f * key(hi, j);
            break;
          }
        }
      }
    }
  }
  for (size_t i = 0; i < out.organs.size(); ++i) bake_morphs(out.organs[i], weights[i]);
  return out;
}

}  // namespace anthesis::flower
