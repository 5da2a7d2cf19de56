// Reading a run's progress from FOLDER/progress.jsonl, the JSON lines the engine writes to its
// stdout (executor.h): each call returns the lines completed since the last one. A line still
// being written waits for its newline; a file that shrank (a new run over it) is read again from
// the start.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pdsfem::service {

class ProgressFile {
 public:
  ProgressFile() = default;
  explicit ProgressFile(std::string path) : path_(std::move(path)) {}
  std::vector<std::string> new_lines();

 private:
  std::string path_;
  std::int64_t offset_ = 0;
  std::string partial_;
};

}  // namespace pdsfem::service
