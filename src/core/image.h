#pragma once
/// 8-bit RGBA images (textures, previews) and their PNG/JPEG encoding.
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

namespace anthesis::core {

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
  void set_linear(int x, int y, const Vec3& linear_rgb);
  /// Bilinear sample with wrap-around at texture coordinates (u right, v down), returned as
  /// sRGB in [0,1].
  Vec4 sample(double u, double v) const;
  bool operator==(const Image& o) const { return width == o.width && height == o.height && rgba == o.rgba; }
};

/// PNG bytes of the image.
std::vector<uint8_t> encode_png(const Image& image);
/// Decodes PNG, JPEG, BMP or TGA bytes to RGBA; throws FormatError naming `what`.
Image decode_image(const std::vector<uint8_t>& bytes, const std::string& what = "image");
/// Writes a PNG atomically (temporary file, then rename).
void write_png(const Image& image, const std::string& path);
Image read_image(const std::string& path);

/// sRGB <-> linear transfer functions (IEC 61966-2-1).
double srgb_to_linear(double c);
double linear_to_srgb(double c);

}  // namespace anthesis::core
