#include "executors/progress_file.h"

#include <fstream>

namespace pdsfem::service {

std::vector<std::string> ProgressFile::new_lines() {
  constexpr std::size_t kMaxLine = 1 << 20;  // a run that never ends a line is not read forever
  std::vector<std::string> lines;
  std::ifstream in(path_, std::ios::binary);
  if (!in) return lines;
  in.seekg(0, std::ios::end);
  const std::int64_t size = in.tellg();
  if (size < 0) return lines;  // unreadable this time: read again next time
  if (size < offset_) offset_ = 0, partial_.clear();
  if (size == offset_) return lines;
  in.seekg(offset_);
  std::string chunk(static_cast<std::size_t>(size - offset_), '\0');
  in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  chunk.resize(static_cast<std::size_t>(in.gcount()));
  offset_ += static_cast<std::int64_t>(chunk.size());
  partial_ += chunk;
  std::size_t begin = 0, newline;
  while ((newline = partial_.find('\n', begin)) != std::string::npos) {
    lines.push_back(partial_.substr(begin, newline - begin));
    begin = newline + 1;
  }
  partial_.erase(0, begin);
  if (partial_.size() > kMaxLine) partial_.clear();
  return lines;
}

}  // namespace pdsfem::service
