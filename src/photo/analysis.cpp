// Segmentation, partition and cone in one call, with their JSON and their drawing.
#include "photo/analysis.h"

#include <chrono>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "photo/opencv_bridge.h"

namespace anthesis::photo {

Analysis analyse_photo(const core::Image& photo, const flower::PhotoSession* session, const AnalysisOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  Analysis a;
  a.segmentation = segment_flower(photo, session, opt.segment);
  const auto segmented = std::chrono::steady_clock::now();
  a.segment_seconds = std::chrono::duration<double>(segmented - start).count();
  std::optional<Vec2> centre;
  if (session && session->width > 0) centre = session->centre;
  a.partition = partition_petals(photo, a.segmentation, centre, opt.partition);
  a.partition_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - segmented).count();
  std::vector<Vec2> tips;
  for (const PetalContour& p : a.partition.petals) tips.push_back(p.tip);
  ConeOptions co = opt.cone;
  if (session) co.flip_tilt = session->flip_tilt;
  if (tips.size() >= 4) {
    a.cone = fit_cone(tips, a.partition.centre, co);
  } else {
    a.cone_error = std::to_string(tips.size()) + " petals found on the silhouette; the cone needs at least 4 tips (Sec. 4.1)";
  }
  a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return a;
}

namespace {
nlohmann::json pt(const Vec2& p) { return {p.x(), p.y()}; }
nlohmann::json pts(const std::vector<Vec2>& v, int stride) {
  nlohmann::json j = nlohmann::json::array();
  for (size_t i = 0; i < v.size(); i += static_cast<size_t>(std::max(1, stride))) j.push_back(pt(v[i]));
  return j;
}
}  // namespace

std::string analysis_json(const Analysis& a, int stride) {
  nlohmann::json j;
  j["format"] = "anthesis-photo-analysis";
  j["version"] = 1;
  const Segmentation& s = a.segmentation;
  j["segmentation"] = {{"width", s.width}, {"height", s.height}, {"pixels", s.pixels}, {"source", s.source},
                       {"box", {pt(s.box_min), pt(s.box_max)}}, {"scale", s.scale}};
  j["centre"] = pt(a.partition.centre);
  j["centre_found"] = a.partition.centre_found;
  nlohmann::json valleys = nlohmann::json::array();
  for (int v : a.partition.valleys) valleys.push_back(pt(a.partition.silhouette[static_cast<size_t>(v)]));
  j["valleys"] = valleys;
  nlohmann::json petals = nlohmann::json::array();
  for (const PetalContour& p : a.partition.petals)
    petals.push_back({{"tip", pt(p.tip)}, {"area", p.area}, {"contour", pts(p.contour, stride)}});
  j["petals"] = petals;
  if (a.cone) {
    const Cone& c = *a.cone;
    j["cone"] = {{"apex", pt(c.apex)},
                 {"ellipse_centre", pt(c.ellipse_centre)},
                 {"major", c.major},
                 {"minor", c.minor},
                 {"minor_direction", pt(c.minor_direction)},
                 {"axis", {c.axis.x(), c.axis.y(), c.axis.z()}},
                 {"tilt_degrees", c.tilt},
                 {"axis_uncertainty_degrees", c.axis_uncertainty},
                 {"rms_pixels", c.rms},
                 {"tips", c.tips},
                 {"converged", c.converged}};
  } else {
    j["cone"] = nullptr;
    j["cone_error"] = a.cone_error;
  }
  j["seconds"] = a.seconds;
  j["segment_seconds"] = a.segment_seconds;
  j["partition_seconds"] = a.partition_seconds;
  return j.dump(1);
}

core::Image draw_analysis(const core::Image& photo, const Analysis& a, const std::vector<std::vector<Vec2>>& fitted) {
  cv::Mat m = to_rgb_mat(photo);
  const double scale = std::max(1.0, std::max(photo.width, photo.height) / 600.0);
  const int thin = std::max(1, static_cast<int>(std::lround(scale)));
  auto p = [](const Vec2& v) { return cv::Point(static_cast<int>(std::lround(v.x() - 0.5)), static_cast<int>(std::lround(v.y() - 0.5))); };
  auto line = [&](const std::vector<Vec2>& v, bool closed, const cv::Scalar& c, int t) {
    std::vector<cv::Point> q;
    for (const Vec2& x : v) q.push_back(p(x));
    if (q.size() >= 2) cv::polylines(m, q, closed, c, t, cv::LINE_AA);
  };
  line(a.partition.silhouette, true, cv::Scalar(40, 40, 40), thin);
  for (const auto& t : a.partition.traces) line(t, false, cv::Scalar(255, 210, 0), thin);
  for (int v : a.partition.valleys) cv::circle(m, p(a.partition.silhouette[static_cast<size_t>(v)]), 3 * thin, cv::Scalar(255, 210, 0), cv::FILLED, cv::LINE_AA);
  if (a.cone) {
    line(cone_ellipse(*a.cone, 128), true, cv::Scalar(30, 90, 255), thin);
    cv::line(m, p(a.cone->apex), p(a.cone->ellipse_centre), cv::Scalar(255, 140, 0), thin, cv::LINE_AA);
  }
  for (const auto& f : fitted) line(f, true, cv::Scalar(255, 255, 255), thin);
  for (const PetalContour& pc : a.partition.petals) cv::circle(m, p(pc.tip), 4 * thin, cv::Scalar(0, 200, 60), cv::FILLED, cv::LINE_AA);
  cv::circle(m, p(a.partition.centre), 5 * thin, cv::Scalar(230, 20, 20), cv::FILLED, cv::LINE_AA);
  core::Image out(photo.width, photo.height);
  for (int y = 0; y < photo.height; ++y)
    for (int x = 0; x < photo.width; ++x) {
      const cv::Vec3b c = m.at<cv::Vec3b>(y, x);
      uint8_t* d = out.pixel(x, y);
      d[0] = c[0], d[1] = c[1], d[2] = c[2], d[3] = 255;
    }
  return out;
}

}  // namespace anthesis::photo
