// The crack triangle surface: two triangles per tet around each broken boundary, shared corners,
// valid indices and depths; and the files on disk, including the empty surface.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "analysis/crack_facets.h"
#include "analysis/run_artifacts.h"
#include "io/crack_surface.h"
#include "synthetic_cracks.h"

namespace pdsfem {
namespace {

std::string temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("pdsfem_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(CrackSurface, TwoTrianglesPerTetAroundEachBrokenBoundaryWithSharedCorners) {
  testing::Plate p = testing::synthetic_plate(20e-6);
  testing::break_cone(p, 5, 30, 8);
  const io::CrackSurface s = analysis::crack_surface(p.model, p.broken, p.frame);
  std::int64_t slots = 0, broken = 0;
  for (std::size_t e = 0; e < p.model.edges.size(); ++e)
    if (p.broken[e]) broken += 1, slots += p.model.edge_facet_begin[e + 1] - p.model.edge_facet_begin[e];
  EXPECT_EQ(s.broken_boundaries, broken);
  ASSERT_EQ(static_cast<std::int64_t>(s.triangles.size()), 2 * slots);
  EXPECT_LT(s.points.size() / 3, 3 * s.triangles.size() / 2);  // corners are shared, not repeated
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    for (std::int64_t k : s.triangles[t]) ASSERT_LT(static_cast<std::size_t>(k), s.points.size() / 3);
    ASSERT_GE(s.depth[t], 0);
    ASSERT_LE(s.depth[t], 9e-6);  // the cone stops 8 um deep; its facets reach half a cell further
    ASSERT_TRUE(p.broken[s.edge[t]]);
  }
}

TEST(CrackSurface, FilesAreWrittenAndAnEmptySetGivesAnEmptySurface) {
  testing::Plate p = testing::synthetic_plate(20e-6);
  const std::string dir = temp_dir("cracks");
  Status st = io::write_crack_surface(dir, analysis::crack_surface(p.model, p.broken, p.frame));
  ASSERT_TRUE(st.is_ok()) << st.to_string();
  EXPECT_TRUE(std::filesystem::exists(dir + "/cracks.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/cracks.xdmf"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/cracks.h5.tmp"));
  st = io::write_crack_surface(dir + "/missing/folder", {});
  EXPECT_FALSE(st.is_ok());
  EXPECT_EQ(st.code(), ErrorCode::kIoError);
  std::filesystem::remove_all(dir);
}

TEST(Pictures, MissingPythonSkipsThePicturesAndSaysWhy) {
  const std::string dir = temp_dir("nopython");
  ::setenv("PDSFEM_PYTHON", "/nonexistent/python3", 1);
  const analysis::PicturesOutcome p = analysis::render_pictures(dir);
  ::unsetenv("PDSFEM_PYTHON");
  EXPECT_EQ(p.status, "skipped");
  EXPECT_NE(p.reason.find("/nonexistent/python3 not found"), std::string::npos) << p.reason;
  EXPECT_TRUE(p.files.empty());
  std::filesystem::remove_all(dir);
}

TEST(Pictures, RenderScriptIsFoundFromTheBuildTree) {
  const std::string script = analysis::render_script_path();
  ASSERT_FALSE(script.empty());
  EXPECT_TRUE(std::filesystem::exists(script)) << script;
}

TEST(RunArtifacts, CrackFilesAndResultWithPicturesOffAreWritten) {
  testing::Plate p = testing::synthetic_plate(20e-6);
  testing::break_cone(p, 5, 30, 8);
  Scene scene;
  scene.output.pictures = false;
  const std::string dir = temp_dir("artifacts");
  Status st = analysis::write_run_artifacts(dir, p.model, p.broken, scene, nlohmann::json{{"steps", 1}});
  ASSERT_TRUE(st.is_ok()) << st.to_string();
  std::ifstream in(dir + "/result.json");
  const nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["steps"], 1);
  EXPECT_EQ(doc["pictures"]["status"], "skipped");
  EXPECT_EQ(doc["pictures"]["reason"], "scene output.pictures is false");
  EXPECT_TRUE(std::filesystem::exists(dir + "/cracks.xdmf"));
  std::filesystem::remove_all(dir);
}

// Deferred pictures (the daemon's way): the run leaves them "pending"; draw_pending_pictures draws
// them once and books the outcome in result.json; a second call draws nothing.
TEST(RunArtifacts, DeferredPicturesArePendingThenDrawnOnceIntoTheResult) {
  testing::Plate p = testing::synthetic_plate(20e-6);
  testing::break_cone(p, 5, 30, 8);
  Scene scene;
  const std::string dir = temp_dir("deferred");
  ASSERT_TRUE(analysis::write_run_artifacts(dir, p.model, p.broken, scene, nlohmann::json{{"steps", 1}}, true).is_ok());
  auto read = [&] {
    std::ifstream in(dir + "/result.json");
    return nlohmann::json::parse(in);
  };
  EXPECT_EQ(read()["pictures"]["status"], "pending");
  EXPECT_FALSE(std::filesystem::exists(dir + "/pictures"));
  // No Python here, so the draw ends "skipped" with its reason: an outcome all the same.
  ::setenv("PDSFEM_PYTHON", "/nonexistent/python3", 1);
  Result<nlohmann::json> first = analysis::draw_pending_pictures(dir);
  ::unsetenv("PDSFEM_PYTHON");
  ASSERT_TRUE(first.is_ok()) << first.status().to_string();
  EXPECT_EQ((*first)["status"], "skipped");
  EXPECT_EQ(read()["pictures"], *first);
  EXPECT_EQ(read()["steps"], 1);
  // Not pending any more: returned as booked, nothing drawn (Python would be found now).
  Result<nlohmann::json> second = analysis::draw_pending_pictures(dir);
  ASSERT_TRUE(second.is_ok());
  EXPECT_EQ(*second, *first);
  EXPECT_FALSE(std::filesystem::exists(dir + "/pictures/crack_perspective.png"));
  EXPECT_EQ(analysis::draw_pending_pictures(dir + "/none").status().code(), ErrorCode::kInvalidInput);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pdsfem
