// Artifact listing (see job_artifacts.h). Symbolic links are skipped, so a link planted in a job
// folder cannot expose a file outside it.
#include "job_artifacts.h"

#include <algorithm>
#include <filesystem>

namespace pdsfem::service {
namespace {

namespace fs = std::filesystem;

const char* content_type_of(const std::string& ext) {
  if (ext == ".json") return "application/json";
  if (ext == ".csv") return "text/csv";
  if (ext == ".png") return "image/png";
  if (ext == ".xdmf") return "application/xml";
  if (ext == ".log" || ext == ".txt") return "text/plain";
  if (ext == ".h5") return "application/x-hdf5";
  return nullptr;
}

void add_folder(const fs::path& folder, const std::string& prefix, bool pictures_only, std::vector<Artifact>& out) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    if (e.is_symlink() || !e.is_regular_file()) continue;
    std::string name = e.path().filename().string();
    std::string ext = e.path().extension().string();
    const char* type = content_type_of(ext);
    if (!type || name.find("checkpoint") != std::string::npos || name == "run.lock") continue;
    if (pictures_only && ext != ".png") continue;
    out.push_back({prefix + name, e.path().string(), e.file_size(ec), type});
  }
}

}  // namespace

std::vector<Artifact> list_artifacts(const std::string& folder) {
  std::vector<Artifact> out;
  add_folder(folder, "", false, out);
  fs::path pictures = fs::path(folder) / "pictures";
  if (fs::is_directory(pictures) && !fs::is_symlink(pictures)) add_folder(pictures, "pictures/", true, out);
  std::sort(out.begin(), out.end(), [](const Artifact& a, const Artifact& b) { return a.name < b.name; });
  return out;
}

std::optional<Artifact> find_artifact(const std::string& folder, const std::string& name) {
  for (Artifact& a : list_artifacts(folder)) {
    if (a.name == name) return a;
  }
  return std::nullopt;
}

}  // namespace pdsfem::service
