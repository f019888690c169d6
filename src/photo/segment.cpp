// GrabCut on a downscaled photo, then the mask cleaned at full size (paper 001, Sec. 4).
#include "photo/segment.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "core/error.h"
#include "photo/opencv_bridge.h"

namespace anthesis::photo {

using core::Vec2;

namespace {

void check_options(const SegmentOptions& o) {
  if (o.max_side != 0) core::require_range("segment.max_side", o.max_side, 32, 100000);
  core::require_range("segment.iterations", o.iterations, 1, 50);
  core::require_range("segment.refine_band", o.refine_band, 0, 64);
  core::require_range("segment.stem_cut", o.stem_cut, 0.0, 0.5);
  core::require_range("segment.border", o.border, 0.001, 0.25);
}

void check_point(const Vec2& p, int w, int h, const std::string& what) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || p.x() < 0 || p.y() < 0 || p.x() > w || p.y() > h)
    throw InputError(what + " (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ") is outside the " +
                     std::to_string(w) + " x " + std::to_string(h) + " photo");
}

// The first guess without a box: pixels whose colour (CIELAB) is far from the border's median,
// the piece of them that is largest for its distance from the photo's centre, and its box.
void automatic_start(const cv::Mat& rgb, double border, cv::Mat& gc, Vec2& box_min, Vec2& box_max) {
  cv::Mat lab;
  cv::cvtColor(rgb, lab, cv::COLOR_RGB2Lab);
  const int w = lab.cols, h = lab.rows;
  const int b = std::max(1, static_cast<int>(std::lround(border * std::min(w, h))));
  std::vector<cv::Vec3b> edge;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x < b || y < b || x >= w - b || y >= h - b) edge.push_back(lab.at<cv::Vec3b>(y, x));
  cv::Vec3f median;
  for (int c = 0; c < 3; ++c) {
    std::vector<uchar> v(edge.size());
    for (size_t i = 0; i < edge.size(); ++i) v[i] = edge[i][c];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    median[c] = v[v.size() / 2];
  }
  cv::Mat dist(h, w, CV_8UC1);
  std::vector<uchar> edge_dist;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec3b p = lab.at<cv::Vec3b>(y, x);
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += (p[c] - median[c]) * (p[c] - median[c]);
      const auto d = static_cast<uchar>(std::min(255.0, std::sqrt(d2)));
      dist.at<uchar>(y, x) = d;
      if (x < b || y < b || x >= w - b || y >= h - b) edge_dist.push_back(d);
    }
  // Otsu's threshold between background and flower, never below the border's own spread.
  cv::Mat rough;
  const double otsu = cv::threshold(dist, rough, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  std::nth_element(edge_dist.begin(), edge_dist.begin() + static_cast<std::ptrdiff_t>(edge_dist.size() * 9 / 10), edge_dist.end());
  const double spread = edge_dist[edge_dist.size() * 9 / 10];
  cv::threshold(dist, rough, std::max({otsu, 1.5 * spread, 8.0}), 1, cv::THRESH_BINARY);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(rough, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  double best_score = 0;
  const double diag = std::hypot(w, h);
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    const double off = std::hypot(centroids.at<double>(i, 0) - 0.5 * w, centroids.at<double>(i, 1) - 0.5 * h);
    const double score = area / (1.0 + 4.0 * off / diag);
    if (score > best_score) best_score = score, best = i;
  }
  if (best < 0 || stats.at<int>(best, cv::CC_STAT_AREA) < std::max(16, w * h / 2000))
    throw InputError("photo: no flower found (nothing in it stands out from the colour of its border)");
  const int x0 = stats.at<int>(best, cv::CC_STAT_LEFT), y0 = stats.at<int>(best, cv::CC_STAT_TOP);
  const int x1 = x0 + stats.at<int>(best, cv::CC_STAT_WIDTH), y1 = y0 + stats.at<int>(best, cv::CC_STAT_HEIGHT);
  const int m = std::max(2, static_cast<int>(0.05 * std::max(x1 - x0, y1 - y0)));
  const cv::Rect box(cv::Point(std::max(0, x0 - m), std::max(0, y0 - m)), cv::Point(std::min(w, x1 + m), std::min(h, y1 + m)));
  gc.setTo(cv::GC_BGD);
  gc(box).setTo(cv::GC_PR_BGD);
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x)
      if (labels.at<int>(y, x) == best) gc.at<uchar>(y, x) = cv::GC_PR_FGD;
  box_min = Vec2(box.x, box.y);
  box_max = Vec2(box.x + box.width, box.y + box.height);
}

