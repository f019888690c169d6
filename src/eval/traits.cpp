#include "eval/traits.h"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/point_cloud.h"

namespace anthesis::eval {

std::vector<OrganTraits> organ_traits(const flower::Plant& plant) {
  std::vector<OrganTraits> out;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const flower::Organ& organ = plant.organs[static_cast<size_t>(i)];
    if (organ.mesh.triangles.empty()) continue;
    const core::TriangleMesh m = plant.world_mesh(i);
    OrganTraits t;
    t.name = plant.organ_name(i);
    t.kind = organ.kind;
    const core::PrincipalAxes pa = core::principal_axes(m.positions);
    core::Vec3 lo = core::Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const core::Vec3& p : m.positions) {
      const core::Vec3 q = pa.axes.transpose() * (p - pa.centroid);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    std::array<double, 3> e = {(hi - lo)[0] * 1000.0, (hi - lo)[1] * 1000.0, (hi - lo)[2] * 1000.0};
    std::sort(e.begin(), e.end(), std::greater<>());  // the axes by variance; the extents longest first
    t.length_mm = e[0], t.width_mm = e[1], t.depth_mm = e[2];
    t.area_mm2 = m.area() * 1e6;
    const core::Vec3 base = (plant.world_matrix(i) * core::Vec4(0, 0, 0, 1)).head<3>();
    const core::Vec3 d = pa.centroid - base;
    if (d.norm() > 0.0) {
      const core::Vec3 u = d.normalized();
      t.inclination_deg = std::acos(std::clamp(u.y(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      t.azimuth_deg = std::atan2(-u.z(), u.x()) * 180.0 / std::numbers::pi;
      if (t.azimuth_deg < 0.0) t.azimuth_deg += 360.0;
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::string traits_csv(const std::vector<OrganTraits>& traits) {
  std::string s = "organ,kind,length_mm,width_mm,depth_mm,area_mm2,inclination_deg,azimuth_deg\n";
  char line[256];
  for (const OrganTraits& t : traits) {
    std::snprintf(line, sizeof line, "%s,%s,%.3f,%.3f,%.3f,%.2f,%.1f,%.1f\n", t.name.c_str(),
                  std::string(flower::organ_kind_name(t.kind)).c_str(), t.length_mm, t.width_mm, t.depth_mm, t.area_mm2,
                  t.inclination_deg, t.azimuth_deg);
    s += line;
  }
  return s;
}

std::string traits_json(const std::vector<OrganTraits>& traits) {
  nlohmann::ordered_json organs = nlohmann::ordered_json::array();
  std::map<std::string, int> counts;
  for (const OrganTraits& t : traits) {
    const std::string kind(flower::organ_kind_name(t.kind));
    ++counts[kind];
    organs.push_back({{"organ", t.name}, {"kind", kind}, {"length_mm", t.length_mm}, {"width_mm", t.width_mm},
                      {"depth_mm", t.depth_mm}, {"area_mm2", t.area_mm2}, {"inclination_deg", t.inclination_deg},
                      {"azimuth_deg", t.azimuth_deg}});
  }
  nlohmann::ordered_json j = {{"organs", organs}, {"counts", counts}};
  return j.dump(2) + "\n";
}

}  // namespace anthesis::eval
