// A PNG's image data inflated before stb decodes it, to the size its header allows and no
// further: stb grows its buffer for whatever a corrupt deflate stream asks (fuzzing found 79
// bytes of 7 x 5 PNG that made it allocate 1 GiB).
#include <zlib.h>

#include <cstring>

#include "core/error.h"
#include "core/image.h"

namespace anthesis::core {
namespace {

uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

}  // namespace

void check_png_inflation(const std::vector<uint8_t>& bytes, const std::string& what) {
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0) return;  // not a PNG
  uint64_t width = 0, height = 0, bits_per_pixel = 0;
  bool interlaced = false, ended = false;
  std::vector<uint8_t> idat;
  for (size_t at = 8; at + 12 <= bytes.size();) {
    const uint64_t length = be32(&bytes[at]);
    if (length > bytes.size() - at - 12) throw FormatError(what + ": a PNG chunk runs past the end of the file");
    const uint8_t* type = &bytes[at + 4];
    const uint8_t* data = &bytes[at + 8];
    if (std::memcmp(type, "IHDR", 4) == 0 && length >= 13) {
      width = be32(data);
      height = be32(data + 4);
      const int depth = data[8], colour = data[9];
      const int channels = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
      bits_per_pixel = static_cast<uint64_t>(depth) * channels;
      interlaced = data[12] != 0;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      idat.insert(idat.end(), data, data + length);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      ended = true;
      break;
    }
    at += 12 + length;
  }
  // stb reads a chunk cut short past its end (fuzzing: a 42-byte file asked 1 GiB).
  if (!ended) throw FormatError(what + ": the PNG ends before its IEND chunk (truncated)");
  if (width == 0 || height == 0 || idat.empty()) return;  // stb reports what is missing
  // Each row is a filter byte and its pixels; the seven passes of an interlaced image add at
  // most a filter byte and a partial byte to each of their rows.
  const uint64_t rows = (width * bits_per_pixel + 7) / 8 + 1;
  const uint64_t allowed = height * rows + (interlaced ? 15 * (height + 8) : 0);
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw FormatError(what + ": cannot inflate its PNG data");
  z.next_in = idat.data();
  z.avail_in = static_cast<uInt>(idat.size());
  std::vector<uint8_t> out(1 << 16);
  uint64_t total = 0;
  int r = Z_OK;
  while (r == Z_OK) {
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    r = inflate(&z, Z_NO_FLUSH);
    total += out.size() - z.avail_out;
    if (total > allowed) break;
  }
  inflateEnd(&z);
  if (total > allowed) {
    throw FormatError(what + ": its PNG data inflates past the " + std::to_string(allowed) + " bytes of its " + std::to_string(width) +
                      " x " + std::to_string(height) + " pixels");
  }
}

}  // namespace anthesis::core
