// Petal partition (paper 001, Sec. 4): centre, silhouette valleys, traces, contours and tips.
#include "photo/petals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "core/error.h"
#include "photo/opencv_bridge.h"

namespace anthesis::photo {

namespace {

cv::Mat mask_mat(const Segmentation& seg) {
  cv::Mat m(seg.height, seg.width, CV_8UC1);
  for (int y = 0; y < seg.height; ++y)
    for (int x = 0; x < seg.width; ++x) m.at<uchar>(y, x) = seg.at(x, y) ? 255 : 0;
  return m;
}

// Circular Gaussian smoothing of a closed sequence.
std::vector<double> smooth_closed(const std::vector<double>& v, double sigma) {
  const int n = static_cast<int>(v.size());
  if (sigma < 0.5 || n < 3) return v;
  const int half = std::min(n / 2, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<double> k(static_cast<size_t>(2 * half + 1));
  double sum = 0;
  for (int i = -half; i <= half; ++i) sum += k[static_cast<size_t>(i + half)] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<double> out(v.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    double acc = 0;
    for (int j = -half; j <= half; ++j) acc += k[static_cast<size_t>(j + half)] * v[static_cast<size_t>(((i + j) % n + n) % n)];
    out[static_cast<size_t>(i)] = acc / sum;
  }
  return out;
}

// Local minima of a closed sequence whose prominence (the lower of the highest values met on
// each side before a lower one) is at least `depth`.
std::vector<int> valleys_of(const std::vector<double>& r, double depth) {
  const int n = static_cast<int>(r.size());
  std::vector<int> out;
  for (int i = 0; i < n; ++i) {
    const double v = r[static_cast<size_t>(i)];
    const double prev = r[static_cast<size_t>((i + n - 1) % n)], next = r[static_cast<size_t>((i + 1) % n)];
    if (!(v < prev && v <= next)) continue;
    double left = v, right = v;
    for (int k = 1; k < n; ++k) {
      const double u = r[static_cast<size_t>((i - k + n) % n)];
      if (u < v) break;
      left = std::max(left, u);
    }
    for (int k = 1; k < n; ++k) {
      const double u = r[static_cast<size_t>((i + k) % n)];
      if (u < v) break;
      right = std::max(right, u);
    }
    if (std::min(left, right) - v >= depth) out.push_back(i);
  }
  return out;
}

// Paths from o to each valley: the cheapest 8-connected path on the flower's box, scaled down,
// where a step costs its length times (1 - edge strength + base + line weight (offset / band)^2):
// edges between petals are cheap, and the band about the straight segment keeps the path from
// going round a petal along the silhouette or the stamens.
std::vector<std::vector<Vec2>> livewire(const core::Image& photo, const Segmentation& seg, const Vec2& o, const std::vector<Vec2>& ends,
                                        const PartitionOptions& opt) {
  int x0 = seg.width, y0 = seg.height, x1 = 0, y1 = 0;
  for (int y = 0; y < seg.height; ++y)
    for (int x = 0; x < seg.width; ++x)
      if (seg.at(x, y)) x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x + 1), y1 = std::max(y1, y + 1);
  x0 = std::min(x0, static_cast<int>(o.x())), y0 = std::min(y0, static_cast<int>(o.y()));
  x1 = std::max(x1, static_cast<int>(o.x()) + 1), y1 = std::max(y1, static_cast<int>(o.y()) + 1);
  const int pad = 4;
  x0 = std::max(0, x0 - pad), y0 = std::max(0, y0 - pad), x1 = std::min(seg.width, x1 + pad), y1 = std::min(seg.height, y1 + pad);
  const cv::Rect box(x0, y0, x1 - x0, y1 - y0);
  cv::Mat gray, inside(box.height, box.width, CV_8UC1);
  cv::cvtColor(to_rgb_mat(photo)(box), gray, cv::COLOR_RGB2GRAY);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) inside.at<uchar>(y, x) = seg.at(x + x0, y + y0) ? 255 : 0;
  const double s = std::min(1.0, static_cast<double>(opt.trace_side) / std::max(box.width, box.height));
  if (s < 1.0) {
    cv::resize(gray, gray, cv::Size(), s, s, cv::INTER_AREA);
    cv::resize(inside, inside, gray.size(), 0, 0, cv::INTER_NEAREST);
  }
  cv::dilate(inside, inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  // Edge strength: the smoothed gradient's magnitude over its 98th percentile inside the flower.
  cv::GaussianBlur(gray, gray, cv::Size(0, 0), 1.0);
  cv::Mat gx, gy, mag;
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  std::vector<float> in_mag;
  for (int y = 0; y < mag.rows; ++y)
    for (int x = 0; x < mag.cols; ++x)
      if (inside.at<uchar>(y, x)) in_mag.push_back(mag.at<float>(y, x));
  float top = 1.0f;
  if (!in_mag.empty()) {
    std::nth_element(in_mag.begin(), in_mag.begin() + static_cast<std::ptrdiff_t>(in_mag.size() * 98 / 100), in_mag.end());
    top = std::max(1.0f, in_mag[in_mag.size() * 98 / 100]);
  }
  const int w = gray.cols, h = gray.rows;
  auto to_small = [&](const Vec2& p) { return Vec2(std::clamp((p.x() - x0) * s, 0.0, w - 1.0), std::clamp((p.y() - y0) * s, 0.0, h - 1.0)); };
  const Vec2 so = to_small(o);
  const int src = static_cast<int>(so.y()) * w + static_cast<int>(so.x());
  std::vector<float> dist(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  std::vector<int> from(static_cast<size_t>(w) * h, -1);
  std::vector<int> touched;
  std::vector<std::vector<Vec2>> out;
  for (const Vec2& e : ends) {
    const Vec2 se = to_small(e);
    const int dst = static_cast<int>(se.y()) * w + static_cast<int>(se.x());
    const Vec2 axis = se - so;
    const double length = std::max(1.0, axis.norm());
    const Vec2 dir = axis / length;
    const double band = opt.trace_band * length + 2.0;
    for (int t : touched) dist[static_cast<size_t>(t)] = std::numeric_limits<float>::infinity(), from[static_cast<size_t>(t)] = -1;
    touched.clear();
    using Item = std::pair<float, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[static_cast<size_t>(src)] = 0;
    touched.push_back(src);
    queue.emplace(0.0f, src);
    while (!queue.empty()) {
      const auto [d, i] = queue.top();
      queue.pop();
      if (d > dist[static_cast<size_t>(i)]) continue;
      if (i == dst) break;
      const int x = i % w, y = i / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const int j = ny * w + nx;
          if (j != dst && !inside.at<uchar>(ny, nx)) continue;
          const Vec2 q = Vec2(nx, ny) - so;
          const double along = q.dot(dir), off = std::abs(q.x() * dir.y() - q.y() * dir.x());
          if (off > band || along < -band || along > length + band) continue;
          const double edge = std::min(1.0, static_cast<double>(mag.at<float>(ny, nx) / top));
          const double r = off / band;
          const double step = (dx && dy ? M_SQRT2 : 1.0) * (1.0 - edge + opt.trace_base + opt.trace_line * r * r);
          const float nd = d + static_cast<float>(step);
          if (nd < dist[static_cast<size_t>(j)]) {
            if (!std::isfinite(dist[static_cast<size_t>(j)])) touched.push_back(j);
            dist[static_cast<size_t>(j)] = nd;
            from[static_cast<size_t>(j)] = i;
            queue.emplace(nd, j);
          }
        }
    }
    std::vector<Vec2> t;
    if (from[static_cast<size_t>(dst)] >= 0) {
      std::vector<int> path;
      for (int i = dst; i >= 0 && i != src; i = from[static_cast<size_t>(i)]) path.push_back(i);
      std::reverse(path.begin(), path.end());
      t.push_back(o);
      for (size_t k = 0; k + 1 < path.size(); ++k)
        t.emplace_back(x0 + (path[k] % w + 0.5) / s, y0 + (path[k] / w + 0.5) / s);
      t.push_back(e);
    }
    // No path, or one far longer than the way straight there: the straight segment.
    double l = 0;
    for (size_t k = 1; k < t.size(); ++k) l += (t[k] - t[k - 1]).norm();
    if (t.size() < 2 || l > opt.max_detour * (e - o).norm()) t = {o, e};
    out.push_back(std::move(t));
  }
  return out;
}

// A piece far smaller than the others between two valleys is no petal (what the stem cut left
// of a stem, a sepal's tip peeking out): its valleys become one, where the piece is nearest to o (`raw` holds each
// silhouette point's distance to o). Areas are taken with straight sides.
void merge_small_pieces(const std::vector<Vec2>& silhouette, const std::vector<double>& raw, const Vec2& o, double min_area,
                        std::vector<int>& valleys) {
  const int n = static_cast<int>(silhouette.size());
  for (bool merged = true; merged && valleys.size() > 2;) {
    merged = false;
    const size_t m = valleys.size();
    std::vector<double> area(m);
    for (size_t k = 0; k < m; ++k) {
      std::vector<Vec2> loop{o};
      const int i0 = valleys[k], span = ((valleys[(k + 1) % m] - i0) % n + n) % n;
      for (int j = 0; j <= span; ++j) loop.push_back(silhouette[static_cast<size_t>((i0 + j) % n)]);
      area[k] = std::abs(polygon_area(loop));
    }
    std::vector<double> sorted = area;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(m / 2), sorted.end());
    const size_t k = static_cast<size_t>(std::min_element(area.begin(), area.end()) - area.begin());
    if (area[k] >= min_area * sorted[m / 2]) break;
    const int i0 = valleys[k], span = ((valleys[(k + 1) % m] - i0) % n + n) % n;
    int nearest = i0;
    for (int j = 0; j <= span; ++j) {
      const int i = (i0 + j) % n;
      if (raw[static_cast<size_t>(i)] < raw[static_cast<size_t>(nearest)]) nearest = i;
    }
    valleys.erase(valleys.begin() + static_cast<std::ptrdiff_t>((k + 1) % m));
    valleys[k < (k + 1) % m ? k : k - 1] = nearest;
    std::sort(valleys.begin(), valleys.end());
    valleys.erase(std::unique(valleys.begin(), valleys.end()), valleys.end());
    merged = true;
  }
}

// A closed contour without its spikes: where two traces leave o along the same pixels, the
// contour runs out and back along them; a point whose neighbours (nearly) coincide goes, with one
// of them, until none is left. Repeated points go too.
void remove_spikes(std::vector<Vec2>& loop) {
  for (bool changed = true; changed && loop.size() > 3;) {
    changed = false;
    for (size_t i = 0; i < loop.size() && loop.size() > 3; ++i) {
      const size_t n = loop.size(), next = (i + 1) % n;
      if ((loop[i] - loop[next]).norm() < 1e-6) {
        loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(next));
        changed = true;
        break;
      }
      if ((loop[(i + n - 1) % n] - loop[next]).norm() < 0.5) {
        const size_t hi = std::max(i, next), lo = std::min(i, next);
        loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(hi));
        loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(lo));
        changed = true;
        break;
      }
    }
  }
}

}  // namespace

