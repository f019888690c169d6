// Each fitted petal's texture over the template's chart: the photo where it shows, its mirror
// image, then inpainting.
#include "photo/petal_texture.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <tbb/parallel_for.h>

#include "core/check.h"
#include "photo/revolution.h"

namespace anthesis::photo {

namespace {

constexpr int kMargin = 2;  // texels round the chart, inpainted, so bilinear filtering at its edge reads the petal
// Texels beyond this many from the chart are not inpainted (they were two thirds of the work) but
// take the petal's mean colour: only coarse mipmap levels read them.
constexpr int kBand = 2;

// The photo's sRGB at a point (pixel centres at x + 0.5), bilinear, clamped to the image.
cv::Vec3b bilinear(const core::Image& im, const Vec2& p) {
  const double x = std::clamp(p.x() - 0.5, 0.0, im.width - 1.0), y = std::clamp(p.y() - 0.5, 0.0, im.height - 1.0);
  const int x0 = std::min(static_cast<int>(x), std::max(im.width - 2, 0)), y0 = std::min(static_cast<int>(y), std::max(im.height - 2, 0));
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = x - x0, fy = y - y0;
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) {
    const double top = (1 - fx) * im.pixel(x0, y0)[k] + fx * im.pixel(x1, y0)[k];
    const double bottom = (1 - fx) * im.pixel(x0, y1)[k] + fx * im.pixel(x1, y1)[k];
    out[k] = static_cast<uint8_t>(std::lround(std::clamp((1 - fy) * top + fy * bottom, 0.0, 255.0)));
  }
  return out;
}

// Which template triangle covers each texel, and where in it (barycentric): the chart is the
// same for every petal, so this is found once.
struct Cover {
  std::vector<int> triangle;  // -1: outside the chart
  std::vector<core::Vec3> weights;
};

Cover cover_chart(const core::TriangleMesh& tmpl, const std::vector<Vec2>& texel_of_vertex, int w, int h) {
  Cover c;
  c.triangle.assign(static_cast<size_t>(w) * h, -1);
  c.weights.assign(c.triangle.size(), core::Vec3::Zero());
  for (size_t t = 0; t < tmpl.triangles.size(); ++t) {
    const auto& tri = tmpl.triangles[t];
    const Vec2 a = texel_of_vertex[static_cast<size_t>(tri[0])], b = texel_of_vertex[static_cast<size_t>(tri[1])],
               d = texel_of_vertex[static_cast<size_t>(tri[2])];
    const double area = (b - a).x() * (d - a).y() - (b - a).y() * (d - a).x();
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), d.x()})))),
              x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), d.x()})))),
              y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), d.y()})))),
              y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), d.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (c.triangle[i] >= 0) continue;
        const Vec2 p(x + 0.5, y + 0.5);
        const double wb = ((p - a).x() * (d - a).y() - (p - a).y() * (d - a).x()) / area;
        const double wd = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / area;
        const double wa = 1.0 - wb - wd;
        if (wa < -1e-9 || wb < -1e-9 || wd < -1e-9) continue;
        c.triangle[i] = static_cast<int>(t);
        c.weights[i] = core::Vec3(wa, wb, wd);
      }
  }
  return c;
}

core::Vec3 rgb_at(const core::Image& photo, size_t i) {
  return core::Vec3(photo.rgba[4 * i], photo.rgba[4 * i + 1], photo.rgba[4 * i + 2]);
}

// A petal's seen region: inside its contour and on the flower (where neighbouring petals do not
// touch, the contour's traced sides enclose some background between them), less its pixels the
// colour of the background (PetalTextureOptions::background_reject).
std::vector<uint8_t> seen_region(const core::Image& photo, const std::vector<uint8_t>* flower, const std::vector<Vec2>& contour,
                                 const BackgroundColour& bg, double reject) {
  std::vector<uint8_t> region = polygon_mask(contour, photo.width, photo.height);
  if (flower == nullptr) return region;
  for (size_t i = 0; i < region.size(); ++i) region[i] = region[i] && (*flower)[i];
  if (bg.spread <= 0 || reject <= 0) return region;
  core::Vec3 mean = core::Vec3::Zero();
  int count = 0;
  for (size_t i = 0; i < region.size(); ++i)
    if (region[i]) mean += rgb_at(photo, i), ++count;
  mean /= std::max(count, 1);
  if ((mean - bg.colour).norm() <= 3.0 * bg.spread) return region;
  for (size_t i = 0; i < region.size(); ++i) {
    if (!region[i]) continue;
    const core::Vec3 c = rgb_at(photo, i);
    if (bg.near(c, reject) && (c - bg.colour).norm() < (c - mean).norm()) region[i] = 0;
  }
  return region;
}

