// Checks and shapes for text that arrives from clients (paths, query parameters, headers): valid
// UTF-8, no control characters, strict decimal integers, and a printable copy of any text for
// error messages and logs, so that user bytes never reach a throwing serialiser or a terminal raw.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pdsfem::service {

// True when `s` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool valid_utf8(const std::string& s);
// True when `s` holds a C0 control character (NUL included), DEL, or a C1 control (U+0080-U+009F).
bool has_control(const std::string& s);
// `s` with every byte that is not printable UTF-8 written as \xNN, cut to `max` bytes ("..." added).
std::string printable(const std::string& s, std::size_t max = 200);
// A decimal integer of ASCII digits only (no sign, space, "0x" or exponent) within [min, max].
std::optional<std::int64_t> parse_decimal(const std::string& s, std::int64_t min, std::int64_t max);

}  // namespace pdsfem::service
