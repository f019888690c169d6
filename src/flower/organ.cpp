#include "flower/organ.h"

#include "core/check.h"

#include <cctype>
#include <string>
#include <utility>

namespace anthesis::flower {

std::string_view organ_kind_name(OrganKind kind) {
  switch (kind) {
    case OrganKind::Stem: return "stem";
    case OrganKind::Receptacle: return "receptacle";
    case OrganKind::Pistil: return "pistil";
    case OrganKind::Stamen: return "stamen";
    case OrganKind::Petal: return "petal";
    case OrganKind::Sepal: return "sepal";
    case OrganKind::Leaf: return "leaf";
    case OrganKind::Bract: return "bract";
    case OrganKind::Other: return "other";
  }
  return "other";
}

std::optional<OrganKind> organ_kind_from_name(std::string_view name) {
  for (OrganKind k : kAllOrganKinds)
    if (organ_kind_name(k) == name) return k;
  return std::nullopt;
}

std::optional<OrganKind> organ_kind_guess(std::string_view name) {
  const std::string low = core::lower_case(name);
  // Longer and more specific words first, so "petiole" is a stem before "pet" could matter and
  // "stamen" is not read as "stem".
  static const std::pair<const char*, OrganKind> words[] = {
      {"receptacle", OrganKind::Receptacle}, {"petiole", OrganKind::Stem},   {"peduncle", OrganKind::Stem},
      {"pedicel", OrganKind::Stem},          {"stamen", OrganKind::Stamen},  {"anther", OrganKind::Stamen},
      {"filament", OrganKind::Stamen},       {"pistil", OrganKind::Pistil},  {"stigma", OrganKind::Pistil},
      {"carpel", OrganKind::Pistil},         {"ovary", OrganKind::Pistil},   {"style", OrganKind::Pistil},
      {"petal", OrganKind::Petal},           {"tepal", OrganKind::Petal},    {"corolla", OrganKind::Petal},
      {"sepal", OrganKind::Sepal},           {"calyx", OrganKind::Sepal},    {"bract", OrganKind::Bract},
      {"spathe", OrganKind::Bract},          {"leaves", OrganKind::Leaf},    {"leaf", OrganKind::Leaf},
      {"foliage", OrganKind::Leaf},          {"stalk", OrganKind::Stem},     {"branch", OrganKind::Stem},
      {"stem", OrganKind::Stem}};
  for (const auto& [word, kind] : words) {
    if (low.find(word) != std::string::npos) return kind;
  }
  return std::nullopt;
}

bool is_sheet(OrganKind kind) {
  return kind == OrganKind::Petal || kind == OrganKind::Sepal || kind == OrganKind::Leaf || kind == OrganKind::Bract;
}

}  // namespace anthesis::flower
