#pragma once
/// Anthesis's readers as fuzz targets. Each target feeds one reader bytes as a file of its
/// format would hold them. A reader may accept them or refuse them with Anthesis's own error
/// (InputError, FormatError, IoError); a crash, a sanitizer report, a hang, an allocation past
/// the fuzzer's limit or any other exception is a bug. The libFuzzer drivers (fuzz_<name>,
/// built by the sanitizer build) and the corpus replay of `make test` (tests/test_fuzz.cpp)
/// share these.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anthesis::fuzz {

struct Target {
  const char* name;       ///< "plant_json": fuzz_plant_json, fuzz/corpus/plant_json
  const char* extension;  ///< of the file the bytes are read as (".nrrd"), or of a seed file
  void (*run)(std::span<const uint8_t> bytes);  ///< the reader; throws what it throws
};

/// Every target, in a fixed order.
const std::vector<Target>& targets();
/// The target of that name, or null.
const Target* find_target(std::string_view name);

/// Runs `t` on `bytes`: true when the reader accepted them, false when it refused them with
/// Anthesis's own error (its message into `message`). Any other exception propagates.
bool accepts(const Target& t, std::span<const uint8_t> bytes, std::string* message = nullptr);

/// Seed inputs for `t`, written by Anthesis's own writers (and, where a format has a text and
/// a binary form, both): file name and bytes. Every seed is one the reader must accept.
std::vector<std::pair<std::string, std::vector<uint8_t>>> seeds(const Target& t);

/// A folder of this process for readers that take a path, removed at exit.
std::string scratch_folder();

}  // namespace anthesis::fuzz
