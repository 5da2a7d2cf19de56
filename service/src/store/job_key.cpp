// SHA-256 through OpenSSL's EVP interface (the one-shot SHA256() is deprecated in OpenSSL 3).
#include "store/job_key.h"

#include <openssl/evp.h>

#include <array>
#include <cstdio>

namespace pdsfem::service {

std::string sha256_hex(const std::string& bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest.data(), &length, EVP_sha256(), nullptr);
  std::string hex;
  hex.reserve(2 * length);
  char byte[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", digest[i]);
    hex += byte;
  }
  return hex;
}

std::string job_key(const std::string& canonical_scene_text, const std::string& engine_version) {
  return sha256_hex(canonical_scene_text + "\n" + engine_version);
}

}  // namespace pdsfem::service