// GrabCut's flower labels as a 0/255 mask at the photo's size: the largest piece, holes filled,
// thin parts cut. Thin parts are those an opening removes; what the opening keeps is grown back
// by the same radius, so petal outlines keep their shape but for sharp tips. Both at GrabCut's
// scale (an opening of a megapixel mask by a disc 50 pixels across takes seconds).
cv::Mat clean_mask(const cv::Mat& gc, const cv::Size& size, double stem_cut) {
  cv::Mat fg = largest_filled((gc & 1) * 255);
  cv::Mat keep;
  if (stem_cut > 0 && cv::countNonZero(fg) > 0) {
    const double diameter = std::sqrt(4.0 * cv::countNonZero(fg) / M_PI);
    const int r = static_cast<int>(std::lround(stem_cut * diameter));
    if (r >= 1) {
      const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
      cv::morphologyEx(fg, keep, cv::MORPH_OPEN, disc);
      keep = largest_filled(keep);
      if (cv::countNonZero(keep) > 0)
        cv::dilate(keep, keep, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 3, 2 * r + 3)));
      else
        keep.release();
    }
  }
  cv::Mat big;
  if (fg.size() != size) {
    cv::resize(fg, big, size, 0, 0, cv::INTER_LINEAR);
    cv::threshold(big, big, 127, 255, cv::THRESH_BINARY);
    if (!keep.empty()) {
      cv::resize(keep, keep, size, 0, 0, cv::INTER_LINEAR);
      cv::threshold(keep, keep, 127, 255, cv::THRESH_BINARY);
    }
  } else {
    big = fg;
  }
  if (!keep.empty()) big &= keep;
  return largest_filled(big);
}

// GrabCut once more at full size in a band about the upscaled mask's edge (its inside and outside
// beyond the band fixed), from the colour models found downscaled: the edge downscaling blurred.
cv::Mat refine_edges(const cv::Mat& full, const cv::Mat& mask, int band, cv::Mat& bgd, cv::Mat& fgd) {
  const cv::Rect all(0, 0, full.cols, full.rows);
  cv::Rect box = cv::boundingRect(mask);
  box = cv::Rect(box.x - 2 * band, box.y - 2 * band, box.width + 4 * band, box.height + 4 * band) & all;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * band + 1, 2 * band + 1));
  cv::Mat m = mask(box), inner, outer;
  cv::erode(m, inner, disc);
  cv::dilate(m, outer, disc);
  cv::Mat gc(m.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  gc.setTo(cv::GC_PR_BGD, outer);
  gc.setTo(cv::GC_PR_FGD, m);
  gc.setTo(cv::GC_FGD, inner);
  cv::Mat crop = full(box).clone();
  cv::setRNGSeed(0x5eed);
  cv::grabCut(crop, gc, cv::Rect(), bgd, fgd, 1, cv::GC_EVAL);
  cv::Mat out = cv::Mat::zeros(full.size(), CV_8UC1);
  out(box).setTo(255, (gc & 1));
  return largest_filled(out);
}

// Whether the mask's inside differs in colour from its outside (mean RGB, 0-255) by at least
// `least`: a box over a plain photo comes back as "flower" from GrabCut otherwise.
bool stands_out(const core::Image& photo, const Segmentation& s, double least) {
  double in[3] = {0, 0, 0}, out[3] = {0, 0, 0};
  double n_in = 0, n_out = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const uint8_t* p = photo.pixel(x, y);
      double* acc = s.at(x, y) ? in : out;
      (s.at(x, y) ? n_in : n_out) += 1;
      for (int k = 0; k < 3; ++k) acc[k] += p[k];
    }
  if (n_in == 0 || n_out == 0) return false;
  double d2 = 0;
  for (int k = 0; k < 3; ++k) d2 += (in[k] / n_in - out[k] / n_out) * (in[k] / n_in - out[k] / n_out);
  return std::sqrt(d2) >= least;
}

// The segmentation from a box over the photo's middle 80%, for when the automatic start finds
// nothing (a flower filling the frame, whose border is more flower than background); "no
// flower found" when what it keeps does not stand out.
Segmentation centred_box(const core::Image& photo, const flower::PhotoSession* session, const SegmentOptions& opt);

}  // namespace

