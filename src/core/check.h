#pragma once
/// Argument checks shared by the modules: one message format for every range error.
#include <string>

namespace anthesis::core {

/// Throws InputError "<name> = <value> is outside [<lo>, <hi>]" unless lo <= value <= hi;
/// NaN is always outside.
void require_range(const std::string& name, double value, double lo, double hi);

}  // namespace anthesis::core
