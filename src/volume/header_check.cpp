// What a volume file's header claims, checked before ITK parses it: the third-party readers
// trust the counts they read (MetaIO reads NDims numbers for each array field, so a header
// claiming 10^11 dimensions loops for hours).
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/check.h"
#include "core/error.h"
#include "volume/io_detail.h"

namespace anthesis::volume::detail {
namespace {

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t b = 0;
  while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

// A whole number in [lo, hi] written as the value, else FormatError naming the field.
int64_t whole(const std::string& value, const std::string& field, int64_t lo, int64_t hi, const std::string& path) {
  std::istringstream in(value);
  long double x = 0;
  // The range comes first: converting a value outside int64_t (1e30, inf, NaN) is undefined.
  if (!(in >> x) || !(x >= lo && x <= hi) || x != static_cast<long double>(static_cast<int64_t>(x))) {
    throw FormatError(path + ": MetaImage " + field + " = '" + value.substr(0, 40) + "' is not a whole number in [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int64_t>(x);
}

}  // namespace

void check_metaimage_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open");
  std::string line;
  int64_t dims = -1, compressed = -1;
  std::string sizes, data_file;
  // The header is "Key = Value" lines up to ElementDataFile; MetaIO's own limit is 4096 bytes
  // a line, and no header has thousands of lines.
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    // MetaIO reads a key as a C string, so "CompressedDataSize \0\0 = 99999999999" is that key
    // to it (fuzzing: a 100 GB allocation) and not to a string compare: no header has a NUL.
    if (line.find('\0') != std::string::npos)
      throw FormatError(path + ": MetaImage header line " + std::to_string(n + 1) + " holds a NUL byte");
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = core::lower_case(trim(line.substr(0, eq))), value = trim(line.substr(eq + 1));
    if (key == "ndims") dims = whole(value, "NDims", 1, 4, path);
    if (key == "dimsize") sizes = value;
    if (key == "elementnumberofchannels") (void)whole(value, "ElementNumberOfChannels", 1, 64, path);
    if (key == "compresseddatasize") compressed = whole(value, "CompressedDataSize", 0, int64_t{1} << 40, path);
    if (key == "elementdatafile") {
      data_file = value;
      break;
    }
  }
  if (dims < 0) throw FormatError(path + ": MetaImage header without NDims");
  std::istringstream s(sizes);
  std::string word;
  int64_t voxels = 1;
  for (int64_t d = 0; d < dims; ++d) {
    if (!(s >> word)) throw FormatError(path + ": MetaImage DimSize gives fewer than NDims = " + std::to_string(dims) + " sizes");
    const int64_t n = whole(word, "DimSize", 1, kMaxVoxels, path);
    if (voxels > kMaxVoxels / n) throw InputError(path + ": the volume is larger than the 2^31 voxels Anthesis accepts");
    voxels *= n;
  }
  // LOCAL or one file beside the header: MetaIO misreads a name it cannot open (fuzzing: a
  // heap overflow), and lists and numbered patterns of slices are not read here.
  std::string kind;
  {
    namespace fs = std::filesystem;
    if (data_file.empty()) throw FormatError(path + ": MetaImage header without ElementDataFile");
    kind = core::lower_case(data_file);
    if (kind == "list" || kind.rfind("list ", 0) == 0 || data_file.find('%') != std::string::npos)
      throw FormatError(path + ": MetaImage ElementDataFile '" + data_file.substr(0, 40) + "': lists and patterns of files are not read");
    std::error_code ec;
    if (kind != "local" && !fs::is_regular_file(fs::path(path).parent_path() / data_file, ec))
      throw FormatError(path + ": MetaImage data file '" + data_file.substr(0, 80) + "' not found beside the header");
  }
  // MetaIO allocates the compressed size it is told: no more than the file holding the data.
  if (compressed >= 0) {
    namespace fs = std::filesystem;
    const fs::path data = kind == "local" ? fs::path(path) : fs::path(path).parent_path() / data_file;
    std::error_code ec;
    const auto have = fs::file_size(data, ec);
    if (ec || static_cast<uint64_t>(compressed) > have)
      throw FormatError(path + ": MetaImage CompressedDataSize = " + std::to_string(compressed) + " is more than the " +
                        (ec ? std::string("missing") : std::to_string(have) + "-byte") + " data file holds");
  }
}

void check_nifti_header(const std::string& path) {
  // gzread reads a .nii.gz and a plain .nii alike.
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw IoError(path + ": cannot open");
  std::array<uint8_t, 348> h{};
  const int got = gzread(f, h.data(), static_cast<unsigned>(h.size()));
  gzclose(f);
  if (got < static_cast<int>(h.size())) throw FormatError(path + ": shorter than a NIfTI-1 header (348 bytes)");
  // nifti's own rule for the byte order: dim[0] is 0-7 in the file's order.
  int16_t d0 = 0;
  std::memcpy(&d0, h.data() + 40, 2);
  const bool swapped = d0 < 0 || d0 > 7;
  auto i32 = [&](size_t at) {
    uint32_t u;
    std::memcpy(&u, h.data() + at, 4);
    return static_cast<int32_t>(swapped ? __builtin_bswap32(u) : u);
  };
  auto i16 = [&](size_t at) {
    uint16_t u;
    std::memcpy(&u, h.data() + at, 2);
    return static_cast<int16_t>(swapped ? __builtin_bswap16(u) : u);
  };
  auto f32 = [&](size_t at) {
    uint32_t u;
    std::memcpy(&u, h.data() + at, 4);
    return std::bit_cast<float>(swapped ? __builtin_bswap32(u) : u);
  };
  if (i32(0) == 540) return;  // NIfTI-2: ITK says what it makes of it
  // ITK builds the orientation from pixdim, the quaternion and offsets, or the sform rows, and
  // normalises its columns by the voxel sizes; vnl aborts the process on a non-finite matrix. So
  // every such number must be finite and of a size a scanner writes, a voxel size zero (read as
  // 1) or above 1e-20, and an sform's columns not zero.
  auto check = [&](size_t at, int count, float limit, const char* field) {
    for (int n = 0; n < count; ++n) {
      const float x = f32(at + 4 * static_cast<size_t>(n));
      if (!std::isfinite(x) || std::abs(x) > limit)
        throw FormatError(path + ": NIfTI header field " + field + "[" + std::to_string(n) + "] = " +
                          (std::isfinite(x) ? std::to_string(x) : std::string("a non-finite number")) + " is outside what a volume holds");
    }
  };
  check(76, 8, 1e6f, "pixdim");
  for (int n = 1; n <= 3; ++n) {
    const float x = std::abs(f32(76 + 4 * static_cast<size_t>(n)));
    if (x != 0 && x < 1e-20f) throw FormatError(path + ": NIfTI voxel size pixdim[" + std::to_string(n) + "] is too small to be one");
  }
  check(256, 3, 1.001f, "quatern");
  check(268, 3, 1e9f, "qoffset");
  check(280, 12, 1e9f, "srow");
  if (i16(254) > 0) {
    for (int c = 0; c < 3; ++c) {
      double norm = 0;
      for (int r = 0; r < 3; ++r) norm += std::pow(f32(280 + 16 * static_cast<size_t>(r) + 4 * static_cast<size_t>(c)), 2);
      if (std::sqrt(norm) < 1e-20) throw FormatError(path + ": NIfTI sform column " + std::to_string(c) + " is zero");
    }
  }
}

}  // namespace anthesis::volume::detail
