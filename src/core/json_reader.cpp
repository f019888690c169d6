#include "core/json_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "core/check.h"
#include "core/error.h"

namespace anthesis::core {

namespace {

// The shortest text that reads back as the same double ("0.2", "100000", "1e-06").
std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  // Whole bounds as whole numbers: to_chars's shortest form of 100000 is "1e+05".
  if (x == std::floor(x) && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string in_quotes(std::string_view s) { return "'" + std::string(s) + "'"; }

std::string list(const std::vector<std::string>& names, const char* sep) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? sep : "") + names[i];
  return out;
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann's message starts "[json.exception.parse_error.101] parse error at line 1,
    // column 2: "; the byte offset says the same for any file, so the tag goes.
    std::string detail = e.what();
    const size_t tag = detail.find("] ");
    if (tag != std::string::npos) detail = detail.substr(tag + 2);
    throw FormatError(what + ": not valid JSON at byte " + std::to_string(e.byte) + ": " + detail);
  } catch (const nlohmann::json::exception& e) {
    // A number past a double's range ("1E5446053") is out_of_range, not a parse error.
    std::string detail = e.what();
    const size_t tag = detail.find("] ");
    if (tag != std::string::npos) detail = detail.substr(tag + 2);
    throw FormatError(what + ": not valid JSON: " + detail);
  }
}

bool Interval::contains(double x) const {
  if (std::isnan(x)) return false;
  const bool above_lo = lo_open ? x > lo : x >= lo;
  const bool below_hi = hi_open ? x < hi : x <= hi;
  return above_lo && below_hi;
}

std::string Interval::text() const {
  return std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
}

JsonReader::JsonReader(const nlohmann::json& value, std::string path) : value_(&value), path_(std::move(path)) {}

void JsonReader::fail(const std::string& message) const { throw InputError(path_ + ": " + message); }

std::string JsonReader::brief() const {
  std::string s = value_->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

const JsonReader& JsonReader::object() const {
  if (!value_->is_object()) fail("expected an object, got " + brief());
  return *this;
}

bool JsonReader::has(std::string_view key) const {
  object();
  const auto it = value_->find(key);
  return it != value_->end() && !it->is_null();
}

JsonReader JsonReader::at(std::string_view key) const {
  object();
  const std::string child = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  const auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) throw InputError(child + " is missing");
  return JsonReader(*it, child);
}

std::optional<JsonReader> JsonReader::find(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return at(key);
}

void JsonReader::check_keys(const std::vector<std::string>& allowed) const {
  object();
  for (const auto& [k, v] : value_->items()) {
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    fail("unknown key " + in_quotes(k) + did_you_mean(k, allowed) + "; known: " + list(allowed, " "));
  }
}

size_t JsonReader::array_size(size_t min, size_t max, std::string_view noun) const {
  const std::string n(noun);
  if (!value_->is_array()) {
    fail(min == max ? "expected " + std::to_string(min) + " " + n + ", got " + brief() : "expected an array of " + n + ", got " + brief());
  }
  const size_t size = value_->size();
  if (size >= min && size <= max) return size;
  // Name the bound that was crossed; a guard against corrupt files (max) is no part of what a
  // too-short array needs.
  const size_t bound = min == max ? min : size < min ? min : max;
  const std::string expected = min == max ? "" : size < min ? "at least " : "at most ";
  const std::string noun_n = bound == 1 && !n.empty() && n.back() == 's' ? n.substr(0, n.size() - 1) : n;
  fail("expected " + expected + std::to_string(bound) + " " + noun_n + ", got " + std::to_string(size));
}

JsonReader JsonReader::at(size_t index) const {
  const size_t size = array_size();
  if (index >= size) fail("has " + std::to_string(size) + " items, no [" + std::to_string(index) + "]");
  return JsonReader((*value_)[index], path_ + "[" + std::to_string(index) + "]");
}

