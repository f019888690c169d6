#include "flower/plant.h"

#include <cmath>
#include <string>
#include <utility>

#include "core/error.h"

namespace anthesis::flower {

int Animation::width(const AnimationChannel& c, const Plant& plant) const {
  switch (c.path) {
    case AnimationChannel::Path::Translation:
    case AnimationChannel::Path::Scale: return 3;
    case AnimationChannel::Path::Rotation: return 4;
    case AnimationChannel::Path::Weights: return static_cast<int>(plant.organs[c.organ].morph_targets.size());
  }
  return 0;
}

int Plant::add(Organ organ) {
  const int index = static_cast<int>(organs.size());
  if (organ.parent < -1 || organ.parent >= index)
    throw InputError("plant: organ " + std::to_string(index) + " has parent " + std::to_string(organ.parent) +
                     ", which is not an earlier organ");
  organs.push_back(std::move(organ));
  return index;
}

std::vector<int> Plant::kind_indices() const {
  std::vector<int> rank(organs.size());
  std::map<OrganKind, int> next;
  for (size_t i = 0; i < organs.size(); ++i) rank[i] = next[organs[i].kind]++;
  return rank;
}

std::string Plant::organ_name(int index) const {
  int rank = 0;
  for (int i = 0; i < index; ++i)
    if (organs[i].kind == organs[index].kind) ++rank;
  return std::string(organ_kind_name(organs[index].kind)) + "." + std::to_string(rank);
}

void Plant::scale_uniformly(double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw InputError("plant scale = " + std::to_string(factor) + " must be positive");
  for (Organ& o : organs) {
    if (o.parent >= 0) continue;
    o.local.translation *= factor;
    o.local.scale *= factor;
  }
  for (Animation& a : animations) {
    for (AnimationChannel& c : a.channels) {
      const bool linear = c.path == AnimationChannel::Path::Translation || c.path == AnimationChannel::Path::Scale;
      if (!linear || c.organ < 0 || organs[static_cast<size_t>(c.organ)].parent >= 0) continue;
      for (double& v : c.values) v *= factor;
    }
  }
}

void Plant::rotate(const core::Quat& q) {
  const core::Quat r = q.normalized();
  for (Organ& o : organs) {
    if (o.parent >= 0) continue;
    o.local.translation = r * o.local.translation;
    o.local.rotation = (r * o.local.rotation).normalized();
  }
  for (Animation& a : animations) {
    for (AnimationChannel& c : a.channels) {
      if (c.organ < 0 || organs[static_cast<size_t>(c.organ)].parent >= 0) continue;
      if (c.path == AnimationChannel::Path::Translation) {
        for (size_t k = 0; k + 2 < c.values.size(); k += 3) {
          const core::Vec3 t = r * core::Vec3(c.values[k], c.values[k + 1], c.values[k + 2]);
          for (int j = 0; j < 3; ++j) c.values[k + j] = t[j];
        }
      } else if (c.path == AnimationChannel::Path::Rotation) {
        for (size_t k = 0; k + 3 < c.values.size(); k += 4) {
          const core::Quat key(c.values[k + 3], c.values[k], c.values[k + 1], c.values[k + 2]);
          const core::Quat turned = (r * key).normalized();
          c.values[k] = turned.x(), c.values[k + 1] = turned.y(), c.values[k + 2] = turned.z(), c.values[k + 3] = turned.w();
        }
      }
    }
  }
}

std::vector<core::TriangleMesh> Plant::world_meshes() const {
  std::vector<core::TriangleMesh> out;
  out.reserve(organs.size());
  for (int i = 0; i < static_cast<int>(organs.size()); ++i) {
    out.push_back(organs[static_cast<size_t>(i)].mesh.empty() ? core::TriangleMesh{} : world_mesh(i));
  }
  return out;
}

int64_t Plant::triangle_count() const {
  int64_t n = 0;
  for (const Organ& o : organs) n += o.mesh.triangle_count();
  return n;
}

int Plant::count(OrganKind kind) const {
  int n = 0;
  for (const Organ& o : organs) n += o.kind == kind;
  return n;
}

core::Mat4 Plant::world_matrix(int index) const {
  core::Mat4 m = core::Mat4::Identity();
  for (int i = index; i >= 0; i = organs[i].parent) m = organs[i].local.matrix() * m;
  return m;
}

core::TriangleMesh Plant::world_mesh(int index) const {
  core::TriangleMesh m = organs[index].mesh;
  m.transform(world_matrix(index));
  return m;
}

core::TriangleMesh Plant::merged_mesh(bool with_colors) const {
  core::TriangleMesh all;
  for (int i = 0; i < static_cast<int>(organs.size()); ++i) {
    core::TriangleMesh m = world_mesh(i);
    if (with_colors) m.colors.assign(m.positions.size(), organs[i].material.base_color);
    all.append(m);
  }
  return all;
}

core::Bounds Plant::bounds() const {
  core::Bounds b;
  for (int i = 0; i < static_cast<int>(organs.size()); ++i) b.add(world_mesh(i).bounds());
  return b;
}

std::string likely_unit(const Plant& plant, double read_metres_per_unit) {
  const core::Bounds b = plant.bounds();
  if (b.empty() || !(read_metres_per_unit > 0.0)) return "";
  const double size = b.extent().maxCoeff();
  if ((size <= 5.0 && size >= 0.002) || !std::isfinite(size)) return "";
  // Of the units that make it 1 cm to 5 m, the one that makes it nearest a typical flower
  // model's 30 cm (in ratio): a 206 m lily is a 21 cm lily in mm rather than a 2 m one in cm.
  const double in_file = size / read_metres_per_unit;
  std::string best;
  double best_ratio = 0;
  for (const auto& [unit, metres] : {std::pair<const char*, double>{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}}) {
    if (std::abs(metres / read_metres_per_unit - 1.0) < 1e-9) continue;  // the unit it was read in
    const double in_unit = in_file * metres;
    if (in_unit < 0.01 || in_unit > 5.0) continue;
    const double ratio = std::abs(std::log(in_unit / 0.3));
    if (best.empty() || ratio < best_ratio) best = unit, best_ratio = ratio;
  }
  return best;
}

void Plant::check() const {
  for (size_t i = 0; i < organs.size(); ++i) {
    const Organ& o = organs[i];
    const std::string what = "organ " + std::to_string(i) + " (" + organ_name(static_cast<int>(i)) + ")";
    if (o.parent < -1 || o.parent >= static_cast<int>(i))
      throw InputError(what + ": parent " + std::to_string(o.parent) + " is not an earlier organ");
    if (!o.local.is_finite()) throw InputError(what + ": transform is not finite");
    if (o.local.scale.cwiseAbs().minCoeff() <= 0.0) throw InputError(what + ": transform has a zero scale");
    o.mesh.check(what.c_str());
    if (!o.material.base_color.allFinite()) throw InputError(what + ": base colour is not finite");
    for (const MorphTarget& t : o.morph_targets) {
      if (t.positions.size() != o.mesh.positions.size() || (!t.normals.empty() && t.normals.size() != o.mesh.positions.size()))
        throw InputError(what + ": morph target '" + t.name + "' does not have one offset a vertex");
    }
    if (!o.morph_weights.empty() && o.morph_weights.size() != o.morph_targets.size())
      throw InputError(what + ": " + std::to_string(o.morph_weights.size()) + " morph weights for " +
                       std::to_string(o.morph_targets.size()) + " targets");
  }
  for (const Animation& a : animations) {
    for (size_t i = 0; i < a.times.size(); ++i)
      if (!std::isfinite(a.times[i]) || (i > 0 && !(a.times[i] > a.times[i - 1])))
        throw InputError("animation '" + a.name + "': key times must increase");
    for (const AnimationChannel& c : a.channels) {
      if (c.organ < 0 || c.organ >= static_cast<int>(organs.size()))
        throw InputError("animation '" + a.name + "': a channel targets organ " + std::to_string(c.organ) + ", which does not exist");
      const int w = a.width(c, *this);
      if (w == 0 || c.values.size() != a.times.size() * w)
        throw InputError("animation '" + a.name + "': channel of " + organ_name(c.organ) + " has " + std::to_string(c.values.size()) +
                         " values for " + std::to_string(a.times.size()) + " keys");
    }
  }
  for (const FlowerUnit& f : inflorescence.flowers)
    if (f.root < 0 || f.root >= static_cast<int>(organs.size()))
      throw InputError("plant: flower '" + f.name + "' has root organ " + std::to_string(f.root) + ", which does not exist");
}

}  // namespace anthesis::flower
