#pragma once
/// Private to src/photo (its .cpp files only, so OpenCV stays out of the public headers): the
/// project's images and masks as OpenCV matrices and back.
#include <opencv2/core.hpp>

#include "core/image.h"

namespace anthesis::photo {

/// The photo's RGB as an 8-bit 3-channel matrix (R, G, B order), alpha dropped.
cv::Mat to_rgb_mat(const core::Image& image);

/// The largest 8-connected piece of a binary 8-bit mask (non-zero is on), its holes filled, as
/// 0/255; all zero when the mask is.
cv::Mat largest_filled(const cv::Mat& mask);

}  // namespace anthesis::photo
