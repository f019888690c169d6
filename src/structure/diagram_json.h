#pragma once
/// Private to src/structure: diagram (de)serialisation on nlohmann::json values, so that a
/// sketch document can hold diagrams without reparsing text.
#include <nlohmann/json.hpp>
#include <string>

#include "core/json_reader.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"

namespace anthesis::structure::detail {

InflorescenceDiagram inflorescence_from_json(const nlohmann::json& j, const std::string& what);
nlohmann::json inflorescence_json(const InflorescenceDiagram& d);
FloralDiagram floral_from_json(const nlohmann::json& j, const std::string& what);
nlohmann::json floral_json(const FloralDiagram& d);

// Thin wrappers over core::JsonReader, kept for the diagram readers' call sites.

/// Number at j[key] when present (else `fallback`); throws InputError naming what.key when it
/// is not a finite number.
double number(const nlohmann::json& j, const char* key, double fallback, const std::string& what);
/// Whole number at j[key] in [0, 1000000]; throws InputError naming what.key otherwise.
int whole_index(const nlohmann::json& j, const char* key, const std::string& what);
/// Throws InputError naming the first key of `j` not in `allowed` (with the allowed list).
void check_keys(const nlohmann::json& j, std::initializer_list<const char*> allowed, const std::string& what);
/// Parses text, turning parse errors into FormatError naming `what` and the byte offset.
nlohmann::json parse(const std::string& text, const std::string& what);

}  // namespace anthesis::structure::detail