std::vector<Vec2> straight_contour(const Partition& p, size_t k) {
  const size_t m = p.valleys.size();
  const int n = static_cast<int>(p.silhouette.size());
  if (k >= p.petals.size() || m < 2 || n == 0) return {};
  const int i0 = p.valleys[k % m], i1 = p.valleys[(k + 1) % m];
  const int span = ((i1 - i0) % n + n) % n;
  std::vector<Vec2> out{p.centre};
  for (int j = 0; j <= span; ++j) out.push_back(p.silhouette[static_cast<size_t>((i0 + j) % n)]);
  return out;
}

bool inside_polygon(const Vec2& p, const std::vector<Vec2>& loop) {
  bool in = false;
  for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Vec2 &a = loop[i], &b = loop[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

std::vector<uint8_t> polygon_mask(const std::vector<Vec2>& loop, int width, int height) {
  std::vector<uint8_t> mask(static_cast<size_t>(std::max(width, 0)) * static_cast<size_t>(std::max(height, 0)), 0);
  if (loop.size() < 3) return mask;
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  for (const Vec2& q : loop) y0 = std::min(y0, q.y()), y1 = std::max(y1, q.y());
  std::vector<double> xs;
  for (int y = std::max(0, static_cast<int>(std::floor(y0))); y < std::min(height, static_cast<int>(std::floor(y1)) + 1); ++y) {
    const double py = y + 0.5;
    xs.clear();
    // The crossings inside_polygon counts: a pixel is inside where an odd number lie right of it.
    for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
      const Vec2 &a = loop[i], &b = loop[j];
      if ((a.y() > py) != (b.y() > py)) xs.push_back((b.x() - a.x()) * (py - a.y()) / (b.y() - a.y()) + a.x());
    }
    std::sort(xs.begin(), xs.end());
    uint8_t* row = mask.data() + static_cast<size_t>(y) * static_cast<size_t>(width);
    for (size_t k = 1; k < xs.size(); k += 2) {
      const double from = std::max(0.0, std::ceil(xs[k - 1] - 0.5));
      for (int x = static_cast<int>(std::min(from, static_cast<double>(width))); x < width && x + 0.5 < xs[k]; ++x) row[x] = 1;
    }
  }
  return mask;
}

Vec2 closest_on_polyline(const Vec2& p, const std::vector<Vec2>& line, bool closed) {
  if (line.size() <= 1) return line.empty() ? p : line[0];
  double best = std::numeric_limits<double>::infinity();
  Vec2 out = line[0];
  const size_t segments = closed ? line.size() : line.size() - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Vec2 a = line[i], d = line[(i + 1) % line.size()] - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    if (const double e = (a + t * d - p).squaredNorm(); e < best) best = e, out = a + t * d;
  }
  return out;
}

