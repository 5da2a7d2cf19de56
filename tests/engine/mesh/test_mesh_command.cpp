// `pdsfem mesh SCENE.json`: prints the mesh statistics as JSON, and refuses a bad scene with exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/mesh/mesh_test_scenes.h"

namespace {

struct CommandRun {
  int status;
  std::string out;
};

CommandRun run_mesh(const std::string& scene_text) {
  auto path = std::filesystem::temp_directory_path() / ("pdsfem_mesh_cmd_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << scene_text;
  std::string cmd = std::string(PDSFEM_BINARY) + " mesh " + path.string() + " 2>/dev/null";
  CommandRun r{0, {}};
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) r.out.append(buf.data(), n);
  r.status = WEXITSTATUS(::pclose(pipe));
  std::filesystem::remove(path);
  return r;
}

TEST(MeshCommand, PrintsStatisticsAsJson) {
  pdsfem::Scene s = pdsfem::testing::scaled_mesh_scene(pdsfem::testing::small_mesh_scene(), 2.0);
  CommandRun r = run_mesh(pdsfem::canonical_scene_text(s));
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["nodes"].get<int>(), 100);
  EXPECT_GT(j["tets"].get<int>(), j["nodes"].get<int>());
  EXPECT_GT(j["estimate_node_count"].get<double>(), 0);
  EXPECT_GT(j["quality"]["min_dihedral_deg"].get<double>(), 0);
  EXPECT_TRUE(j["seconds"].contains("delaunay"));
}

TEST(MeshCommand, BadSceneExitsWithStatus2) {
  EXPECT_EQ(run_mesh(R"({"mesh": {"fine_spacing": -1}})").status, 2);
  EXPECT_EQ(run_mesh(R"({"mesh": {"no_such_key": 1}})").status, 2);
}

}  // namespace
