#pragma once
/// Organ-by-organ evaluation of a reconstruction against its ground truth, as paper 003 reports
/// it: organs matched between the two plants, Chamfer and Hausdorff distances per organ and for
/// the whole in the unit-cube convention (the truth scaled so its longest side is 1), and each
/// organ's topology against what its kind should be (a petal one disk-like sheet, a shaft tubes).
#include <string>
#include <vector>

#include "eval/distance.h"
#include "core/topology.h"
#include "flower/plant.h"

namespace anthesis::eval {

/// A pair of organs of one kind, one from each plant.
struct OrganMatch {
  int truth = -1;
  int other = -1;
  std::string truth_name;
  std::string other_name;
  flower::OrganKind kind = flower::OrganKind::Other;
  bool same_name = false;        ///< both are called the same (kind and rank)
  double centre_distance = 0;    ///< between the organs' area centroids, plant units
};

/// Matches organs kind by kind by the assignment of least total distance between their area
/// centroids (Hungarian method). Organs left over on either side are unmatched.
std::vector<OrganMatch> match_organs(const flower::Plant& truth, const flower::Plant& other);

/// What a kind's topology should be, and whether a mesh has it.
struct TopologyCheck {
  int components = 0;
  int boundary_loops = 0;
  int euler_characteristic = 0;
  bool genus_zero = false;       ///< every component a sphere, disk or tube (chi = 2 - loops)
  std::string expected;          ///< "one disk-like sheet", "tubes", ...
  bool ok = false;
};
TopologyCheck check_organ_topology(const core::TriangleMesh& mesh, flower::OrganKind kind);

struct OrganScore {
  OrganMatch match;
  DistanceReport distance;       ///< plant units
  double chamfer_unit = 0;       ///< divided by the truth plant's longest side
  double hausdorff_unit = 0;
  TopologyCheck topology;        ///< of the reconstructed organ
};

struct OrganEvaluation {
  double extent = 0;             ///< the truth plant's longest bounding-box side, plant units
  DistanceReport whole;          ///< all organs together
  std::vector<OrganScore> organs;
  std::vector<std::string> missing;  ///< truth organs with no match
  std::vector<std::string> extra;    ///< reconstructed organs with no match
  std::string to_json() const;
  std::string to_markdown(const std::string& title = "Evaluation") const;
};

struct OrganEvalOptions {
  int samples = 20000;           ///< points a mesh for each organ's distances
  int whole_samples = 100000;    ///< points a mesh for the whole plant
  uint64_t seed = 1;
};

/// Throws InputError when either plant has no triangles.
OrganEvaluation evaluate_organs(const flower::Plant& truth, const flower::Plant& other, const OrganEvalOptions& opt = {});

}  // namespace anthesis::eval
