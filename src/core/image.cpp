#include "core/image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/file_io.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

namespace anthesis::core {

Image::Image(int w, int h, const Vec4& fill) : width(w), height(h) {
  if (w < 0 || h < 0 || static_cast<long long>(w) * h > (1LL << 28))
    throw InputError("image: size " + std::to_string(w) + " x " + std::to_string(h) + " is invalid or too large");
  rgba.resize(static_cast<size_t>(w) * h * 4);
  if (rgba.empty()) return;
  set(0, 0, fill);
  for (size_t i = 4; i < rgba.size(); ++i) rgba[i] = rgba[i - 4];
}

void Image::set(int x, int y, const Vec4& c) {
  uint8_t* p = pixel(x, y);
  for (int k = 0; k < 4; ++k) p[k] = static_cast<uint8_t>(std::clamp(c[k], 0.0, 1.0) * 255.0 + 0.5);  // round half up
}

namespace detail {
Srgb8Table::Srgb8Table() {
  for (int i = 0; i <= kSteps; ++i) {
    const double x = static_cast<double>(i) / kSteps;
    const double f = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    v[i] = static_cast<uint8_t>(std::clamp(f, 0.0, 1.0) * 255.0 + 0.5);
  }
}
const Srgb8Table kSrgb8;
}  // namespace detail

Vec4 Image::sample(double u, double v) const {
  if (empty()) return Vec4::Ones();
  const double x = u * width - 0.5, y = v * height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  auto wrap = [](long long i, int n) { return static_cast<int>(((i % n) + n) % n); };
  const int x0 = wrap(static_cast<long long>(fx), width), x1 = wrap(static_cast<long long>(fx) + 1, width);
  const int y0 = wrap(static_cast<long long>(fy), height), y1 = wrap(static_cast<long long>(fy) + 1, height);
  Vec4 out;
  for (int k = 0; k < 4; ++k) {
    const double a = pixel(x0, y0)[k] * (1 - tx) + pixel(x1, y0)[k] * tx;
    const double b = pixel(x0, y1)[k] * (1 - tx) + pixel(x1, y1)[k] * tx;
    out[k] = (a * (1 - ty) + b * ty) / 255.0;
  }
  return out;
}

std::vector<uint8_t> encode_png(const Image& image) {
  if (image.empty()) throw InputError("png: cannot encode an empty image");
  std::vector<uint8_t> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(ctx);
    const auto* b = static_cast<const uint8_t*>(data);
    v->insert(v->end(), b, b + size);
  };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 4, image.rgba.data(), image.width * 4))
    throw IoError("png: encoding failed");
  return out;
}

Image decode_image(const std::vector<uint8_t>& bytes, const std::string& what) {
  if (bytes.empty()) throw FormatError(what + ": empty image data");
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) throw FormatError(what + ": over 2 GiB of image data");
  int w = 0, h = 0, c = 0;
  // The size a header claims, before stb allocates it: a few bytes of PNG can claim 10^9 pixels.
  if (!stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &c))
    throw FormatError(what + ": cannot decode image (" + stbi_failure_reason() + ")");
  if (w <= 0 || h <= 0 || static_cast<int64_t>(w) * h > kMaxImagePixels)
    throw FormatError(what + ": the image claims " + std::to_string(w) + " x " + std::to_string(h) + " pixels, over the " +
                      std::to_string(kMaxImagePixels) + " Anthesis reads");
  check_png_inflation(bytes, what);
  unsigned char* data = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &c, 4);
  if (!data) throw FormatError(what + ": cannot decode image (" + stbi_failure_reason() + ")");
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.assign(data, data + static_cast<size_t>(w) * h * 4);
  stbi_image_free(data);
  return img;
}

void write_png(const Image& image, const std::string& path) { write_file_atomic(path, encode_png(image)); }

Image read_image(const std::string& path) { return decode_image(read_file(path), path); }

Vec3 mean_color(const Image& image, bool linear) {
  static const std::array<double, 256> to_linear = [] {
    std::array<double, 256> t{};
    for (int i = 0; i < 256; ++i) t[static_cast<size_t>(i)] = srgb_to_linear(i / 255.0);
    return t;
  }();
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (size_t p = 0; p + 3 < image.rgba.size(); p += 4) {
    const double a = image.rgba[p + 3] / 255.0;
    for (int k = 0; k < 3; ++k) sum[k] += a * (linear ? to_linear[image.rgba[p + k]] : image.rgba[p + k] / 255.0);
    weight += a;
  }
  return weight > 0.0 ? Vec3(sum / weight) : Vec3::Ones();
}

double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double linear_to_srgb(double c) {
  // A table of 4096 steps with linear interpolation: within 2e-4 of the exact curve, far below
  // one step of an 8-bit channel, and many times faster than pow (textures and previews call
  // it for every pixel).
  static const std::vector<double> table = [] {
    std::vector<double> t(4097);
    for (int i = 0; i <= 4096; ++i) {
      const double x = i / 4096.0;
      t[i] = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    }
    return t;
  }();
  c = std::clamp(c, 0.0, 1.0);
  if (c <= 0.0031308) return 12.92 * c;
  const double f = c * 4096.0;
  const int i = std::min(static_cast<int>(f), 4095);
  return table[i] + (f - i) * (table[i + 1] - table[i]);
}

Image halved(const Image& image) {
  if (image.empty()) return image;
  Image out((image.width + 1) / 2, (image.height + 1) / 2);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      Vec3 colour = Vec3::Zero();
      double alpha = 0.0, weight = 0.0;
      int n = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int sx = 2 * x + dx, sy = 2 * y + dy;
          if (sx >= image.width || sy >= image.height) continue;
          const uint8_t* p = image.pixel(sx, sy);
          const double a = p[3] / 255.0;
          for (int k = 0; k < 3; ++k) colour[k] += (a + 1e-6) * srgb_to_linear(p[k] / 255.0);
          weight += a + 1e-6;
          alpha += a;
          ++n;
        }
      colour /= weight;
      out.set(x, y, Vec4(linear_to_srgb(colour[0]), linear_to_srgb(colour[1]), linear_to_srgb(colour[2]), alpha / n));
    }
  return out;
}

}  // namespace anthesis::core
