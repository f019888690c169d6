#pragma once
/// One table for a module's options struct: each field's name, range, unit and help, written
/// once. The library checks its options against the table; the CLI and the studio build their
/// controls from it, so a range cannot differ between them.
#include <cstdint>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/check.h"

namespace anthesis::core {

template <class Options>
struct OptionField {
  using Member = std::variant<double Options::*, int Options::*, bool Options::*, uint64_t Options::*>;
  const char* name;        ///< snake_case; the CLI spells it --kebab-case
  Member member;
  double lo = 0.0;         ///< inclusive range of a number (not of a flag or a seed)
  double hi = 0.0;
  const char* unit = "";   ///< "mm", "degrees", "voxels", ... or ""
  const char* help = "";   ///< one line, what the field does
};

template <class Options>
using OptionTable = std::vector<OptionField<Options>>;

/// The field of `table` called `name`, or nullptr.
template <class Options>
const OptionField<Options>* find_option(const OptionTable<Options>& table, const std::string& name) {
  for (const auto& f : table)
    if (name == f.name) return &f;
  return nullptr;
}

/// Throws InputError "<prefix><name> = <value> is outside [lo, hi]" (core::require_range) for
/// the first number of `o` outside its range; NaN is always outside.
template <class Options>
void check_options(const Options& o, const OptionTable<Options>& table, const std::string& prefix) {
  for (const auto& f : table)
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(o.*member)>;
          if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>)
            require_range(prefix + f.name, static_cast<double>(o.*member), f.lo, f.hi);
        },
        f.member);
}

}  // namespace anthesis::core