// The texture atlas: the chart's box at `scale` texels a chart unit, with a margin, and which
// template triangle covers each texel.
struct Atlas {
  int w = 0, h = 0;
  Vec2 lo = Vec2::Zero();
  double scale = 1;
  Cover cover;
  std::vector<uint8_t> near;  // 1 on the chart or within kBand texels of it
  Vec2 texel(const Vec2& chart) const { return (chart - lo) * scale + Vec2(kMargin, kMargin); }
  // A texel's mirror across the main axis (the chart's y = 0), or -1 off the atlas.
  int mirror_of(int x, int y) const {
    const Vec2 c = lo + (Vec2(x + 0.5, y + 0.5) - Vec2(kMargin, kMargin)) / scale;
    const Vec2 t = texel(Vec2(c.x(), -c.y()));
    const int mx = static_cast<int>(std::floor(t.x())), my = static_cast<int>(std::floor(t.y()));
    return mx >= 0 && my >= 0 && mx < w && my < h ? my * w + mx : -1;
  }
};

// One petal's texture into out (index k): seen texels, mirrored ones, then inpainting.
void texture_petal(const core::Image& photo, const std::vector<uint8_t>& region, const Vec2& o, const core::TriangleMesh& tmpl,
                   const core::TriangleMesh& petal, const Atlas& at, const PetalTextureOptions& opt, PetalTextures& out, size_t k) {
  const int w = at.w, h = at.h;
  cv::Mat colour(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat unknown(h, w, CV_8UC1, cv::Scalar(255));
  std::vector<uint8_t> source(static_cast<size_t>(w) * h, PetalTextures::margin);
  int covered = 0, seen = 0, mirrored = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (at.cover.triangle[i] < 0) continue;
      ++covered;
      source[i] = PetalTextures::inpainted;
      const auto& tri = tmpl.triangles[static_cast<size_t>(at.cover.triangle[i])];
      const core::Vec3& bw = at.cover.weights[i];
      const Vec3 p = bw[0] * petal.positions[static_cast<size_t>(tri[0])] + bw[1] * petal.positions[static_cast<size_t>(tri[1])] +
                     bw[2] * petal.positions[static_cast<size_t>(tri[2])];
      const Vec2 q = project_to_image(p, o);
      const int px = static_cast<int>(std::floor(q.x())), py = static_cast<int>(std::floor(q.y()));
      if (px < 0 || py < 0 || px >= photo.width || py >= photo.height || !region[static_cast<size_t>(py) * photo.width + px]) continue;
      colour.at<cv::Vec3b>(y, x) = bilinear(photo, q);
      unknown.at<uint8_t>(y, x) = 0;
      source[i] = PetalTextures::from_photo;
      ++seen;
    }
  if (opt.mirror)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (source[i] != PetalTextures::inpainted) continue;
        const int m = at.mirror_of(x, y);
        if (m < 0 || source[static_cast<size_t>(m)] != PetalTextures::from_photo) continue;
        colour.at<cv::Vec3b>(y, x) = colour.at<cv::Vec3b>(m / w, m % w);
        unknown.at<uint8_t>(y, x) = 0;
        source[i] = PetalTextures::from_mirror;
        ++mirrored;
      }
  cv::Mat filled;
  if (seen > 0) {
    // Texels far off the chart: the mean of those seen, and not inpainted.
    cv::Scalar mean = cv::mean(colour, unknown == 0);
    for (size_t i = 0; i < source.size(); ++i)
      if (!at.near[i]) {
        colour.at<cv::Vec3b>(static_cast<int>(i) / w, static_cast<int>(i) % w) =
            cv::Vec3b(cv::saturate_cast<uint8_t>(mean[0]), cv::saturate_cast<uint8_t>(mean[1]), cv::saturate_cast<uint8_t>(mean[2]));
        unknown.data[i] = 0;
      }
    cv::inpaint(colour, unknown, filled, opt.inpaint_radius, cv::INPAINT_TELEA);
  } else {
    // No point of the fitted petal lands in its seen region: the region's mean colour.
    core::Vec3 sum = core::Vec3::Zero();
    int count = 0;
    for (size_t i = 0; i < region.size(); ++i)
      if (region[i]) sum += rgb_at(photo, i), ++count;
    sum /= std::max(count, 1);
    filled = cv::Mat(h, w, CV_8UC3, cv::Scalar(sum.x(), sum.y(), sum.z()));
  }
  auto image = std::make_shared<core::Image>(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec3b c = filled.at<cv::Vec3b>(y, x);
      uint8_t* t = image->pixel(x, y);
      t[0] = c[0], t[1] = c[1], t[2] = c[2], t[3] = 255;
    }
  out.textures[k] = std::move(image);
  out.sources[k] = std::move(source);
  out.seen[k] = covered ? static_cast<double>(seen) / covered : 0.0;
  out.mirrored[k] = covered ? static_cast<double>(mirrored) / covered : 0.0;
}

}  // namespace

