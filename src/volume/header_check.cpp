// What a volume file's header claims, checked before ITK parses it: the third-party readers
// trust the counts they read (MetaIO reads NDims numbers for each array field, so a header
// claiming 10^11 dimensions loops for hours).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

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

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A whole number in [lo, hi] written as the value, else FormatError naming the field.
int64_t whole(const std::string& value, const std::string& field, int64_t lo, int64_t hi, const std::string& path) {
  std::istringstream in(value);
  long double x = 0;
  if (!(in >> x) || x != static_cast<long double>(static_cast<int64_t>(x)) || x < lo || x > hi) {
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
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = lower(trim(line.substr(0, eq))), value = trim(line.substr(eq + 1));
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
  // MetaIO allocates the compressed size it is told: no more than the file holding the data.
  if (compressed >= 0) {
    namespace fs = std::filesystem;
    const fs::path data = lower(data_file) == "local" ? fs::path(path) : fs::path(path).parent_path() / data_file;
    std::error_code ec;
    const auto have = fs::file_size(data, ec);
    if (ec || static_cast<uint64_t>(compressed) > have)
      throw FormatError(path + ": MetaImage CompressedDataSize = " + std::to_string(compressed) + " is more than the " +
                        (ec ? std::string("missing") : std::to_string(have) + "-byte") + " data file holds");
  }
}

}  // namespace anthesis::volume::detail
