// Client text checks (see request_text.h).
#include "http/request_text.h"

namespace pdsfem::service {
namespace {

// The length of the UTF-8 sequence at s[i], or 0 when it is malformed; `cp` gets its code point.
std::size_t sequence_at(const std::string& s, std::size_t i, std::uint32_t& cp) {
  auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  unsigned char c = byte(i);
  std::size_t n = 0;
  if (c < 0x80) {
    cp = c;
    return 1;
  }
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    cp = c & 0x1F;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    cp = c & 0x0F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

bool is_control(std::uint32_t cp) { return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F); }

}  // namespace

bool valid_utf8(const std::string& s) {
  std::uint32_t cp = 0;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t n = sequence_at(s, i, cp);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

bool has_control(const std::string& s) {
  std::uint32_t cp = 0;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t n = sequence_at(s, i, cp);
    if (n == 0) {
      ++i;
      continue;
    }
    if (is_control(cp)) return true;
    i += n;
  }
  return false;
}

std::string printable(const std::string& s, std::size_t max) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  std::uint32_t cp = 0;
  for (std::size_t i = 0; i < s.size();) {
    if (out.size() >= max) {
      out += "...";
      break;
    }
    std::size_t n = sequence_at(s, i, cp);
    if (n == 0 || is_control(cp) || cp == '\\') {
      std::size_t m = n == 0 ? 1 : n;
      for (std::size_t k = 0; k < m; ++k) {
        unsigned char c = static_cast<unsigned char>(s[i + k]);
        out += "\\x";
        out += hex[c >> 4];
        out += hex[c & 15];
      }
      i += m;
      continue;
    }
    out.append(s, i, n);
    i += n;
  }
  return out;
}

std::optional<std::int64_t> parse_decimal(const std::string& s, std::int64_t min, std::int64_t max) {
  if (s.empty() || s.size() > 18) return std::nullopt;
  std::int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  if (v < min || v > max) return std::nullopt;
  return v;
}

}  // namespace pdsfem::service
