// Reading a JSON document from a file, and JSON-pointer escaping (RFC 6901): shared by the scene
// parser, the command line and the service's campaign expansion.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pdsfem/status.h"

namespace pdsfem {

// The parsed document; an I/O error (exit 1) when the file cannot be read, invalid input at "/"
// (exit 2) when it is not JSON.
Result<nlohmann::json> read_json_file(const std::string& path);

// One reference token escaped for a JSON pointer: "~" -> "~0", "/" -> "~1".
std::string json_pointer_token(const std::string& token);

}  // namespace pdsfem
