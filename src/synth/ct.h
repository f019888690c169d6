#pragma once
/// A simulated X-ray CT scan of a flower, with its ground truth: the CT volume, a label volume
/// (organ id a voxel), each organ's true volume, and the session a careful user of the CT method
/// (paper 000) would give: shaft control points, petal beam curves on planar and ellipsoidal
/// cross sections, head seeds. Lengths in mm, as CT gives them; the plant is in metres.
#include <cstdint>
#include <string>
#include <vector>

#include "core/options.h"
#include "core/progress.h"
#include "flower/plant.h"
#include "flower/session.h"
#include "volume/volume.h"

namespace anthesis::synth {

/// Ranges are in ct_option_table().
struct CtOptions {
  double voxel = 0.2;           ///< voxel pitch, mm (paper 000 Table 1: 0.14-0.27 mm)
  bool head_only = true;        ///< scan the flower head (organs other than stems and leaves), as the paper's samples
  double margin = 1.5;          ///< air around the scanned organs, mm
  int max_dim = 640;            ///< refuse grids larger than this along any axis
  // Attenuation in [0, 1] of full scale (Sec. 3 of paper 000: petals brighter at their centre than at
  // their surface; stems and receptacles denser).
  double petal_center = 0.55;   ///< attenuation at a sheet's mid-surface
  double petal_surface = 0.30;  ///< attenuation at a sheet's faces
  double stem = 0.85;
  double receptacle = 0.80;
  double pistil = 0.70;
  double stamen = 0.65;
  double other = 0.60;
  double petal_thickness = 0.45;  ///< mm, petals, sepals, bracts (sheets carry no thickness of their own)
  double leaf_thickness = 0.35;   ///< mm
  double psf_sigma = 0.5;       ///< point-spread blur, voxels (a Gaussian; 0 for none)
  double noise = 0.015;         ///< Gaussian noise, fraction of full scale
  double air = 0.05;            ///< the background's level, fraction of full scale
  int full_scale = 4095;        ///< output value of attenuation 1 (a 12-bit detector)
  bool contact = false;         ///< press neighbouring petals into contact (the paper's hard case)
  double contact_reach = 1.5;   ///< petals closer than this (mm, mid-surface to mid-surface) are pressed together
  int beam_curves = 3;          ///< beam curves a petal in the session, 3-5 as the paper's users gave
  /// Clicked points a beam curve. Paper 000's Table 1: 1169 control points and 436 beams for 94
  /// petals, 12.4 and 4.6 a petal, so about 2.7 points a beam; 3 beams of 3 and a tip point are 10.
  int beam_points = 3;
  uint64_t seed = 1;            ///< noise
  core::ProgressFn progress = {};  ///< told the fraction done; returning false cancels (core::Cancelled)
};

/// Every number and flag of CtOptions with its range, unit and help.
const core::OptionTable<CtOptions>& ct_option_table();

/// One organ's ground truth in the label volume.
struct OrganTruth {
  int label = 0;             ///< voxel value in the label volume (organ index + 1)
  std::string name;          ///< e.g. "petal_3"
  flower::OrganKind kind = flower::OrganKind::Other;
  double volume_mm3 = 0;     ///< true volume: the mesh's, or for a sheet its slab's (area x thickness + rim)
  int64_t voxels = 0;        ///< voxels labelled with it
  int64_t filled = 0;        ///< voxels it fills at least half of, shared ones included
  double thickness_mm = 0;   ///< sheets: the thickness given them; shafts 0
};

struct CtScan {
  volume::Volume<uint16_t> ct;      ///< the scan: blurred, noisy, partial-volume antialiased
  /// Organ label a voxel (0 air) where an organ fills at least half the voxel; of two organs that
  /// fill it alike, the one earlier in the plant (the receptacle keeps the bases sunk into it).
  volume::Volume<uint16_t> labels;
  std::vector<OrganTruth> organs;
  flower::Plant truth;              ///< the plant that was scanned (pressed into contact when asked)
  /// The user input of paper 000's method, in mm; its `volume` is left for the writer to name.
  flower::CtSession session;
  int pressed_vertices = 0;         ///< petal vertices moved by the contact option
};

/// Scans a plant. Throws InputError naming the option for out-of-range options, an empty plant
/// or a grid over max_dim. The volumes and the session are in the CT frame (ct_point).
CtScan simulate_ct(const flower::Plant& plant, const CtOptions& opt = {});

/// The CT frame is flower::ct_point's (flower/session.h): LPS millimetres, the plant up along
/// superior.
using flower::ct_point;
using flower::ct_vector;

/// Presses neighbouring petals, sepals and bracts into contact: a vertex whose nearest vertex on
/// another such organ (among its 24 nearest) is closer than `reach` (mm) moves half the gap
/// beyond 0.9 `thickness` towards it; as both sides move, the mid-surfaces end about 0.9
/// thickness apart, faces touching and pressed a little into each other. Meshes finer than the
/// gap press evenly; coarse ones less exactly. Returns the number of vertices moved. Works in the plant's units scaled by
/// `mm_per_unit`.
int press_into_contact(flower::Plant& plant, double reach_mm, double thickness_mm, double mm_per_unit = 1000.0);

}  // namespace anthesis::synth
