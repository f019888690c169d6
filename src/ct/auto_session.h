#pragma once
/// The CT auto mode (paper 000's future work, Sec. 7): the session a careful user would click,
/// found from the volume alone, with a confidence per organ so a user knows what to check.
/// - Foreground: a threshold from the histogram (the air's noise peak plus 5 standard deviations,
///   at most Otsu's) AND Sauvola's binarisation.
/// - Stem: where V_f meets the volume's border, the border component reaching deepest into
///   V_f (largest d^b); its axis through the centroids of the geodesic distance's level sets
///   from there (ct/level_sets.h), following at each branching the compact component nearest the last.
/// - Receptacle: the stem's part above the first jump in cross-section area; its top where the
///   last long branch leaves the trunk (above it the trunk is the pistil), b1 the trunk's
///   direction there.
/// - Shafts: long branches whose cross sections stay compact discs; the head where the
///   section grows past twice the filament's; the branch nearest b1's direction is the pistil.
/// - Sheets: ct/sheet_tracing.h, planar or spherical sections as the flower rises or spreads.
/// Every kind is reported as found; sepals are not told from petals (CT shows no colour: every
/// sheet is a petal, which the user may relabel in the studio).
#include <string>
#include <vector>

#include "ct/preprocess.h"
#include "ct/sheet_tracing.h"
#include "flower/session.h"

namespace anthesis::ct {

struct AutoOptions {
  /// The foreground threshold the auto mode preprocesses with (PreprocessOptions): the air's
  /// noise peak plus this many standard deviations, AND Sauvola.
  double background_sigmas = 5.0;
  double min_branch_mm = 3.0;     ///< a branch off the trunk shorter than this is a lobe or noise, not an organ
  double compact_ratio = 1.8;     ///< a cross section is a disc while its spread is under this times a disc's of its area
  double round_ratio = 0.6;       ///< ... and its second spread is at least this times its first
  double compact_fraction = 0.7;  ///< a shaft: this fraction of its cross sections are discs
  double head_growth = 2.0;       ///< the head starts where a section grows past this times the filament's
  double area_jump = 2.0;         ///< the receptacle starts where the trunk's section grows past this times the stem's
  double max_head_gap_mm = 2.0;   ///< a head apart from its shaft (a filament too thin to hold) lies this near its end
  int64_t min_head_voxels = 8;    ///< ... and holds this many voxels
  int shaft_points = 4;           ///< control points a shaft
  int stem_points = 5;            ///< control points of the stem and receptacle axis
  double w_dist_voxels = 20.0;    ///< the session's w^dist (Table 1's value for small flowers)
  TraceOptions trace;
};

/// What the auto mode found of one organ.
struct AutoOrgan {
  std::string name;
  flower::OrganKind kind = flower::OrganKind::Other;
  double confidence = 0.0;  ///< in [0, 1]
  std::string basis;        ///< what the confidence rests on, in words
};

struct AutoSession {
  flower::CtSession session;      ///< mm, the CT frame; its threshold the one used, in the volume's units
  std::vector<AutoOrgan> organs;  ///< the stem, the pistils, stamens and sheets, in the session's order
  std::vector<std::string> notes; ///< what was not found and why
  bool upright = true;            ///< sheets traced on planes across b1 (true) or spheres
  double seconds = 0.0;
};

/// Finds the session. Throws InputError when V_f does not meet the volume's border and has
/// no thick part to start from (nothing like a flower).
AutoSession auto_session(const Preprocessed& pre, const AutoOptions& opt = {});

}  // namespace anthesis::ct
