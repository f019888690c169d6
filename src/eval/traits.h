#pragma once
/// Organ traits a phenotyping lab tabulates: per organ its length, width and depth along its
/// principal axes, its surface area and how it is inclined, and per kind the count.
#include <string>
#include <vector>

#include "flower/plant.h"

namespace anthesis::eval {

struct OrganTraits {
  std::string name;  ///< "petal.3"
  flower::OrganKind kind = flower::OrganKind::Other;
  /// Extents along the organ's principal axes, longest first: length, width, depth (a sheet's
  /// curvature and thickness).
  double length_mm = 0.0;
  double width_mm = 0.0;
  double depth_mm = 0.0;
  double area_mm2 = 0.0;   ///< of its mesh (one side of a sheet)
  /// Angle of the line from where it attaches (its frame's origin) to its centroid, from the
  /// plant's up axis (+Y): 0 points up, 90 level, 180 down; and its bearing about +Y from +X.
  double inclination_deg = 0.0;
  double azimuth_deg = 0.0;
};

/// Every organ with triangles, in the plant's order.
std::vector<OrganTraits> organ_traits(const flower::Plant& plant);
/// One CSV row an organ under a header line (units in the column names).
std::string traits_csv(const std::vector<OrganTraits>& traits);
/// {"organs": [...], "counts": {"petal": 6, ...}}.
std::string traits_json(const std::vector<OrganTraits>& traits);

}  // namespace anthesis::eval
