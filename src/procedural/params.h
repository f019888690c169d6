#pragma once
/// The parameter schema of the procedural generator: every parameter of paper 004's appendix
/// (Tables 1-12, 84 in all) under its paper name, plus the ones Anthesis adds, each with type,
/// range, unit, default and a one-line meaning. The one table drives JSON input, validation,
/// `--set name=value`, `anthesis params` and docs/PARAMETERS.md.
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace anthesis::procedural {

enum class ParamType {
  Float,
  Int,
  Bool,
  Color,     ///< three components in [0, 1], linear RGB
  IntList,   ///< one integer a layer (five entries)
  FloatList, ///< one number a layer (five entries)
};

std::string_view param_type_name(ParamType t);

struct ParamSpec {
  std::string name;        ///< "petal.width"
  ParamType type;
  double min;              ///< per component
  double max;
  std::vector<double> def; ///< default: one value, three for a colour, five for a list
  std::string unit;        ///< "scene" (scene units: 1 is flower.scale metres), "deg", "m", ... or ""
  std::string help;        ///< one line
  std::string source;      ///< "004 Table 1 Width" for the paper's, "added" for ours
};

/// Every parameter, grouped by component in a fixed order.
const std::vector<ParamSpec>& parameter_schema();
/// The spec named `name`, or nullptr.
const ParamSpec* find_param(std::string_view name);
/// The closest names to `name` (edit distance), best first, for did-you-mean messages.
std::vector<std::string> similar_param_names(std::string_view name, size_t count = 3);

/// Values of every parameter, starting from the defaults. Setting validates type and range and
/// throws InputError naming the parameter and its range; unknown names get a did-you-mean.
class ParamSet {
 public:
  ParamSet();

  void set(std::string_view name, const std::vector<double>& value);
  void set(std::string_view name, double value) { set(name, std::vector<double>{value}); }
  /// Parses `value` as the parameter's type: 0.3, 7, true, [1,2,3], #ff8800 for colours.
  void set_text(std::string_view name, std::string_view value);
  /// Applies "name=value" (the CLI's --set).
  void set_assignment(std::string_view assignment);
  /// Applies a JSON object: flat ("petal.width": 0.3) or nested ({"petal": {"width": 0.3}}).
  void merge_json(const std::string& text, const std::string& what = "parameters");

  double num(std::string_view name) const;
  int integer(std::string_view name) const;
  bool flag(std::string_view name) const;
  core::Vec3 color(std::string_view name) const;
  const std::vector<double>& list(std::string_view name) const;

  /// Nested JSON of every value (or only those that differ from the defaults).
  std::string to_json(bool only_changed = false) const;
  bool operator==(const ParamSet& o) const { return values_ == o.values_; }

 private:
  std::map<std::string, std::vector<double>, std::less<>> values_;
  const std::vector<double>& get(std::string_view name, ParamType want) const;
};

/// The schema as a text table or as JSON (for `anthesis params`).
/// A group of parameters (the part before the dot) and what it sets, with the paper's table.
struct ParamGroup {
  std::string name;
  std::string meaning;
  std::string source;  ///< "004 Table 6", or "added"
};
const std::vector<ParamGroup>& parameter_groups();
/// The groups a filter names: "petal" and "petals" both give petal, petals and petal_texture
/// (one organ's shape, their arrangement, their colours); "petal_texture" only itself. Throws
/// InputError with a did-you-mean for a filter that names none.
std::vector<std::string> matching_groups(const std::string& filter);
/// The schema as a text table under group headings, of the groups `filters` name (all when empty).
std::string schema_table(const std::vector<std::string>& filters = {});
std::string schema_json();
/// The schema as a Markdown table (docs/PARAMETERS.md).
std::string schema_markdown();

}  // namespace anthesis::procedural
