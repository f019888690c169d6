#pragma once
/// The petals of a segmented flower (paper 001, Sec. 4, Fig. 3): the flower centre o (the
/// session's click, or found here), the valleys of the silhouette's distance to o where
/// neighbouring petals meet, a trace from o to each valley along the petals' shared edge, each
/// petal's closed contour c_p and its tip t_p (the midpoint of c_p).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/types.h"
#include "photo/segment.h"

namespace anthesis::photo {

using core::Vec2;

/// How a petal's side is traced from a valley to o.
enum class TraceMethod {
  /// Livewire [MB95] on the photo's edges: the cheapest path from o to the valley, within a band
  /// about the straight segment, on a cost low along edges. It stands in for the paper's
  /// particle flow [NFD07]: both follow the edge between o and the valley, livewire as a global
  /// shortest path where particle flow walks a vector field.
  livewire,
  straight,  ///< the straight segment from o to the valley
};

/// Where a petal's tip t_p is taken on its contour.
enum class TipMethod {
  contour_midpoint,     ///< the midpoint of c_p by arc length (Sec. 4, Fig. 3c)
  silhouette_midpoint,  ///< the midpoint of c_p's silhouette part (between its two valleys)
  farthest,             ///< the silhouette point farthest from o
};

struct PartitionOptions {
  /// The Gaussian that smooths the silhouette's distance to o, as a fraction of the silhouette's
  /// length (the paper gives none).
  double smoothing = 0.006;
  /// A valley counts where the distance dips by at least this fraction of its largest value on
  /// both sides (its prominence).
  double valley_depth = 0.06;
  TraceMethod trace = TraceMethod::livewire;
  /// The livewire runs on the flower's box scaled so its longer side is at most this (pixels).
  int trace_side = 400;
  /// A livewire path longer than this times the straight distance went round a petal rather than
  /// between two (a faint edge between petals of one colour): the straight segment replaces it.
  double max_detour = 1.5;
  double trace_band = 0.3;   ///< the livewire's band: its half-width, as a fraction of the valley's distance to o
  double trace_base = 0.4;   ///< a livewire step's cost beyond (1 - edge strength): larger, straighter paths
  double trace_line = 0.5;   ///< the cost of straying from the straight segment, at the band's edge
  TipMethod tip = TipMethod::contour_midpoint;
  /// A piece between two valleys under this fraction of the median piece's area (with straight
  /// sides) is no petal (what the stem cut left of a stem, a sepal's tip): its two valleys become one.
  double min_petal_area = 0.2;
};

struct PetalContour {
  /// Closed (last point joins the first): from o out along one trace, the silhouette, back along
  /// the next trace, pixels; where two traces leave o along the same pixels, from where they part.
  std::vector<Vec2> contour;
  Vec2 tip = Vec2::Zero();    ///< t_p: the midpoint of the contour by arc length (Sec. 4, Fig. 3c)
  int first_valley = 0;       ///< index into Partition::valleys of the valley that starts its silhouette part
  double area = 0;            ///< pixels enclosed
};

struct Partition {
  Vec2 centre = Vec2::Zero();       ///< o, pixels
  bool centre_found = false;        ///< true: found here; false: the session's
  std::vector<Vec2> silhouette;     ///< the flower's outline, pixel centres, in order
  std::vector<double> radius;       ///< the smoothed distance of each silhouette point to o
  std::vector<int> valleys;         ///< indices into silhouette, in its order
  std::vector<std::vector<Vec2>> traces;  ///< from o to each valley
  std::vector<PetalContour> petals; ///< petal k lies between valleys k and k+1 (wrapping)
};

/// The flower centre from the photo alone: the centroid of the compact, central patch of colour
/// that flowers show about their receptacle (disc florets, stamens, a throat; not the commonest
/// colour, which is the petals'), or the
/// silhouette's deepest point (its largest inscribed disc's centre) when no such patch stands out.
Vec2 find_centre(const core::Image& photo, const Segmentation& seg);

/// Petals from the segmentation. `centre` is the session's click; without one it is found.
/// Throws InputError for a centre outside the photo or options out of range. A silhouette with
/// fewer than two valleys gives no petals (a stated result, not an error).
Partition partition_petals(const core::Image& photo, const Segmentation& seg, const std::optional<Vec2>& centre,
                           const PartitionOptions& opt = {});

/// Petal `k`'s contour with straight sides: o, its silhouette part, back to o (what the straight
/// traces give), for a contour whose traced sides cross.
std::vector<Vec2> straight_contour(const Partition& p, size_t k);

/// Arc-length helpers on closed 2D polylines.
double closed_length(const std::vector<Vec2>& loop);
double polygon_area(const std::vector<Vec2>& loop);  ///< signed, in image coordinates (y down)
Vec2 point_at_arc(const std::vector<Vec2>& loop, double s);  ///< s in [0, length)
/// `n` points equally spaced by arc length round the closed polyline, from its first point.
std::vector<Vec2> resample_loop(const std::vector<Vec2>& loop, int n);
/// Whether a point lies inside a closed polygon (crossing number; either orientation).
bool inside_polygon(const Vec2& p, const std::vector<Vec2>& loop);
/// The pixels of a width x height image whose centres (x + 0.5, y + 0.5) lie inside a closed
/// polygon, exactly as inside_polygon decides, as one byte a pixel (1 inside), row-major; found
/// row by row from each row's sorted crossings, O(rows x edges).
std::vector<uint8_t> polygon_mask(const std::vector<Vec2>& loop, int width, int height);
/// The point of a polyline, closed (its last point joined to its first) or open, nearest a point
/// (the point itself for an empty polyline).
Vec2 closest_on_polyline(const Vec2& p, const std::vector<Vec2>& line, bool closed);
/// The distance from a point to a polyline, closed (its last point joined to its first) or open.
double distance_to_polyline(const Vec2& p, const std::vector<Vec2>& line, bool closed);

}  // namespace anthesis::photo
