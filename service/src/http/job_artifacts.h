// The files of a job that clients may download. The server lists them from the attempt folder
// with a fixed rule (known extensions at the top level, finished checkpoints ckpt-<step>.h5, and
// pictures/*.png; never partial files),
// and a download must name one of the listed entries exactly: a client never supplies a path.
// Every folder on the way down from the data folder and the file itself are opened with
// O_NOFOLLOW relative to their parent (openat), so a symbolic link anywhere below the data folder
// is never followed; only regular files with one link are listed or served, so a hard link
// planted in a job folder cannot expose a file outside it either.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pdsfem::service {

struct Artifact {
  std::string name;  // relative to the attempt folder: "result.json", "pictures/crack-0001.png"
  std::uintmax_t size = 0;
  std::string content_type;
};

// An open artifact: the descriptor, closed with the object.
class ArtifactFile {
 public:
  explicit ArtifactFile(int fd, std::uint64_t size_bytes) : fd_(fd), size(size_bytes) {}
  ArtifactFile(ArtifactFile&& other) noexcept;
  ArtifactFile& operator=(ArtifactFile&&) = delete;
  ArtifactFile(const ArtifactFile&) = delete;
  ~ArtifactFile();
  ssize_t read_at(char* buffer, std::size_t length, std::uint64_t offset) const;

 private:
  int fd_ = -1;

 public:
  std::uint64_t size = 0;
};

// `folder` must lie below `data_dir`; an empty list when it does not, or cannot be opened safely.
std::vector<Artifact> list_artifacts(const std::string& data_dir, const std::string& folder);
std::optional<Artifact> find_artifact(const std::string& data_dir, const std::string& folder, const std::string& name);
// Opens a listed artifact without following links; nullopt when it is gone or no longer qualifies.
std::optional<ArtifactFile> open_artifact(const std::string& data_dir, const std::string& folder,
                                          const Artifact& artifact);

// A byte range request (RFC 9110 14.1.2), one range only. kNone: absent, malformed or several
// ranges (the whole representation is sent); kUnsatisfiable: 416.
struct ByteRange {
  enum Kind { kNone, kRange, kUnsatisfiable } kind = kNone;
  std::uint64_t first = 0, last = 0;  // inclusive
};
ByteRange parse_byte_range(const std::string& header, std::uint64_t size);

}  // namespace pdsfem::service
