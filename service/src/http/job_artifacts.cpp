// Artifact listing and opening (see job_artifacts.h).
#include "http/job_artifacts.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

namespace pdsfem::service {
namespace {

const char* content_type_of(const std::string& name) {
  std::size_t dot = name.rfind('.');
  std::string ext = dot == std::string::npos ? "" : name.substr(dot);
  if (ext == ".json") return "application/json";
  if (ext == ".jsonl") return "application/jsonl";  // progress.jsonl: one JSON document a line
  if (ext == ".csv") return "text/csv";
  if (ext == ".png") return "image/png";
  if (ext == ".xdmf") return "application/xml";
  if (ext == ".log" || ext == ".txt") return "text/plain";
  if (ext == ".h5") return "application/x-hdf5";
  return nullptr;
}

// A finished checkpoint, ckpt-<step>.h5: the engine writes ckpt-<step>.h5.tmp and renames it, so a
// file of this name is whole. Users download them to resume or inspect a run elsewhere.
bool is_checkpoint_name(const std::string& name) {
  const std::string prefix = "ckpt-", suffix = ".h5";
  if (name.size() <= prefix.size() + suffix.size() || name.size() > prefix.size() + 18 + suffix.size()) return false;
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  for (std::size_t i = prefix.size(); i < name.size() - suffix.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  return true;
}

// Partial checkpoints, any other *checkpoint* name, temporary files and locks are the run's own,
// not products.
bool is_listed_name(const std::string& name) {
  if (name.empty() || name[0] == '.') return false;
  if (is_checkpoint_name(name)) return true;
  if (name.rfind("ckpt-", 0) == 0 || name.find("checkpoint") != std::string::npos) return false;
  if (name == "run.lock" || name.find(".tmp") != std::string::npos) return false;
  return content_type_of(name) != nullptr;
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Opens `folder` (below `data_dir`) one component at a time, never following a link.
Fd open_folder(const std::string& data_dir, const std::string& folder) {
  std::string root = data_dir;
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  if (folder.size() <= root.size() + 1 || folder.compare(0, root.size(), root) != 0 || folder[root.size()] != '/')
    return Fd();
  Fd at(::open(root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  std::size_t start = root.size() + 1;
  while (at.get() >= 0 && start < folder.size()) {
    std::size_t slash = folder.find('/', start);
    std::string part = folder.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty() || part == "." || part == "..") return Fd();
    at = Fd(::openat(at.get(), part.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return at;
}

// A regular file with one link, opened without following links; -1 otherwise.
Fd open_regular(int dir, const std::string& name, struct stat& st) {
  Fd fd(::openat(dir, name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0 || ::fstat(fd.get(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) return Fd();
  return fd;
}

void add_folder(int dir, const std::string& prefix, bool pictures_only, std::vector<Artifact>& out) {
  int copy = ::dup(dir);
  if (copy < 0) return;
  DIR* d = ::fdopendir(copy);
  if (!d) {
    ::close(copy);
    return;
  }
  while (dirent* e = ::readdir(d)) {
    std::string name = e->d_name;
    if (!is_listed_name(name)) continue;
    if (pictures_only && content_type_of(name) != std::string("image/png")) continue;
    struct stat st {};
    if (::fstatat(dir, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1)
      continue;
    out.push_back({prefix + name, static_cast<std::uintmax_t>(st.st_size), content_type_of(name)});
  }
  ::closedir(d);
}

bool parse_u64(const std::string& s, std::uint64_t& out) {
  if (s.empty() || s.size() > 19) return false;
  out = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    out = out * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

}  // namespace

ArtifactFile::ArtifactFile(ArtifactFile&& other) noexcept : fd_(std::exchange(other.fd_, -1)), size(other.size) {}

ArtifactFile::~ArtifactFile() {
  if (fd_ >= 0) ::close(fd_);
}

ssize_t ArtifactFile::read_at(char* buffer, std::size_t length, std::uint64_t offset) const {
  return ::pread(fd_, buffer, length, static_cast<off_t>(offset));
}

std::vector<Artifact> list_artifacts(const std::string& data_dir, const std::string& folder) {
  std::vector<Artifact> out;
  Fd dir = open_folder(data_dir, folder);
  if (dir.get() < 0) return out;
  add_folder(dir.get(), "", false, out);
  Fd pictures(::openat(dir.get(), "pictures", O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
  if (pictures.get() >= 0) add_folder(pictures.get(), "pictures/", true, out);
  std::sort(out.begin(), out.end(), [](const Artifact& a, const Artifact& b) { return a.name < b.name; });
  return out;
}

std::optional<Artifact> find_artifact(const std::string& data_dir, const std::string& folder, const std::string& name) {
  for (Artifact& a : list_artifacts(data_dir, folder)) {
    if (a.name == name) return a;
  }
  return std::nullopt;
}

std::optional<ArtifactFile> open_artifact(const std::string& data_dir, const std::string& folder,
                                          const Artifact& artifact) {
  Fd dir = open_folder(data_dir, folder);
  if (dir.get() < 0) return std::nullopt;
  std::string name = artifact.name;
  if (name.rfind("pictures/", 0) == 0) {
    dir = Fd(::openat(dir.get(), "pictures", O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    name = name.substr(9);
    if (dir.get() < 0) return std::nullopt;
  }
  if (name.find('/') != std::string::npos || !is_listed_name(name)) return std::nullopt;
  struct stat st {};
  Fd fd = open_regular(dir.get(), name, st);
  if (fd.get() < 0) return std::nullopt;
  return ArtifactFile(fd.release(), static_cast<std::uint64_t>(st.st_size));
}

ByteRange parse_byte_range(const std::string& header, std::uint64_t size) {
  ByteRange r;
  const std::string unit = "bytes=";
  if (header.size() <= unit.size() || header.compare(0, unit.size(), unit) != 0) return r;
  std::string spec = header.substr(unit.size());
  if (spec.find(',') != std::string::npos) return r;  // several ranges: not offered
  std::size_t dash = spec.find('-');
  if (dash == std::string::npos) return r;
  std::string a = spec.substr(0, dash), b = spec.substr(dash + 1);
  std::uint64_t first = 0, last = 0;
  if (a.empty()) {  // suffix: the last N bytes
    if (!parse_u64(b, last)) return r;
    if (last == 0 || size == 0) return {ByteRange::kUnsatisfiable, 0, 0};
    return {ByteRange::kRange, size - std::min(last, size), size - 1};
  }
  if (!parse_u64(a, first)) return r;
  if (b.empty()) {
    last = size ? size - 1 : 0;
  } else if (!parse_u64(b, last) || last < first) {
    return r;
  }
  if (first >= size) return {ByteRange::kUnsatisfiable, 0, 0};
  return {ByteRange::kRange, first, std::min(last, size - 1)};
}

}  // namespace pdsfem::service
