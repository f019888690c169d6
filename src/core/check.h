#pragma once
/// Argument checks shared by the modules: one message format for every range error.
#include <string>
#include <string_view>
#include <vector>

namespace anthesis::core {

/// The shortest text that reads back as `v` ("0.9", "1e-05", "nan", "inf").
std::string format_number(double v);
/// `v` to `digits` significant digits, for sizes in messages ("2.13e+11", "51.2").
std::string format_rounded(double v, int digits);

/// Throws InputError "<name> = <value> is outside [<lo>, <hi>]" unless lo <= value <= hi;
/// NaN is always outside.
void require_range(const std::string& name, double value, double lo, double hi);

/// `s` in lower case (ASCII), for names and extensions compared case-insensitively.
std::string lower_case(std::string_view s);

/// Levenshtein distance (insertions, deletions, substitutions), for did-you-mean messages.
size_t edit_distance(std::string_view a, std::string_view b);

/// " (did you mean 'x'?)" for the candidate closest to `name` when it is within a third of
/// the name's length (at least 2 edits), else "".
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace anthesis::core
