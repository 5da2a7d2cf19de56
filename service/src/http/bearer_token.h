// The bearer token that guards a daemon bound to an address other than loopback. It is read
// from a file or from PDSFEM_TOKEN, compared in constant time, and never printed or logged.
#pragma once

#include <string>

#include "pdsfem/status.h"

namespace pdsfem::service {

// The token from `file` when given, else from the environment; empty when neither has one.
Result<std::string> load_token(const std::string& file);
// True when `header` is "Bearer <token>". The comparison takes the same time wherever the first
// difference lies (both sides are hashed first, so the length does not leak either).
bool bearer_matches(const std::string& header, const std::string& token);

}  // namespace pdsfem::service
