// Crash-safe file replacement: write a temporary file in the same folder, flush, fsync, rename over
// the target, fsync the folder. A reader sees the old file or the new one, never a mix.
#pragma once

#include <string>

#include "pdsfem/status.h"

namespace pdsfem::io {

Status write_file_atomically(const std::string& path, const std::string& contents);
Status fsync_directory(const std::string& dir);
Status make_directories(const std::string& dir);

}  // namespace pdsfem::io