PetalTextures texture_petals(const core::Image& photo, const Segmentation& segmentation, const BackgroundColour& bg, const Partition& partition,
                             const PetalMeshFit& fit, const PetalTextureOptions& opt) {
  core::require_range("texture.texels_per_pixel", opt.texels_per_pixel, 0.05, 8.0);
  core::require_range("texture.max_side", opt.max_side, 8, 4096);
  core::require_range("texture.inpaint_radius", opt.inpaint_radius, 0.5, 50.0);
  core::require_range("texture.background_reject", opt.background_reject, 0.0, 10.0);
  PetalTextures out;
  const std::vector<Vec2>& chart = fit.template_chart;
  if (chart.empty() || photo.empty()) return out;
  // The chart's box, at texels_per_pixel (the chart is in the photo's pixels), the longer side
  // at most max_side, with a margin.
  Atlas at;
  Vec2 hi = chart[0];
  at.lo = chart[0];
  for (const Vec2& c : chart) at.lo = at.lo.cwiseMin(c), hi = hi.cwiseMax(c);
  const Vec2 extent = (hi - at.lo).cwiseMax(Vec2(1e-9, 1e-9));
  at.scale = std::min(opt.texels_per_pixel, (opt.max_side - 2.0 * kMargin) / extent.maxCoeff());
  at.w = out.width = std::max(8, static_cast<int>(std::ceil(extent.x() * at.scale)) + 2 * kMargin);
  at.h = out.height = std::max(8, static_cast<int>(std::ceil(extent.y() * at.scale)) + 2 * kMargin);
  std::vector<Vec2> texel_of_vertex;  // texel coordinates (pixel centres at +0.5)
  for (const Vec2& c : chart) {
    texel_of_vertex.push_back(at.texel(c));
    out.uvs.emplace_back(texel_of_vertex.back().x() / at.w, texel_of_vertex.back().y() / at.h);
  }
  at.cover = cover_chart(fit.template_mesh, texel_of_vertex, at.w, at.h);
  {
    cv::Mat on(at.h, at.w, CV_8UC1);
    for (int i = 0; i < at.w * at.h; ++i) on.data[i] = at.cover.triangle[static_cast<size_t>(i)] >= 0 ? 1 : 0;
    cv::dilate(on, on, cv::Mat(), cv::Point(-1, -1), kBand);
    at.near.assign(on.data, on.data + static_cast<size_t>(at.w) * at.h);
  }
  const std::vector<uint8_t>* flower =
      segmentation.width == photo.width && segmentation.height == photo.height && !segmentation.mask.empty() ? &segmentation.mask : nullptr;
  const size_t n = std::min(fit.petals.size(), partition.petals.size());
  out.textures.assign(n, nullptr);
  out.seen.assign(n, 0.0);
  out.mirrored.assign(n, 0.0);
  out.sources.assign(n, {});
  // The petals in parallel: each writes its own slots, so the bytes do not depend on the threads.
  tbb::parallel_for(size_t{0}, n, [&](size_t k) {
    const core::TriangleMesh& petal = fit.petals[k];
    if (petal.empty() || petal.positions.size() != chart.size()) return;
    const std::vector<uint8_t> region = seen_region(photo, flower, partition.petals[k].contour, bg, opt.background_reject);
    texture_petal(photo, region, partition.centre, fit.template_mesh, petal, at, opt, out, k);
  });
  return out;
}

}  // namespace anthesis::photo
