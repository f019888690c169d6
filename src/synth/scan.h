#pragma once
/// Simulated 3D scans of a plant cut into parts, as paper 003 (Sec. 4.1 and 6) acquires them: a
/// whole-plant reference scan from several views with self-occlusion and noise; parts cut from
/// the outside in; each part bent as its changed support would bend it and scanned from one side
/// only; a casual initial placement of each part near its place. Lengths in mm.
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/options.h"
#include "core/progress.h"
#include "flower/plant.h"
#include "flower/session.h"

namespace anthesis::synth {

/// Ranges are in scan_option_table().
struct ScanOptions {
  double spacing = 1.0;         ///< sample spacing on the surface, mm (paper 003's scanner: about 1 mm)
  double noise = 0.1;           ///< Gaussian range noise along each ray, mm
  int views = 8;                ///< reference views on a ring about the plant, plus one from above
  double elevation = 30;        ///< degrees of the ring above the horizon
  double grazing = 0.15;        ///< hits whose surface turns further from the ray than this cosine are lost
  double baseline = 0.3;        ///< projector-to-camera offset, fraction of the scanner's distance; points
                                ///< the projector cannot light are lost (structured light)
  double bend = 0.15;           ///< droop of a cut part's tip, fraction of its length (a smooth, gravity-like bend)
  double max_angle = 15;        ///< initial placement: rotation bound, degrees
  double max_offset = 8;        ///< initial placement: offset bound of the part's centre, mm
  /// Refuse a scan that would cast more rays than this (reference views and parts together),
  /// counted before any is cast: about 60 bytes a hit, so the default bounds the scan near 2 GiB.
  int max_rays = 32'000'000;
  uint64_t seed = 1;
  core::ProgressFn progress = {};  ///< told the fraction done; returning false cancels (core::Cancelled)
};

/// Every number of ScanOptions with its range, unit and help.
const core::OptionTable<ScanOptions>& scan_option_table();

/// One cut part.
struct PartScan {
  int organ = -1;               ///< index into Plant::organs
  std::string name;
  int cut_order = 0;            ///< 0 was cut first (outermost)
  core::TriangleMesh in_place;  ///< the part where it grew, plant frame, mm
  core::TriangleMesh deformed;  ///< the cut part as scanned, bent, in its table frame, mm
  core::TriangleMesh points;    ///< the one-sided scan of `deformed`: positions and normals, table frame
  core::Mat4 pose = core::Mat4::Identity();     ///< table frame -> plant frame where it grew
  core::Mat4 initial = core::Mat4::Identity();  ///< the casual placement: pose perturbed
  double angle_deg = 0;         ///< the placement's rotation from `pose`
  double offset_mm = 0;         ///< the placement's move of the part's centre
  double length_mm = 0;         ///< the part's extent along its main axis
};

struct PlantScan {
  core::TriangleMesh reference;        ///< the whole-plant scan: positions and normals, plant frame, mm
  std::vector<int> reference_organ;    ///< organ each reference point lies on
  std::vector<PartScan> parts;         ///< in plant order; cut_order says when each was cut
  /// The truth as JSON: options, cut order, poses, placements, files.
  std::string truth_json(const std::string& part_prefix = "part_") const;
  /// What a careful user gives paper 003's method: the reference scan, the parts' scans in cut
  /// order (outermost first) and each part's casual placement (`initial`), in mm; files named
  /// as truth_json names them.
  flower::ScanSession session(const std::string& part_prefix = "part_") const;
};

/// Scans a plant. Every organ but stems and receptacles is a part. Throws InputError for bad
/// options, a plant without triangles, or a scan over max_rays (naming the count, the plant's
/// size and the options to change).
PlantScan simulate_scan(const flower::Plant& plant, const ScanOptions& opt = {});

}  // namespace anthesis::synth
