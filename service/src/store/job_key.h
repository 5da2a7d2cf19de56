// The identity of a job: SHA-256 (hex) of the canonical scene text, a newline, and the engine
// version. Two submissions of the same physical point under the same engine share one job and
// one result; a new engine version makes new jobs, since its results may differ.
#pragma once

#include <string>

namespace pdsfem::service {

std::string sha256_hex(const std::string& bytes);
std::string job_key(const std::string& canonical_scene_text, const std::string& engine_version);

}  // namespace pdsfem::service
