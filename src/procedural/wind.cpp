#include "procedural/wind.h"

#include <cmath>

#include "core/error.h"
#include "core/random.h"

namespace anthesis::procedural {

using core::Quat;
using core::Vec3;

const core::OptionTable<WindOptions>& wind_option_table() {
  using O = WindOptions;
  static const core::OptionTable<O> table = {
      {"sway", &O::sway, 0, 45, "degrees", "How far the flower leans about its base at most"},
      {"frequency", &O::frequency, 0.01, 20, "Hz", "Sway cycles a second"},
      {"flutter", &O::flutter, 0, 45, "degrees", "How far petals, sepals and leaves turn about their width at most"},
      {"flutter_ratio", &O::flutter_ratio, 1, 32, "", "Flutter cycles a sway cycle"},
      {"cycles", &O::cycles, 1, 100, "", "Sway cycles in the loop"},
      {"fps", &O::fps, 1, 240, "", "Keyframes a second"},
      {"seed", &O::seed, 0, 0, "", "Seed of the flutter's phases"},
  };
  return table;
}

namespace {

void push(std::vector<double>& values, const Quat& q) {
  const Quat n = q.normalized();
  values.insert(values.end(), {n.x(), n.y(), n.z(), n.w()});
}

}  // namespace

void add_wind(flower::Plant& plant, const WindOptions& opt) {
  core::check_options(opt, wind_option_table(), "wind: ");
  if (plant.organs.empty()) throw InputError("wind: plant '" + plant.name + "' has no organs to move");
  const double loop = opt.cycles / opt.frequency;
  const int keys = std::max(2, static_cast<int>(std::lround(loop * opt.fps))) + 1;
  flower::Animation a;
  a.name = "wind";
  for (int k = 0; k < keys; ++k) a.times.push_back(loop * k / (keys - 1));
  const double w = 2.0 * core::kPi * opt.frequency;
  const double sway = core::deg_to_rad(opt.sway), flutter = core::deg_to_rad(opt.flutter);
  core::Random rng(opt.seed, 0x77696e64);
  // The whole flower leans on an ellipse about its base (a gust's main direction and a lesser
  // one across it), its direction drawn from the seed.
  const double heading = rng.uniform(0.0, 2.0 * core::kPi);
  const Vec3 along(std::cos(heading), 0.0, std::sin(heading)), across(-std::sin(heading), 0.0, std::cos(heading));
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const flower::Organ& o = plant.organs[static_cast<size_t>(i)];
    const Quat rest = o.local.rotation.normalized();
    const auto kind = o.kind;
    const bool root = o.parent < 0;
    const bool sheet = kind == flower::OrganKind::Petal || kind == flower::OrganKind::Sepal || kind == flower::OrganKind::Leaf;
    if (!root && !(sheet && opt.flutter > 0.0)) continue;
    if (root && opt.sway <= 0.0) continue;
    const double phase = rng.uniform(0.0, 2.0 * core::kPi);
    flower::AnimationChannel c;
    c.organ = i;
    c.path = flower::AnimationChannel::Path::Rotation;
    for (double t : a.times) {
      Quat q;
      if (root) {  // in the parent's (the plant's) frame, about the organ's origin
        const Quat lean = Quat(Eigen::AngleAxisd(sway * std::sin(w * t), across)) *
                          Quat(Eigen::AngleAxisd(0.4 * sway * std::sin(w * t + 0.5 * core::kPi), along));
        q = lean * rest;
      } else {     // about the sheet's own x axis
        q = rest * Quat(Eigen::AngleAxisd(flutter * std::sin(opt.flutter_ratio * w * t + phase), Vec3::UnitX()));
      }
      push(c.values, q);
    }
    a.channels.push_back(std::move(c));
  }
  plant.animations.push_back(std::move(a));
  plant.check();
}

}  // namespace anthesis::procedural
