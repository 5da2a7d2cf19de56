// The files of a job that clients may download. The server lists them from the attempt folder
// with a fixed rule (known extensions at the top level and pictures/*.png; never checkpoints),
// and a download must name one of the listed entries exactly: a client never supplies a path.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pdsfem::service {

struct Artifact {
  std::string name;  // relative to the attempt folder: "result.json", "pictures/crack-0001.png"
  std::string path;  // absolute, server side
  std::uintmax_t size = 0;
  std::string content_type;
};

std::vector<Artifact> list_artifacts(const std::string& folder);
std::optional<Artifact> find_artifact(const std::string& folder, const std::string& name);

}  // namespace pdsfem::service
