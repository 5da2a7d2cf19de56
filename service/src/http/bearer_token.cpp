// Bearer token loading and comparison (see bearer_token.h).
#include "http/bearer_token.h"

#include <openssl/crypto.h>
#include <strings.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "store/job_key.h"

namespace pdsfem::service {

Result<std::string> load_token(const std::string& file) {
  std::string token;
  if (!file.empty()) {
    std::ifstream in(file);
    if (!in) return Status::io("cannot read the token file " + file);
    std::stringstream text;
    text << in.rdbuf();
    token = text.str();
  } else if (const char* env = std::getenv("PDSFEM_TOKEN")) {
    token = env;
  }
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ')) token.pop_back();
  return token;
}

bool bearer_matches(const std::string& header, const std::string& token) {
  // The scheme name is case-insensitive (RFC 9110 11.1); one or more spaces follow it.
  std::string given;
  if (header.size() > 7 && strncasecmp(header.c_str(), "bearer", 6) == 0 && header[6] == ' ') {
    std::size_t at = header.find_first_not_of(' ', 6);
    if (at != std::string::npos) given = header.substr(at);
  }
  std::string a = sha256_hex(given), b = sha256_hex(token);
  return !token.empty() && CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace pdsfem::service
