#include "procedural/petal_texture.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace anthesis::procedural {

using core::Vec3;

core::Image petal_texture(const PetalTextureParams& p, core::Random& rng) {
  const int n = p.size;
  core::Image img(n, n);
  std::vector<double> streak_u(p.streaks), streak_w(p.streaks);
  for (int i = 0; i < p.streaks; ++i) {
    streak_u[i] = (i + 0.5) / p.streaks + rng.jitter(0.3 / p.streaks);
    streak_w[i] = rng.uniform(0.004, 0.012);
  }
  auto smooth = [](double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
  };
  for (int y = 0; y < n; ++y) {
    const double v = (y + 0.5) / n;  // 0 tip .. 1 base
    const double along = 1.0 - v;    // 0 base .. 1 tip
    for (int x = 0; x < n; ++x) {
      const double u = (x + 0.5) / n;
      const double b = 1.0 - smooth(0.3 * p.base_extent, p.base_extent, along);
      const double t = smooth(0.6, 1.0, along);
      Vec3 c = (1.0 - t) * p.main_color + t * p.tip_color;
      c = (1.0 - b) * c + b * p.base_color;
      // Central vein, widest near the base.
      const double vw = 0.012 + 0.01 * (1.0 - along);
      const double vein = std::exp(-std::pow((u - 0.5) / vw, 2)) * (1.0 - 0.6 * along);
      c *= 1.0 - p.vein_strength * vein;
      // Streaks converge toward the base, fading toward the tip.
      double s = 0.0;
      for (int i = 0; i < p.streaks; ++i) {
        const double su = 0.5 + (streak_u[i] - 0.5) * (0.35 + 0.65 * along);
        s += std::exp(-std::pow((u - su) / streak_w[i], 2));
      }
      c *= 1.0 - p.streak_strength * std::min(1.0, s) * (1.0 - 0.7 * along);
      img.set(x, y, core::Vec4(c.x(), c.y(), c.z(), 1.0));
    }
  }
  return img;
}

}  // namespace anthesis::procedural
