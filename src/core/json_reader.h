#pragma once
/// One JSON reader for every input file of the project: a cursor on a value that knows its JSON
/// path, so that every error names where it is and what it found
/// (`session.petals[2].beam_curves[0].points[1]: expected 3 numbers, got 2`,
/// `session.voxel_mm = -1 is outside (0, 100]`).
///
/// For .cpp files only: this header includes <nlohmann/json.hpp>, a large header that public
/// headers keep out (a module's public types hold no JSON values; they read and write strings).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.h"

namespace anthesis::core {

/// Parses JSON text; a syntax error becomes a FormatError naming `what` (the file) and the byte
/// offset: `session.json: not valid JSON at byte 17: syntax error while parsing ...`.
nlohmann::json parse_json(const std::string& text, const std::string& what);

/// An interval of allowed numbers, printed as in the messages: `[0, 1]`, `(0, 100]`, `[1, inf)`.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  ///< lo itself is outside
  bool hi_open = false;  ///< hi itself is outside

  static Interval closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]: a positive size up to a bound.
  static Interval above_up_to(double lo, double hi) { return {lo, hi, true, false}; }
  static Interval at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, true}; }
  static Interval above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, true}; }
  /// Every finite number.
  static Interval finite() { return {}; }
  bool contains(double x) const;
  std::string text() const;
};

/// A read-only cursor on a JSON value and its path. Accessors check the type (and range) and
/// throw InputError naming the path and the value found; children are reached by at().
class JsonReader {
 public:
  static constexpr size_t kUnbounded = std::numeric_limits<size_t>::max();

  /// `path` names the value in messages ("session", "sketch.json"); it may be empty.
  JsonReader(const nlohmann::json& value, std::string path);

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }

  /// Throws InputError "<path>: <message>".
  [[noreturn]] void fail(const std::string& message) const;

  // ---- objects
  /// Throws unless the value is an object.
  const JsonReader& object() const;
  /// Whether the object has `key` with a non-null value (a null counts as absent).
  bool has(std::string_view key) const;
  /// The member `key`; throws "<path>.<key> is missing" when absent.
  JsonReader at(std::string_view key) const;
  /// The member `key` when present and not null.
  std::optional<JsonReader> find(std::string_view key) const;
  /// Throws "<path>: unknown key 'k' (did you mean 'x'?); known: a b c" for the first key not
  /// in `allowed`.
  void check_keys(const std::vector<std::string>& allowed) const;

  // ---- arrays
  /// The array's length, checked against [min, max]: "<path>: expected at least 2 points, got 1".
  size_t array_size(size_t min = 0, size_t max = kUnbounded, std::string_view noun = "items") const;
  /// Element `index` of the array (path "<path>[index]").
  JsonReader at(size_t index) const;

  // ---- scalars
  /// A finite number inside `range`: "<path> = -1 is outside (0, 100]".
  double number(const Interval& range = Interval::finite()) const;
  /// A whole number (an integral float such as 3.0 too) inside [lo, hi].
  int64_t integer(int64_t lo = std::numeric_limits<int64_t>::min(), int64_t hi = std::numeric_limits<int64_t>::max()) const;
  bool boolean() const;
  std::string string() const;
  /// The index in `names` of the string value: `<path> = "petl" is not one of petal, sepal
  /// (did you mean 'petal'?)`.
  size_t one_of(const std::vector<std::string>& names) const;

  // ---- fixed-size number arrays: "expected 3 numbers, got 2"
  Vec2 vec2(const Interval& range = Interval::finite()) const;
  Vec3 vec3(const Interval& range = Interval::finite()) const;
  Vec4 vec4(const Interval& range = Interval::finite()) const;
  /// An array of [x, y] / [x, y, z] arrays, its length in [min, max].
  std::vector<Vec2> vec2s(size_t min = 0, size_t max = kUnbounded, std::string_view noun = "points") const;
  std::vector<Vec3> vec3s(size_t min = 0, size_t max = kUnbounded, std::string_view noun = "points") const;

  // ---- optional members: the fallback when absent or null, else checked as above
  double number_or(std::string_view key, double fallback, const Interval& range = Interval::finite()) const;
  int64_t integer_or(std::string_view key, int64_t fallback, int64_t lo = std::numeric_limits<int64_t>::min(),
                     int64_t hi = std::numeric_limits<int64_t>::max()) const;
  bool boolean_or(std::string_view key, bool fallback) const;
  std::string string_or(std::string_view key, const std::string& fallback) const;

  /// A short text of the value for messages (its JSON, cut at 60 characters).
  std::string brief() const;

 private:
  void numbers(double* out, int n, const Interval& range) const;

  const nlohmann::json* value_;
  std::string path_;
};

}  // namespace anthesis::core
