#include "core/check.h"

#include "core/error.h"

namespace anthesis::core {

void require_range(const std::string& name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    throw InputError(name + " = " + std::to_string(value) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace anthesis::core
