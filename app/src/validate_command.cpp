// `pdsfem validate FILE.json [--expand]`: checks a scene, or hands a campaign (a document with
// `groups`) to the service's campaign validator. Prints each error with its JSON pointer.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pdsfem/json_file.h"
#include "pdsfem/scene.h"
#include "pdsfem_service/commands.h"

namespace pdsfem::cli {

int validate_command(int argc, char** argv) {
  CLI::App app{"Check a scene or a campaign", "pdsfem validate"};
  std::string path;
  bool expand = false;
  app.add_option("FILE", path, "scene or campaign JSON")->required();
  app.add_flag("--expand", expand, "print a campaign's scenes, one canonical JSON a line");
  CLI11_PARSE(app, argc, argv);

  Result<nlohmann::json> read = read_json_file(path);
  if (!read) {
    const Status& e = read.status();
    if (e.field().empty())
      std::fprintf(stderr, "error: %s\n", e.message().c_str());
    else
      std::fprintf(stderr, "%s: error at %s: %s\n", path.c_str(), e.field().c_str(), e.message().c_str());
    return e.exit_code();
  }
  const nlohmann::json& doc = *read;
  if (doc.is_object() && doc.contains("groups")) {
    return service::run_command("validate-campaign", argc, argv);
  }
  Result<Scene> scene = scene_from_json(doc);
  if (!scene) {
    std::fprintf(stderr, "%s: error at %s: %s\n", path.c_str(),
                 scene.status().field().empty() ? "/" : scene.status().field().c_str(),
                 scene.status().message().c_str());
    return scene.status().exit_code();
  }
  if (expand)
    std::printf("%s\n", canonical_scene_text(*scene).c_str());
  else
    std::printf("%s: valid scene\n", path.c_str());
  return 0;
}

}  // namespace pdsfem::cli
