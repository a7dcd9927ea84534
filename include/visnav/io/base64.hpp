#pragma once
// Base64 (RFC 4648, standard alphabet, '=' padding) for data URIs in the HTML report.
#include <string>
#include <string_view>

namespace visnav::io {

std::string base64_encode(std::string_view bytes);
/// Decodes standard base64 (whitespace ignored); visnav::Error for invalid input.
std::string base64_decode(std::string_view text);

}  // namespace visnav::io
