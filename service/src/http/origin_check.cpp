#include "http/origin_check.h"

#include <cctype>

namespace pdsfem::service {

bool same_origin(const std::string& origin, const std::string& host) {
  if (origin.empty()) return true;
  std::string expected = "http://";
  expected += host;
  if (origin.size() != expected.size()) return false;
  for (std::size_t i = 0; i < origin.size(); ++i) {  // scheme and host names are case-insensitive
    if (std::tolower(static_cast<unsigned char>(origin[i])) != std::tolower(static_cast<unsigned char>(expected[i])))
      return false;
  }
  return true;
}

namespace {

// The host without its port: "[::1]:8737" -> "::1", "localhost:8737" -> "localhost".
std::string host_name(const std::string& host) {
  if (!host.empty() && host[0] == '[') {
    std::size_t close = host.find(']');
    if (close == std::string::npos) return {};
    std::string rest = host.substr(close + 1);
    if (!rest.empty() && rest[0] != ':') return {};
    return host.substr(1, close - 1);
  }
  return host.substr(0, host.find(':'));
}

bool is_ipv4_loopback(const std::string& name) {
  // 127.a.b.c, each part 0-255 in decimal digits.
  int parts = 0, value = -1;
  std::size_t digits = 0;
  for (std::size_t i = 0; i <= name.size(); ++i) {
    if (i == name.size() || name[i] == '.') {
      if (digits == 0 || digits > 3 || value > 255) return false;
      if (parts == 0 && value != 127) return false;
      ++parts;
      value = -1;
      digits = 0;
    } else if (std::isdigit(static_cast<unsigned char>(name[i]))) {
      value = (value < 0 ? 0 : value * 10) + (name[i] - '0');
      ++digits;
    } else {
      return false;
    }
  }
  return parts == 4;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  std::string name = host_name(host);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name == "localhost" || name == "::1" || is_ipv4_loopback(name);
}

}  // namespace pdsfem::service
