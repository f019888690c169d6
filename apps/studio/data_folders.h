#pragma once
/// The folders the studio may read (given with --data) and the upload area it owns: every
/// path a request names is resolved inside one of them, or refused. A request path is
/// "LABEL/relative/path", LABEL a folder's name (uploads: "uploads"); absolute paths, "..",
/// NUL bytes and backslashes are refused, and symbolic links are followed before the check,
/// so a link that leads out of its folder is refused too.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace anthesis::studio {

/// A path the studio will not serve: `status` is the HTTP answer (400 malformed, 403 outside
/// the folders, 404 missing).
class Refused : public std::runtime_error {
 public:
  Refused(int status, const std::string& what) : std::runtime_error(what), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

struct DataFolder {
  std::string label;            ///< the first part of a request path
  std::filesystem::path root;   ///< canonical
  bool writable = false;        ///< the upload area only
};

struct FileEntry {
  std::string name;
  bool folder = false;
  uint64_t bytes = 0;
};

class DataFolders {
 public:
  /// Each of `roots` must be an existing folder; `uploads` is made when missing. Throws
  /// std::invalid_argument naming a root that is not a folder.
  DataFolders(const std::vector<std::string>& roots, const std::string& uploads);

  const std::vector<DataFolder>& folders() const { return folders_; }
  /// The canonical path of an existing file or folder inside a folder; throws Refused.
  std::filesystem::path resolve(std::string_view request_path) const;
  /// Where a new file of the upload area goes: `name` is one plain file name (no folders).
  std::filesystem::path upload_path(std::string_view name) const;
  /// The entries of a folder a request path names ("" lists the folders themselves), sorted.
  std::vector<FileEntry> list(std::string_view request_path) const;

 private:
  std::vector<DataFolder> folders_;
  /// The folder of `label`, and the relative part checked for its form; throws Refused.
  const DataFolder& split(std::string_view request_path, std::filesystem::path& relative) const;
};

/// True when `path` is `root` or inside it (both canonical), compared part by part.
bool is_inside(const std::filesystem::path& path, const std::filesystem::path& root);

}  // namespace anthesis::studio
