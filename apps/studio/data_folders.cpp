#include "data_folders.h"

#include <algorithm>
#include <map>

namespace anthesis::studio {
namespace fs = std::filesystem;

namespace {

/// A label unique among `taken`: the folder's name, then name-2, name-3, ...
std::string unique_label(const fs::path& root, const std::map<std::string, int>& taken) {
  std::string base = root.filename().string();
  if (base.empty()) base = "data";
  std::string label = base;
  for (int k = 2; taken.count(label); ++k) label = base + "-" + std::to_string(k);
  return label;
}

/// Refuses what no request path may hold: NUL, backslash, an empty, "." or ".." part.
void check_form(std::string_view p) {
  if (p.size() > 4096) throw Refused(400, "the path is longer than 4096 characters");
  if (p.find('\0') != std::string_view::npos) throw Refused(400, "the path holds a NUL byte");
  if (p.find('\\') != std::string_view::npos) throw Refused(400, "the path holds a backslash");
  if (!p.empty() && p.front() == '/') throw Refused(403, "absolute paths are not served; name a path inside a data folder");
  size_t b = 0;
  while (b <= p.size()) {
    const size_t e = std::min(p.find('/', b), p.size());
    const std::string_view part = p.substr(b, e - b);
    if (part == "..") throw Refused(403, "'..' is not served: name a path inside a data folder");
    if (part.empty() && e != p.size()) throw Refused(400, "the path has an empty part");
    if (part == ".") throw Refused(400, "the path has a '.' part");
    b = e + 1;
  }
}

}  // namespace

bool is_inside(const fs::path& path, const fs::path& root) {
  auto r = root.begin(), p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

DataFolders::DataFolders(const std::vector<std::string>& roots, const std::string& uploads) {
  std::map<std::string, int> taken{{"uploads", 1}};
  for (const std::string& r : roots) {
    std::error_code ec;
    if (!fs::is_directory(r, ec)) throw std::invalid_argument("--data " + r + ": not a folder");
    const fs::path root = fs::canonical(r);
    const std::string label = unique_label(root, taken);
    taken[label] = 1;
    folders_.push_back({label, root, false});
  }
  fs::create_directories(uploads);
  folders_.push_back({"uploads", fs::canonical(uploads), true});
}

const DataFolder& DataFolders::split(std::string_view request_path, fs::path& relative) const {
  check_form(request_path);
  const size_t slash = request_path.find('/');
  const std::string label(request_path.substr(0, slash));
  const auto it = std::find_if(folders_.begin(), folders_.end(), [&](const DataFolder& f) { return f.label == label; });
  if (it == folders_.end()) throw Refused(404, "no data folder is called '" + label.substr(0, 80) + "'");
  relative = slash == std::string_view::npos ? fs::path() : fs::path(std::string(request_path.substr(slash + 1)));
  return *it;
}

fs::path DataFolders::resolve(std::string_view request_path) const {
  fs::path relative;
  const DataFolder& f = split(request_path, relative);
  std::error_code ec;
  const fs::path p = fs::canonical(f.root / relative, ec);  // follows every link
  if (ec) throw Refused(404, std::string(request_path.substr(0, 200)) + ": not found");
  if (!is_inside(p, f.root)) throw Refused(403, std::string(request_path.substr(0, 200)) + ": leads out of its data folder");
  return p;
}

fs::path DataFolders::upload_path(std::string_view name) const {
  check_form(name);
  if (name.empty() || name.find('/') != std::string_view::npos || name.size() > 200)
    throw Refused(400, "an upload is named by one plain file name of at most 200 characters");
  const fs::path p = folders_.back().root / std::string(name);
  std::error_code ec;
  if (fs::is_symlink(p, ec)) throw Refused(403, std::string(name) + ": a link in the upload area is not written through");
  return p;
}

std::vector<FileEntry> DataFolders::list(std::string_view request_path) const {
  std::vector<FileEntry> out;
  if (request_path.empty()) {
    for (const DataFolder& f : folders_) out.push_back({f.label, true, 0});
    return out;
  }
  const fs::path dir = resolve(request_path);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Refused(400, std::string(request_path.substr(0, 200)) + ": not a folder");
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    // Entries whose links lead out of the folders are left out of listings too.
    std::error_code ec2;
    const fs::path target = fs::canonical(e.path(), ec2);
    if (ec2) continue;
    bool inside = false;
    for (const DataFolder& f : folders_) inside = inside || is_inside(target, f.root);
    if (!inside) continue;
    const bool folder = fs::is_directory(target, ec2);
    out.push_back({e.path().filename().string(), folder, folder ? 0 : static_cast<uint64_t>(fs::file_size(target, ec2))});
    if (out.size() >= 10000) break;
  }
  std::sort(out.begin(), out.end(), [](const FileEntry& a, const FileEntry& b) { return a.name < b.name; });
  return out;
}

}  // namespace anthesis::studio
