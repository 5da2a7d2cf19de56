// Crash-safe file replacement: write a temporary file in the same folder, flush, fsync, rename over
// the target, fsync the folder. A reader sees the old file or the new one, never a mix.
#pragma once

#include <string>

#include "pdsfem/status.h"

namespace pdsfem::io {

Status write_file_atomically(const std::string& path, const std::string& contents);
// The same through a temporary file of the caller's naming (in the same folder), for files that
// several processes may write at once: each through its own.
Status write_file_atomically(const std::string& path, const std::string& contents, const std::string& tmp);
Status fsync_directory(const std::string& dir);
Status make_directories(const std::string& dir);

}  // namespace pdsfem::io
