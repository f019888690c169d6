// The bloom (paper 004, Section 3.3): a petal's pose in a bloom state x (Eq. 2-4), the schedule
// of x over the frames (Eq. 5), and the blooming animation of generate_bloom.
#include <cmath>
#include <string>
#include <utility>

#include "core/error.h"
#include "procedural/assembly.h"
#include "procedural/builder.h"

namespace anthesis::procedural {

using core::Quat;
using flower::Organ;
using flower::OrganKind;

namespace detail {

Quat ring_rotation(const PetalPlacement& pl, double x) {
  // Eq. 3-4: slerp of the unit direction d from the closed to the open angle; the rotation
  // that turns +X onto d_t about the petal's azimuthal axis. Both directions lie in the
  // petal's axial plane, so the slerp is the linear blend of the two angles; written so, it
  // also keeps turning through "up" when the two are more than 180 degrees apart (a bud
  // whose chords point inward below the horizontal), where a quaternion slerp would take
  // the shorter way down through the receptacle.
  return ring_orientation(pl.azimuth, (1.0 - x) * pl.close + x * pl.open).normalized();
}

void pose_petals(const PetalSet& set, double x, flower::Plant& plant) {
  for (const PetalPlacement& pl : set.petals) {
    Organ& o = plant.organs[pl.organ];
    const PetalLayer& L = set.layers[pl.layer];
    o.mesh = L.open;
    for (size_t i = 0; i < o.mesh.positions.size(); ++i) o.mesh.positions[i] = (1.0 - x) * L.closed.positions[i] + x * L.open.positions[i];
    o.mesh.compute_normals();
    o.skeleton = x >= 0.5 ? L.open_vein : L.closed_vein;
    o.local.rotation = ring_rotation(pl, x);
  }
}

}  // namespace detail

namespace {

using detail::PetalLayer;
using detail::PetalPlacement;

/// A petal's channels: its mesh morphs from the closed shape to the open one, weighted by x_t
/// (Eq. 2), as its node turns (Eq. 3-4).
void animate_petal(const PetalPlacement& pl, const PetalLayer& L, const std::vector<double>& xs, flower::Plant& plant,
                   flower::Animation& anim) {
  flower::Organ& o = plant.organs[pl.organ];
  core::TriangleMesh open = L.open;
  flower::MorphTarget t;
  t.name = "open";
  for (size_t i = 0; i < open.positions.size(); ++i) t.positions.push_back(open.positions[i] - L.closed.positions[i]);
  for (size_t i = 0; i < open.normals.size(); ++i) t.normals.push_back(open.normals[i] - o.mesh.normals[i]);
  o.morph_targets = {t};
  o.morph_weights = {0.0};
  flower::AnimationChannel rot{pl.organ, flower::AnimationChannel::Path::Rotation, {}};
  flower::AnimationChannel w{pl.organ, flower::AnimationChannel::Path::Weights, {}};
  for (double x : xs) {
    const Quat q = detail::ring_rotation(pl, x);
    rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
    w.values.push_back(x);
  }
  anim.channels.push_back(std::move(rot));
  anim.channels.push_back(std::move(w));
}

}  // namespace

std::vector<double> bloom_schedule(int frames, double speed_curve) {
  if (frames < 2) throw InputError("bloom: frames = " + std::to_string(frames) + " is below 2");
  // Speeds sampled on the curve: constant blended with a bell, so c = 1 starts and ends slowly.
  std::vector<double> v(frames, 0.0), x(frames, 0.0);
  for (int j = 1; j < frames; ++j) {
    const double t = (j - 0.5) / (frames - 1);
    v[j] = (1.0 - speed_curve) + speed_curve * 2.0 * std::sin(core::kPi * t) * std::sin(core::kPi * t);
  }
  double total = 0.0;
  for (int j = 1; j < frames; ++j) total += v[j];
  double acc = 0.0;
  for (int j = 1; j < frames; ++j) {
    acc += v[j];
    x[j] = acc / total;  // Eq. 5
  }
  x.back() = 1.0;
  return x;
}

flower::Plant generate_bloom(const ParamSet& params, uint64_t seed, const BloomOptions& opt) {
  const int frames = opt.frames > 0 ? opt.frames : params.integer("animation.frame_num");
  const int fps = opt.fps > 0 ? opt.fps : params.integer("animation.fps");
  if (frames < 2 || frames > 10000) throw InputError("bloom: frames = " + std::to_string(frames) + " is outside [2, 10000]");
  if (fps < 1 || fps > 1000) throw InputError("bloom: fps = " + std::to_string(fps) + " is outside [1, 1000]");
  detail::BuiltFlower b = detail::build_flower(params, seed, 0.0);
  const std::vector<double> xs = bloom_schedule(frames, params.num("animation.speed_curve"));
  flower::Animation anim;
  anim.name = "bloom";
  for (int f = 0; f < frames; ++f) anim.times.push_back(static_cast<double>(f) / fps);
  for (const PetalPlacement& pl : b.petals.petals) animate_petal(pl, b.petals.layers[pl.layer], xs, b.plant, anim);
  for (const PetalPlacement& pl : b.sepals) {
    flower::AnimationChannel rot{pl.organ, flower::AnimationChannel::Path::Rotation, {}};
    for (double x : xs) {
      const Quat q = detail::ring_rotation(pl, x);
      rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
    }
    anim.channels.push_back(std::move(rot));
  }
  // Filaments lengthen as the flower opens: each stamen grows from stamen_growth of its size,
  // in step with the petals (a scale channel about its base).
  const double growth = params.num("animation.stamen_growth");
  for (int i = 0; i < static_cast<int>(b.plant.organs.size()); ++i) {
    const flower::Organ& o = b.plant.organs[static_cast<size_t>(i)];
    if (o.kind != OrganKind::Stamen) continue;
    flower::AnimationChannel sc{i, flower::AnimationChannel::Path::Scale, {}};
    for (double x : xs) {
      const core::Vec3 s = o.local.scale * (growth + (1.0 - growth) * x);
      sc.values.insert(sc.values.end(), {s.x(), s.y(), s.z()});
    }
    anim.channels.push_back(std::move(sc));
  }
  b.plant.animations.push_back(std::move(anim));
  b.plant.name = "bloom";
  b.plant.check();
  return std::move(b.plant);
}

}  // namespace anthesis::procedural
