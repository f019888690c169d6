#include "photo/opencv_bridge.h"

#include <opencv2/imgproc.hpp>

namespace anthesis::photo {

cv::Mat to_rgb_mat(const core::Image& image) {
  cv::Mat m(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    auto* row = m.ptr<cv::Vec3b>(y);
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      row[x] = cv::Vec3b(p[0], p[1], p[2]);
    }
  }
  return m;
}

cv::Mat largest_filled(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat copy = mask != 0;
  cv::findContours(copy, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8UC1);
  if (contours.empty()) return out;
  size_t best = 0;
  double best_area = -1;
  for (size_t i = 0; i < contours.size(); ++i) {
    // The pixel count of a thin piece can exceed the area its outline encloses, so both count.
    const double a = cv::contourArea(contours[i]) + static_cast<double>(contours[i].size());
    if (a > best_area) best_area = a, best = i;
  }
  cv::drawContours(out, contours, static_cast<int>(best), cv::Scalar(255), cv::FILLED, cv::LINE_8);
  return out;
}

}  // namespace anthesis::photo