Segmentation segment_flower(const core::Image& photo, const flower::PhotoSession* session, const SegmentOptions& opt) {
  check_options(opt);
  if (photo.empty()) throw InputError("photo: the image is empty");
  if (photo.width < 16 || photo.height < 16)
    throw InputError("photo: " + std::to_string(photo.width) + " x " + std::to_string(photo.height) +
                     " pixels is too small (at least 16 x 16)");
  const int w = photo.width, h = photo.height;
  if (session && session->width != 0 && (session->width != w || session->height != h))
    throw InputError("session: its photo is " + std::to_string(session->width) + " x " + std::to_string(session->height) +
                     " pixels, this one " + std::to_string(w) + " x " + std::to_string(h));
  const cv::Mat full = to_rgb_mat(photo);
  const double s = opt.max_side > 0 ? std::min(1.0, static_cast<double>(opt.max_side) / std::max(w, h)) : 1.0;
  cv::Mat small;
  if (s < 1.0)
    cv::resize(full, small, cv::Size(std::max(1, static_cast<int>(std::lround(w * s))), std::max(1, static_cast<int>(std::lround(h * s)))), 0, 0,
               cv::INTER_AREA);
  else
    small = full;
  const double sx = static_cast<double>(small.cols) / w, sy = static_cast<double>(small.rows) / h;

  Segmentation out;
  out.width = w;
  out.height = h;
  out.scale = sx;
  cv::Mat gc(small.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  const bool strokes = session && (!session->foreground.empty() || !session->background.empty());
  bool use_box = session && session->rectangle;
  if (use_box) {
    const flower::PixelRect& r = *session->rectangle;
    check_point(r.min, w, h, "session.rectangle.min");
    check_point(r.max, w, h, "session.rectangle.max");
    if (r.max.x() - r.min.x() < 4 || r.max.y() - r.min.y() < 4) throw InputError("session.rectangle: the box is under 4 pixels across");
    // A box over (nearly) the whole photo leaves GrabCut no background to learn from: the
    // automatic start takes its place.
    use_box = (r.max.x() - r.min.x()) * (r.max.y() - r.min.y()) < 0.97 * w * h;
  }
  if (use_box) {
    const flower::PixelRect& r = *session->rectangle;
    const cv::Rect box(cv::Point(static_cast<int>(r.min.x() * sx), static_cast<int>(r.min.y() * sy)),
                       cv::Point(static_cast<int>(std::ceil(r.max.x() * sx)), static_cast<int>(std::ceil(r.max.y() * sy))));
    gc(box & cv::Rect(0, 0, gc.cols, gc.rows)).setTo(cv::GC_PR_FGD);
    out.source = "rectangle";
    out.box_min = r.min;
    out.box_max = r.max;
  } else {
    // Strokes alone do not start GrabCut well (its background model would learn the flower's
    // colours from everything unmarked), so they constrain the automatic start.
    try {
      automatic_start(small, opt.border, gc, out.box_min, out.box_max);
    } catch (const InputError&) {
      if (strokes || (session && session->rectangle)) throw;
      return centred_box(photo, session, opt);
    }
    out.box_min = Vec2(out.box_min.x() / sx, out.box_min.y() / sy);
    out.box_max = Vec2(out.box_max.x() / sx, out.box_max.y() / sy);
    out.source = strokes ? "strokes" : (session && session->rectangle ? "automatic (the box covers the photo)" : "automatic");
  }
  if (strokes) {
    if (out.source == "rectangle") out.source = "rectangle and strokes";
    const int thick = std::max(1, static_cast<int>(std::lround(3 * sx)));
    auto draw = [&](const std::vector<flower::PhotoStroke>& list, int label, const char* what) {
      for (size_t k = 0; k < list.size(); ++k) {
        std::vector<cv::Point> pts;
        for (const Vec2& p : list[k]) {
          check_point(p, w, h, std::string("session.") + what + "[" + std::to_string(k) + "]");
          pts.emplace_back(static_cast<int>(p.x() * sx), static_cast<int>(p.y() * sy));
        }
        if (pts.size() == 1) pts.push_back(pts[0]);
        cv::polylines(gc, pts, false, cv::Scalar(label), thick);
      }
    };
    draw(session->foreground, cv::GC_FGD, "foreground_strokes");
    draw(session->background, cv::GC_BGD, "background_strokes");
  }
  // GrabCut needs pixels of both kinds to start its colour models.
  if (cv::countNonZero(gc & 1) == 0) throw InputError("photo: GrabCut has no flower pixel to start from (the box or strokes are empty)");
  if (cv::countNonZero((gc & 1) == 0) == 0) throw InputError("photo: GrabCut has no background pixel to start from (the box covers the whole photo)");
  cv::Mat bgd, fgd;
  // GrabCut's k-means draws from OpenCV's random generator (one a thread): seeded, the same photo
  // gives the same mask whatever ran before it.
  cv::setRNGSeed(0x5eed);
  cv::grabCut(small, gc, cv::Rect(), bgd, fgd, opt.iterations, cv::GC_INIT_WITH_MASK);

  cv::Mat big = clean_mask(gc, full.size(), opt.stem_cut);
  if (opt.refine_band > 0 && small.size() != full.size() && cv::countNonZero(big) > 0) big = refine_edges(full, big, opt.refine_band, bgd, fgd);
  out.mask.assign(static_cast<size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    const uchar* row = big.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) out.mask[static_cast<size_t>(y) * w + x] = row[x] ? 1 : 0;
  }
  out.pixels = cv::countNonZero(big);
  if (out.pixels < std::max(16, w * h / 4000)) {
    // The automatic start failed (a flower filling the frame, whose border is more flower than
    // background): a box over the photo's middle 80%, as most photos are framed, before giving up.
    if (out.source == "automatic") {
      return centred_box(photo, session, opt);
    }
    throw InputError("photo: no flower found (the segmentation kept " + std::to_string(out.pixels) + " pixels)");
  }
  return out;
}

