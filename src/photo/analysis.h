#pragma once
/// Paper 001's preprocessing and cone in one call (Sec. 4 and 4.1): the flower segmented, its
/// centre, petals and tips, and the orientation cone, with what each stage found, as the later
/// stages and the studio's photo panel use them.
#include <optional>
#include <string>

#include "core/image.h"
#include "flower/session.h"
#include "photo/cone.h"
#include "photo/petals.h"
#include "photo/segment.h"

namespace anthesis::photo {

struct AnalysisOptions {
  SegmentOptions segment;
  PartitionOptions partition;
  ConeOptions cone;  ///< its flip_tilt is the session's when a session is given
};

struct Analysis {
  Segmentation segmentation;
  Partition partition;
  std::optional<Cone> cone;  ///< none with fewer than 4 petals
  std::string cone_error;    ///< why there is no cone
  double seconds = 0;        ///< wall time of the whole analysis
  double segment_seconds = 0;    ///< of which GrabCut and the mask's cleaning
  double partition_seconds = 0;  ///< the centre, valleys, traces and contours
};

/// Runs segmentation, partition and cone. `session` may be null (all automatic); its centre is
/// used when it has a size (a session read from a file always has one). Throws InputError for a
/// bad photo or session (segment_flower, partition_petals).
Analysis analyse_photo(const core::Image& photo, const flower::PhotoSession* session, const AnalysisOptions& opt = {});

/// The analysis as JSON: the centre, each petal's tip and contour (every `stride`-th point), the
/// valleys, the cone (ellipse, axis, tilt, uncertainty), and the segmentation's box and size.
std::string analysis_json(const Analysis& a, int stride = 4);

/// The photo with the analysis drawn over it (Fig. 3 and 4): the silhouette, the traces, each
/// petal's tip, the centre and the cone's ellipse with its minor axis.
core::Image draw_analysis(const core::Image& photo, const Analysis& a, const std::vector<std::vector<Vec2>>& fitted = {});

}  // namespace anthesis::photo
