// Pressing petals into contact: in a real flower the petals of a bud or a double flower touch,
// and a CT scan then shows no air between them (paper 000 Sec. 1 and Fig. 15: the hard case).
#include <vector>

#include "core/error.h"
#include "core/point_cloud.h"
#include "synth/ct.h"

namespace anthesis::synth {
namespace {

using core::Vec3;

bool pressable(flower::OrganKind k) {
  return k == flower::OrganKind::Petal || k == flower::OrganKind::Sepal || k == flower::OrganKind::Bract;
}

}  // namespace

int press_into_contact(flower::Plant& plant, double reach_mm, double thickness_mm, double mm_per_unit) {
  if (!(reach_mm >= 0) || !(thickness_mm > 0) || !(mm_per_unit > 0)) {
    throw InputError("contact: reach must be >= 0 and thickness and scale positive");
  }
  // Every pressable vertex in mm, with its organ.
  std::vector<Vec3> pts;
  std::vector<int> organ_of;
  std::vector<int> vertex_of;
  std::vector<core::Mat4> world(plant.organs.size(), core::Mat4::Identity());
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    if (!pressable(plant.organs[static_cast<size_t>(i)].kind)) continue;
    world[static_cast<size_t>(i)] = plant.world_matrix(i);
    const auto& m = plant.organs[static_cast<size_t>(i)].mesh;
    for (int v = 0; v < m.vertex_count(); ++v) {
      pts.push_back((world[static_cast<size_t>(i)] * m.positions[static_cast<size_t>(v)].homogeneous()).head<3>() * mm_per_unit);
      organ_of.push_back(i);
      vertex_of.push_back(v);
    }
  }
  if (pts.empty() || reach_mm == 0) return 0;
  const core::KdTree tree(pts);

  // Each vertex moves half the gap beyond the thickness towards its nearest neighbour on another
  // organ, so both sheets meet in the middle; the move fades out between reach and 1.5 reach so
  // the pressed region has no step at its rim.
  constexpr int kNeighbours = 24;
  std::vector<Vec3> moved = pts;
  int count = 0;
  for (size_t n = 0; n < pts.size(); ++n) {
    for (const core::Neighbor& h : tree.knn(pts[n], kNeighbours)) {
      if (organ_of[static_cast<size_t>(h.index)] == organ_of[n]) continue;
      const double d = h.distance;
      const double w = core::smoothstep(1.5 * reach_mm, reach_mm, d);
      // Pressed tissue gives a little: the faces end up a tenth of the thickness into each other,
      // so no voxel centre between them escapes both slabs.
      const double target = 0.9 * thickness_mm;
      if (w > 0 && d > target) {
        moved[n] += (pts[static_cast<size_t>(h.index)] - pts[n]) / d * (0.5 * (d - target) * w);
        ++count;
      }
      break;
    }
  }
  // Back into each organ's frame.
  std::vector<core::Mat4> inverse(world.size(), core::Mat4::Identity());
  for (size_t i = 0; i < world.size(); ++i) {
    if (pressable(plant.organs[i].kind)) inverse[i] = world[i].inverse();
  }
  for (size_t n = 0; n < pts.size(); ++n) {
    const auto i = static_cast<size_t>(organ_of[n]);
    plant.organs[i].mesh.positions[static_cast<size_t>(vertex_of[n])] = (inverse[i] * (moved[n] / mm_per_unit).homogeneous()).head<3>();
  }
  for (auto& o : plant.organs) {
    if (pressable(o.kind) && o.mesh.has_normals()) o.mesh.compute_normals();
  }
  return count;
}

}  // namespace anthesis::synth