namespace {
Segmentation centred_box(const core::Image& photo, const flower::PhotoSession* session, const SegmentOptions& opt) {
  const int w = photo.width, h = photo.height;
  flower::PhotoSession centred = session ? *session : flower::PhotoSession{};
  centred.width = w;
  centred.height = h;
  centred.rectangle = flower::PixelRect{Vec2(0.1 * w, 0.1 * h), Vec2(0.9 * w, 0.9 * h)};
  Segmentation s = segment_flower(photo, &centred, opt);
  if (!stands_out(photo, s, 12.0)) throw InputError("photo: no flower found (nothing in it stands out from its background)");
  s.source = "automatic (a centred box)";
  return s;
}
}  // namespace

BackgroundColour background_colour(const core::Image& photo, const Segmentation& s) {
  BackgroundColour b;
  if (s.width != photo.width || s.height != photo.height) return b;
  std::vector<double> channel[3], distance;
  // Every third pixel: the medians of a megapixel photo's background in a few milliseconds.
  for (size_t i = 0; i < s.mask.size(); i += 3)
    if (!s.mask[i])
      for (int c = 0; c < 3; ++c) channel[c].push_back(photo.rgba[4 * i + static_cast<size_t>(c)]);
  if (channel[0].empty()) return b;
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  for (int c = 0; c < 3; ++c) b.colour[c] = median(channel[c]);
  for (size_t i = 0; i < s.mask.size(); i += 3)
    if (!s.mask[i]) distance.push_back((core::Vec3(photo.rgba[4 * i], photo.rgba[4 * i + 1], photo.rgba[4 * i + 2]) - b.colour).norm());
  b.spread = std::max(median(distance), 1.0);
  return b;
}

core::Image fill_background(const core::Image& photo, const Segmentation& s) {
  if (photo.width != s.width || photo.height != s.height) throw InputError("fill_background: the segmentation is not the photo's size");
  cv::Mat outside(s.height, s.width, CV_8UC1);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) outside.at<uchar>(y, x) = s.at(x, y) ? 0 : 255;
  if (s.pixels == 0) return photo;
  cv::Mat dist, labels;
  cv::distanceTransform(outside, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Labels number the flower's pixels; each background pixel holds its nearest one's.
  std::vector<const uint8_t*> source(static_cast<size_t>(s.pixels) + 2, nullptr);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (s.at(x, y)) source[static_cast<size_t>(labels.at<int>(y, x))] = photo.pixel(x, y);
  core::Image out = photo;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      if (s.at(x, y)) continue;
      const size_t l = static_cast<size_t>(labels.at<int>(y, x));
      if (l < source.size() && source[l]) std::copy(source[l], source[l] + 3, out.pixel(x, y));
    }
  return out;
}

core::Image mask_image(const Segmentation& s) {
  core::Image im(s.width, s.height, core::Vec4(0, 0, 0, 1));
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (s.at(x, y)) {
        uint8_t* p = im.pixel(x, y);
        p[0] = p[1] = p[2] = 255;
      }
  return im;
}

}  // namespace anthesis::photo
