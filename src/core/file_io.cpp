#include "core/file_io.h"

#include "core/check.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace anthesis::core {

std::vector<uint8_t> read_file(const std::string& path, uint64_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError(path + ": cannot read its size");
  if (static_cast<uint64_t>(size) > max_bytes)
    throw InputError(path + ": " + std::to_string(size) + " bytes is more than the limit of " + std::to_string(max_bytes));
  in.seekg(0, std::ios::beg);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) throw IoError(path + ": read failed");
  return bytes;
}

std::string read_text_file(const std::string& path) {
  const std::vector<uint8_t> b = read_file(path);
  return std::string(b.begin(), b.end());
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError(path + ": cannot write (" + std::strerror(errno) + ")");
  const bool ok = (size == 0 || std::fwrite(data, 1, size, f) == size) && std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(tmp.c_str());
    throw IoError(path + ": write failed (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot move the finished file into place (" + why + ")");
  }
}

void write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  write_file_atomic(path, bytes.data(), bytes.size());
}

void write_file_atomic(const std::string& path, std::string_view text) {
  write_file_atomic(path, text.data(), text.size());
}

std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  return lower_case(ext);
}

void write_folder_atomic(const std::string& path, const std::function<void(const std::string&)>& write, bool replace) {
  namespace fs = std::filesystem;
  fs::path target(path);
  if (target.filename().empty()) target = target.parent_path();  // "out/" names the folder "out"
  if (fs::exists(target) && !fs::is_directory(target)) throw IoError(path + ": exists and is not a folder");
  if (!replace && fs::exists(target) && !fs::is_empty(target)) throw IoError(path + ": the output folder exists and is not empty");
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(parent)) throw IoError(path + ": folder '" + parent.string() + "' does not exist");
  static int counter = 0;
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const fs::path staging = parent / ("." + target.filename().string() + ".tmp-" + tag);
  const fs::path old = parent / ("." + target.filename().string() + ".old-" + tag);
  std::error_code ec;
  if (!fs::create_directory(staging, ec)) throw IoError(path + ": cannot write in " + parent.string());
  try {
    write(staging.string());
    if (fs::exists(target)) fs::rename(target, old);
    fs::rename(staging, target);
  } catch (...) {
    fs::remove_all(staging, ec);
    if (!fs::exists(target) && fs::exists(old)) fs::rename(old, target, ec);
    throw;
  }
  fs::remove_all(old, ec);
}

}  // namespace anthesis::core
