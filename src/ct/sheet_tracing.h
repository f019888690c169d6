#pragma once
/// Petals and sepals found without clicks (the CT auto mode, paper 000's future work): the
/// sheets' ridges traced on a family of cross sections of growing size about the receptacle
/// top (planes across b1 for an upright flower, spheres for one that spreads), split where
/// layers meet and where the intensity dips between two pressed sheets, linked along each
/// section into arcs and tracked from section to section. Each tracked sheet gives the beam
/// curves and the sheet-top point a user would click (Sec. 4.3). Millimetres, the CT frame.
#include <vector>

#include "ct/preprocess.h"
#include "flower/session.h"

namespace anthesis::ct {

struct TraceOptions {
  double section_step = 2.0;   ///< voxels between successive sections
  int azimuth_samples = 720;   ///< columns of a section about b1
  double sample_step = 0.5;    ///< voxels between samples across a sheet, along a column
  double max_polar_degrees = 150.0;  ///< spheres: columns run from b1 to this angle
  /// An arc shorter than this many times the sheets' median thickness, or than
  /// min_arc_voxels, is not a sheet (a filament's crossing, noise).
  double min_arc_thickness = 4.0;
  double min_arc_voxels = 8.0;
  /// A run thicker than this many times the median thickness with no intensity dip to split it
  /// at is not a sheet (the receptacle's bulk, a head).
  double max_run_thickness = 3.0;
  double dip = 0.06;           ///< a dip splits a run where it falls this fraction below both sides' maxima
  double track_tolerance = 2.5;  ///< voxels per section step: how far an arc may move between sections
  int max_gap = 8;             ///< sections a track may skip (where its arc is cut short or merged)
  int min_sections = 4;        ///< a track over fewer sections is dropped
  double min_span = 0.25;      ///< ... and one spanning less than this fraction of the longest track's sections
  int beams_min = 3, beams_max = 5;  ///< beams a sheet
  int beam_points = 5;         ///< points a beam, spread along its arc
};

/// One traced sheet: what the careful user would click, with how sure the tracing is.
struct TracedSheet {
  std::vector<flower::CtBeamCurve> beams;  ///< mm, ordered base to tip
  std::vector<Vec3> top_points;            ///< mm: the ridge's middle on the last section it crosses
  int first_section = 0, last_section = 0; ///< the sections it spans
  int sections_found = 0;                  ///< of those, the sections its arc was found on
  double free_ends = 0.0;                  ///< the fraction of its arcs' ends that end in air (not at a junction)
  double confidence = 0.0;                 ///< in [0, 1]: found fraction, lowered for arcs cut at junctions
  double mean_thickness_voxels = 0.0;
};

struct TraceResult {
  std::vector<TracedSheet> sheets;   ///< in the order their tracks start (by section, then azimuth)
  bool upright = true;               ///< planes across b1 (true) or spheres about the top
  int sections = 0;
  double median_thickness_voxels = 0.0;
  int rings = 0;                     ///< arcs closed all round b1, left out (sheets pressed edge to edge)
};

/// The foreground about a receptacle top, from one pass over it: how far it rises along b1,
/// spreads from b1 and reaches from the top (mm), and whether it is upright: rising more than
/// it spreads (the 5-95% spread of heights above the top against the 95% radial distance, of
/// voxels no lower than 2 voxels under it). A tulip's cup is upright (planar sections cross its
/// petals); a daisy is not (spheres do).
struct ForegroundExtent {
  double rise = 0, radial = 0, reach = 0;
  bool upright = true;
};
ForegroundExtent foreground_extent(const Preprocessed& pre, const flower::CtFrame& frame);

/// Traces the sheets above the receptacle top of `frame` (mm), on planes across b1 when
/// `extent` is upright, else on spheres about the top, as far as it reaches. Throws InputError
/// for options out of range.
TraceResult trace_sheets(const Preprocessed& pre, const flower::CtFrame& frame, const ForegroundExtent& extent, const TraceOptions& opt = {});

}  // namespace anthesis::ct
