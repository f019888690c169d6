#pragma once
/// 8-bit RGBA images (textures, previews) and their PNG/JPEG encoding.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

namespace anthesis::core {

namespace detail {
/// 8-bit sRGB of linear values at 16384 steps: a step moves the result by at most 0.1 of a
/// byte, so the table's byte is the exactly rounded one except within 0.1 of a half.
struct Srgb8Table {
  static constexpr int kSteps = 16383;
  std::array<uint8_t, kSteps + 1> v{};
  Srgb8Table();
};
extern const Srgb8Table kSrgb8;
}  // namespace detail

/// Row-major, top row first, 4 bytes a pixel (sRGB colour, linear alpha).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;

  Image() = default;
  Image(int w, int h, const Vec4& fill = Vec4(0, 0, 0, 0));  ///< fill in [0,1] sRGB
  bool empty() const { return width == 0 || height == 0; }
  uint8_t* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const uint8_t* pixel(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  void set(int x, int y, const Vec4& srgba);  ///< components in [0,1], clamped
  /// An opaque pixel from linear RGB in [0,1] (clamped), encoded to sRGB by a table.
  void set_linear(int x, int y, const Vec3& linear_rgb) {
    uint8_t* p = pixel(x, y);
    for (int k = 0; k < 3; ++k) {
      const double v = linear_rgb[k] > 0.0 ? std::min(linear_rgb[k], 1.0) : 0.0;  // NaN goes to 0
      p[k] = detail::kSrgb8.v[static_cast<size_t>(v * detail::Srgb8Table::kSteps + 0.5)];
    }
    p[3] = 255;
  }
  /// Bilinear sample with wrap-around at texture coordinates (u right, v down), returned as
  /// sRGB in [0,1].
  Vec4 sample(double u, double v) const;
  bool operator==(const Image& o) const { return width == o.width && height == o.height && rgba == o.rgba; }
};

/// The image at half its size (rounded up): each pixel the mean of a 2 x 2 block, colour
/// averaged in linear light weighted by alpha (so cut-away texels do not darken edges), alpha
/// plainly. Textures of coarser levels of detail.
Image halved(const Image& image);

/// PNG bytes of the image.
std::vector<uint8_t> encode_png(const Image& image);
/// Throws FormatError when PNG bytes' image data inflates past the size their header gives
/// (a deflate stream can ask for any amount); does nothing for other formats.
void check_png_inflation(const std::vector<uint8_t>& bytes, const std::string& what);
/// The most pixels decode_image reads (2^27: 16k x 8k, 512 MiB as RGBA).
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 27;
/// Decodes PNG, JPEG, BMP or TGA bytes to RGBA; throws FormatError naming `what`, also for an
/// image claiming more than kMaxImagePixels (checked before anything is decoded).
Image decode_image(const std::vector<uint8_t>& bytes, const std::string& what = "image");
/// Writes a PNG atomically (temporary file, then rename).
void write_png(const Image& image, const std::string& path);
Image read_image(const std::string& path);

/// The image's mean colour weighted by alpha, in [0,1]: of the sRGB values, or with `linear`
/// of the linear ones. White for an image without an opaque pixel. What a texture looks like
/// from afar: a print colour, a background to stand out on.
Vec3 mean_color(const Image& image, bool linear = false);

/// sRGB <-> linear transfer functions (IEC 61966-2-1).
double srgb_to_linear(double c);
double linear_to_srgb(double c);

}  // namespace anthesis::core
