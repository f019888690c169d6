#pragma once
/// Base64 (RFC 4648, standard alphabet, padded), for images inside JSON.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace anthesis::core {

std::string base64_encode(const std::vector<uint8_t>& bytes);
/// Throws FormatError on a character outside the alphabet or a bad length.
std::vector<uint8_t> base64_decode(std::string_view text);

}  // namespace anthesis::core
