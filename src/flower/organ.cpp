#include "flower/organ.h"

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

bool is_sheet(OrganKind kind) {
  return kind == OrganKind::Petal || kind == OrganKind::Sepal || kind == OrganKind::Leaf || kind == OrganKind::Bract;
}

}  // namespace anthesis::flower
