// `pdsfem validate FILE.json [--expand]`: checks a scene, or hands a campaign (a document with
// `groups`) to the service's campaign validator. Prints each error with its JSON pointer.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.h"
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

  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "error: cannot read %s\n", path.c_str());
    return 1;
  }
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
  if (doc.is_discarded()) {
    std::fprintf(stderr, "%s: error at /: not valid JSON\n", path.c_str());
    return 2;
  }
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
