#pragma once
/// Whole-file reads and atomic writes: outputs go to a temporary file in the same folder and
/// are renamed into place, so a failed or interrupted write never leaves a half-written file.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace anthesis::core {

/// Reads a file; throws IoError naming the path when it cannot be opened. Refuses files over
/// `max_bytes` (default 4 GiB) with InputError.
std::vector<uint8_t> read_file(const std::string& path, uint64_t max_bytes = 4ULL << 30);
std::string read_text_file(const std::string& path);

/// Writes bytes to `path` through a temporary file and a rename; creates no folders.
void write_file_atomic(const std::string& path, const void* data, size_t size);
void write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes);
void write_file_atomic(const std::string& path, std::string_view text);

/// Writes a folder whole or not at all: `write` fills a hidden folder beside `path` (it gets
/// that folder's path), which then takes `path`'s place. A folder already at `path` is replaced
/// when `replace`; otherwise it must be empty (IoError). When `write` throws, the hidden folder
/// is removed and what was at `path` stays as it was. The parent folder must exist.
void write_folder_atomic(const std::string& path, const std::function<void(const std::string&)>& write, bool replace);

/// Lower-case extension without the dot ("glb" for "a/b.GLB"), or "" when there is none.
std::string file_extension(const std::string& path);

}  // namespace anthesis::core