double JsonReader::number(const Interval& range) const {
  if (!value_->is_number()) fail("expected a number, got " + brief());
  const double x = value_->get<double>();
  if (!std::isfinite(x)) throw InputError(path_ + " is not finite");
  if (!range.contains(x)) throw InputError(path_ + " = " + brief() + " is outside " + range.text());
  return x;
}

int64_t JsonReader::integer(int64_t lo, int64_t hi) const {
  const std::string outside = path_ + " = " + brief() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  int64_t v = 0;
  if (value_->is_number_unsigned()) {
    const uint64_t u = value_->get<uint64_t>();
    if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) throw InputError(outside);
    v = static_cast<int64_t>(u);
  } else if (value_->is_number_integer()) {
    v = value_->get<int64_t>();
  } else if (value_->is_number_float()) {
    // 3.0 is a whole number a person may well type; 3.5 is not.
    const double d = value_->get<double>();
    if (!std::isfinite(d) || d != std::floor(d)) fail("expected a whole number, got " + brief());
    if (!(d >= -9.2e18 && d <= 9.2e18)) throw InputError(outside);
    v = static_cast<int64_t>(d);
  } else {
    fail("expected a whole number, got " + brief());
  }
  if (v < lo || v > hi) throw InputError(outside);
  return v;
}

bool JsonReader::boolean() const {
  if (!value_->is_boolean()) fail("expected true or false, got " + brief());
  return value_->get<bool>();
}

std::string JsonReader::string() const {
  if (!value_->is_string()) fail("expected a string, got " + brief());
  return value_->get<std::string>();
}

size_t JsonReader::one_of(const std::vector<std::string>& names) const {
  if (!value_->is_string()) fail("expected one of " + list(names, ", ") + ", got " + brief());
  const std::string& s = value_->get_ref<const std::string&>();
  const auto it = std::find(names.begin(), names.end(), s);
  if (it == names.end()) throw InputError(path_ + " = " + brief() + " is not one of " + list(names, ", ") + did_you_mean(s, names));
  return static_cast<size_t>(it - names.begin());
}

void JsonReader::numbers(double* out, int n, const Interval& range) const {
  array_size(static_cast<size_t>(n), static_cast<size_t>(n), "numbers");
  for (int k = 0; k < n; ++k) out[k] = at(static_cast<size_t>(k)).number(range);
}

Vec2 JsonReader::vec2(const Interval& range) const {
  Vec2 v;
  numbers(v.data(), 2, range);
  return v;
}

Vec3 JsonReader::vec3(const Interval& range) const {
  Vec3 v;
  numbers(v.data(), 3, range);
  return v;
}

Vec4 JsonReader::vec4(const Interval& range) const {
  Vec4 v;
  numbers(v.data(), 4, range);
  return v;
}

std::vector<Vec2> JsonReader::vec2s(size_t min, size_t max, std::string_view noun) const {
  std::vector<Vec2> out(array_size(min, max, noun));
  for (size_t i = 0; i < out.size(); ++i) out[i] = at(i).vec2();
  return out;
}

std::vector<Vec3> JsonReader::vec3s(size_t min, size_t max, std::string_view noun) const {
  std::vector<Vec3> out(array_size(min, max, noun));
  for (size_t i = 0; i < out.size(); ++i) out[i] = at(i).vec3();
  return out;
}

double JsonReader::number_or(std::string_view key, double fallback, const Interval& range) const {
  const auto r = find(key);
  return r ? r->number(range) : fallback;
}

int64_t JsonReader::integer_or(std::string_view key, int64_t fallback, int64_t lo, int64_t hi) const {
  const auto r = find(key);
  return r ? r->integer(lo, hi) : fallback;
}

bool JsonReader::boolean_or(std::string_view key, bool fallback) const {
  const auto r = find(key);
  return r ? r->boolean() : fallback;
}

std::string JsonReader::string_or(std::string_view key, const std::string& fallback) const {
  const auto r = find(key);
  return r ? r->string() : fallback;
}

}  // namespace anthesis::core