double distance_to_polyline(const Vec2& p, const std::vector<Vec2>& line, bool closed) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  return (closest_on_polyline(p, line, closed) - p).norm();
}

std::vector<Vec2> resample_loop(const std::vector<Vec2>& loop, int n) {
  const double l = closed_length(loop);
  std::vector<Vec2> out;
  for (int k = 0; k < n; ++k) out.push_back(point_at_arc(loop, l * k / n));
  return out;
}

double closed_length(const std::vector<Vec2>& loop) {
  double l = 0;
  for (size_t i = 0; i < loop.size(); ++i) l += (loop[(i + 1) % loop.size()] - loop[i]).norm();
  return l;
}

double polygon_area(const std::vector<Vec2>& loop) {
  double a = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec2& p = loop[i];
    const Vec2& q = loop[(i + 1) % loop.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

Vec2 point_at_arc(const std::vector<Vec2>& loop, double s) {
  if (loop.empty()) return Vec2::Zero();
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec2& p = loop[i];
    const Vec2& q = loop[(i + 1) % loop.size()];
    const double l = (q - p).norm();
    if (s <= l) return l > 0 ? Vec2(p + (q - p) * (s / l)) : p;
    s -= l;
  }
  return loop.front();
}

Vec2 find_centre(const core::Image& photo, const Segmentation& seg) {
  // The silhouette's deepest point (the centre of its largest inscribed disc: petals spread
  // about it, and a leaf or stem beside the head moves it less than the centroid) and its
  // equivalent radius.
  std::vector<cv::Point> pts;
  const cv::Mat m = mask_mat(seg);
  cv::findNonZero(m, pts);
  if (pts.empty()) throw InputError("photo: the segmentation is empty, so the flower has no centre");
  cv::Mat depth;
  cv::distanceTransform(m, depth, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Point deepest;
  cv::minMaxLoc(depth, nullptr, nullptr, nullptr, &deepest);
  const Vec2 deep(deepest.x + 0.5, deepest.y + 0.5);
  Vec2 mean = Vec2::Zero();
  for (const cv::Point& p : pts) mean += Vec2(p.x + 0.5, p.y + 0.5);
  mean /= static_cast<double>(pts.size());
  const double radius = std::sqrt(static_cast<double>(pts.size()) / M_PI);
  // Colours on the flower in three clusters (CIELAB, subsampled), then each cluster's largest
  // piece: the centre's patch is compact, small beside the flower and near its middle.
  const size_t step = std::max<size_t>(1, pts.size() / 20000);
  cv::Mat lab;
  cv::cvtColor(to_rgb_mat(photo), lab, cv::COLOR_RGB2Lab);
  cv::Mat samples(static_cast<int>((pts.size() + step - 1) / step), 3, CV_32F);
  for (size_t i = 0, r = 0; i < pts.size(); i += step, ++r) {
    const cv::Vec3b c = lab.at<cv::Vec3b>(pts[i]);
    for (int k = 0; k < 3; ++k) samples.at<float>(static_cast<int>(r), k) = c[k];
  }
  const int clusters = 3;
  if (samples.rows < clusters * 10) return deep;
  cv::Mat labels, centres;
  cv::setRNGSeed(1);
  cv::kmeans(samples, clusters, labels, cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 20, 0.5), 2, cv::KMEANS_PP_CENTERS, centres);
  // The petals' colour is the commonest; the centre's is another.
  std::vector<int> share(clusters, 0);
  for (int r = 0; r < labels.rows; ++r) ++share[static_cast<size_t>(labels.at<int>(r))];
  const int petals = static_cast<int>(std::max_element(share.begin(), share.end()) - share.begin());
  Vec2 best = deep;
  double best_score = 0;
  for (int c = 0; c < clusters; ++c) {
    if (c == petals) continue;
    cv::Mat in = cv::Mat::zeros(seg.height, seg.width, CV_8UC1);
    for (const cv::Point& p : pts) {
      const cv::Vec3b v = lab.at<cv::Vec3b>(p);
      float d_best = 1e30f;
      int k_best = 0;
      for (int k = 0; k < clusters; ++k) {
        float d = 0;
        for (int j = 0; j < 3; ++j) d += (v[j] - centres.at<float>(k, j)) * (v[j] - centres.at<float>(k, j));
        if (d < d_best) d_best = d, k_best = k;
      }
      if (k_best == c) in.at<uchar>(p) = 255;
    }
    cv::morphologyEx(in, in, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    // Every piece counts, not only the cluster's largest: a leaf may share the disc's colours.
    cv::Mat pieces, stats, centroids;
    const int count = cv::connectedComponentsWithStats(in, pieces, stats, centroids, 8, CV_32S);
    for (int q = 1; q < count; ++q) {
      const double area = stats.at<int>(q, cv::CC_STAT_AREA);
      if (area < 0.002 * static_cast<double>(pts.size()) || area > 0.3 * static_cast<double>(pts.size())) continue;
      const cv::Moments mo = cv::moments(pieces == q, true);
      const Vec2 c2(mo.m10 / mo.m00 + 0.5, mo.m01 / mo.m00 + 0.5);
      // Compact: its pixels fill the disc of its spread. Central: near the silhouette's centroid.
      const double spread = std::sqrt((mo.mu20 + mo.mu02) / mo.m00);
      const double fill = mo.m00 / (2.0 * M_PI * spread * spread + 1.0);
      const double off = (c2 - mean).norm() / radius;
      if (off > 0.6 || fill < 0.5) continue;
      const double score = fill * (1.0 - off);
      if (score > best_score) best_score = score, best = c2;
    }
  }
  return best;
}

Partition partition_petals(const core::Image& photo, const Segmentation& seg, const std::optional<Vec2>& centre,
                           const PartitionOptions& opt) {
  core::require_range("partition.smoothing", opt.smoothing, 0.0, 0.1);
  core::require_range("partition.valley_depth", opt.valley_depth, 0.0, 1.0);
  core::require_range("partition.trace_side", opt.trace_side, 32, 100000);
  core::require_range("partition.max_detour", opt.max_detour, 1.0, 10.0);
  core::require_range("partition.min_petal_area", opt.min_petal_area, 0.0, 1.0);
  core::require_range("partition.trace_band", opt.trace_band, 0.01, 2.0);
  core::require_range("partition.trace_base", opt.trace_base, 0.0, 100.0);
  core::require_range("partition.trace_line", opt.trace_line, 0.0, 100.0);
  if (photo.width != seg.width || photo.height != seg.height) throw InputError("partition: the segmentation is not the photo's size");
  Partition out;
  if (centre) {
    const Vec2& c = *centre;
    if (!std::isfinite(c.x()) || !std::isfinite(c.y()) || c.x() < 0 || c.y() < 0 || c.x() > seg.width || c.y() > seg.height)
      throw InputError("session.centre (" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ") is outside the " +
                       std::to_string(seg.width) + " x " + std::to_string(seg.height) + " photo");
    out.centre = c;
  } else {
    out.centre = find_centre(photo, seg);
    out.centre_found = true;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask_mat(seg), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return out;
  const auto& longest = *std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  for (const cv::Point& p : longest) out.silhouette.emplace_back(p.x + 0.5, p.y + 0.5);
  const Vec2 o = out.centre;
  std::vector<double> raw;
  for (const Vec2& p : out.silhouette) raw.push_back((p - o).norm());
  out.radius = smooth_closed(raw, opt.smoothing * static_cast<double>(raw.size()));
  const double r_max = *std::max_element(out.radius.begin(), out.radius.end());
  out.valleys = valleys_of(out.radius, opt.valley_depth * r_max);
  // Each valley moved to the nearest point of the raw outline within the smoothing's reach.
  const int n = static_cast<int>(raw.size());
  const int reach = std::max(1, static_cast<int>(opt.smoothing * n));
  for (int& v : out.valleys) {
    int best = v;
    for (int k = -reach; k <= reach; ++k) {
      const int i = ((v + k) % n + n) % n;
      if (raw[static_cast<size_t>(i)] < raw[static_cast<size_t>(best)]) best = i;
    }
    v = best;
  }
  std::sort(out.valleys.begin(), out.valleys.end());
  out.valleys.erase(std::unique(out.valleys.begin(), out.valleys.end()), out.valleys.end());
  if (out.valleys.size() < 2) return out;
  merge_small_pieces(out.silhouette, raw, o, opt.min_petal_area, out.valleys);
  if (out.valleys.size() < 2) return out;

  std::vector<Vec2> ends;
  for (int v : out.valleys) ends.push_back(out.silhouette[static_cast<size_t>(v)]);
  if (opt.trace == TraceMethod::livewire) {
    out.traces = livewire(photo, seg, o, ends, opt);
  } else {
    for (const Vec2& e : ends) out.traces.push_back({o, e});
  }
  const size_t m = out.valleys.size();
  for (size_t k = 0; k < m; ++k) {
    PetalContour pc;
    pc.first_valley = static_cast<int>(k);
    const std::vector<Vec2>& a = out.traces[k];
    const std::vector<Vec2>& b = out.traces[(k + 1) % m];
    pc.contour.assign(a.begin(), a.end() - 1);
    const int i0 = out.valleys[k];
    const int i1 = out.valleys[(k + 1) % m];
    const int span = ((i1 - i0) % n + n) % n;
    for (int j = 0; j < span; ++j) pc.contour.push_back(out.silhouette[static_cast<size_t>((i0 + j) % n)]);
    for (size_t j = b.size() - 1; j >= 1; --j) pc.contour.push_back(b[j]);
    remove_spikes(pc.contour);
    pc.area = std::abs(polygon_area(pc.contour));
    std::vector<Vec2> outer;
    for (int j = 0; j <= span; ++j) outer.push_back(out.silhouette[static_cast<size_t>((i0 + j) % n)]);
    switch (opt.tip) {
      case TipMethod::contour_midpoint: pc.tip = point_at_arc(pc.contour, 0.5 * closed_length(pc.contour)); break;
      case TipMethod::silhouette_midpoint: {
        double l = 0;
        for (size_t j = 1; j < outer.size(); ++j) l += (outer[j] - outer[j - 1]).norm();
        double half = 0.5 * l;
        pc.tip = outer.back();
        for (size_t j = 1; j < outer.size(); ++j) {
          const double d = (outer[j] - outer[j - 1]).norm();
          if (half <= d) {
            pc.tip = outer[j - 1] + (outer[j] - outer[j - 1]) * (d > 0 ? half / d : 0.0);
            break;
          }
          half -= d;
        }
        break;
      }
      case TipMethod::farthest:
        pc.tip = *std::max_element(outer.begin(), outer.end(), [&](const Vec2& p, const Vec2& q) { return (p - o).squaredNorm() < (q - o).squaredNorm(); });
        break;
    }
    out.petals.push_back(std::move(pc));
  }
  return out;
}

}  // namespace anthesis::photo
