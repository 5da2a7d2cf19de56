// The scene parser against the shared corpus (tests/engine/io/corpus/scene) and the schema
// (schemas/scene.schema.json): good documents parse, bad ones are refused at the expected JSON
// pointer, defaults are the study's, the canonical text round-trips, and the schema's "default"
// values are exactly scene_to_json(default_scene()).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/json_reader.h"
#include "pdsfem/scene.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace pdsfem;

namespace {

const fs::path kCorpus = fs::path(PDSFEM_SOURCE_DIR) / "tests/engine/io/corpus/scene";

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::vector<fs::path> corpus(const std::string& kind) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kCorpus / kind)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

json expected_pointers() { return json::parse(read_text(kCorpus / "expected.json")); }

}  // namespace

TEST(SceneCorpus, EveryGoodDocumentParses) {
  auto files = corpus("good");
  ASSERT_GE(files.size(), 6u);
  for (const auto& path : files) {
    Result<Scene> scene = scene_from_file(path.string());
    EXPECT_TRUE(scene.is_ok()) << path.filename() << ": " << scene.status().to_string();
  }
}

TEST(SceneCorpus, EveryBadDocumentIsRefusedAtTheExpectedPointer) {
  json expected = expected_pointers();
  std::size_t checked = 0;
  for (const std::string kind : {"bad", "parser_only_bad"}) {
    auto files = corpus(kind);
    ASSERT_FALSE(files.empty()) << kind;
    if (kind == "bad") {
      EXPECT_GE(files.size(), 25u);
    }
    for (const auto& path : files) {
      std::string rel = kind + "/" + path.filename().string();
      ASSERT_TRUE(expected.contains(rel)) << rel << " has no entry in expected.json";
      Result<Scene> scene = scene_from_file(path.string());
      ASSERT_FALSE(scene.is_ok()) << rel << " was accepted";
      EXPECT_EQ(scene.status().code(), ErrorCode::kInvalidInput) << rel;
      EXPECT_EQ(scene.status().exit_code(), 2) << rel;
      EXPECT_FALSE(scene.status().field().empty()) << rel << ": " << scene.status().message();
      EXPECT_FALSE(scene.status().message().empty()) << rel;
      EXPECT_EQ(scene.status().field(), expected[rel]["pointer"].get<std::string>())
          << rel << ": " << scene.status().to_string();
      ++checked;
    }
  }
  EXPECT_GE(checked, 30u);
}

TEST(SceneCorpus, ExpectedNamesOnlyExistingFiles) {
  json expected = expected_pointers();
  for (const auto& [rel, entry] : expected.items()) {
    if (rel.rfind('_', 0) == 0) continue;
    EXPECT_TRUE(fs::is_regular_file(kCorpus / rel)) << rel;
    EXPECT_TRUE(entry.contains("pointer")) << rel;
  }
}

TEST(SceneDefaults, AreTheStudysValues) {
  Scene s = default_scene();
  EXPECT_EQ(s.glass.young_modulus, 71.9e9);
  EXPECT_EQ(s.glass.poisson_ratio, 0.23);
  EXPECT_EQ(s.glass.density, 2495.0);
  EXPECT_EQ(s.glass.fracture_energy, 7.8125);
  EXPECT_EQ(s.impactor.density, 7874.0);
  EXPECT_EQ(s.impactor.diameter, 25e-6);
  EXPECT_EQ(s.impactor.velocity, 100.0);
  EXPECT_FALSE(s.time.dt.has_value());
  EXPECT_TRUE(validate_scene(s).is_ok()) << validate_scene(s).to_string();
  // `{}` is the default scene.
  Result<Scene> empty = scene_from_text("{}");
  ASSERT_TRUE(empty.is_ok()) << empty.status().to_string();
  EXPECT_EQ(canonical_scene_text(*empty), canonical_scene_text(s));
}

TEST(SceneRoundTrip, CanonicalTextIsAFixedPoint) {
  for (const auto& path : corpus("good")) {
    Result<Scene> a = scene_from_file(path.string());
    ASSERT_TRUE(a.is_ok()) << path.filename();
    std::string text = canonical_scene_text(*a);
    Result<Scene> b = scene_from_text(text);
    ASSERT_TRUE(b.is_ok()) << path.filename() << ": " << b.status().to_string();
    EXPECT_EQ(canonical_scene_text(*b), text) << path.filename();
    EXPECT_EQ(scene_to_json(*b), scene_to_json(*a)) << path.filename();
  }
}

TEST(SceneRoundTrip, AwkwardDoublesSurvive) {
  Scene s = default_scene();
  s.glass.young_modulus = 0.1 + 0.2;  // 0.30000000000000004
  s.impactor.velocity = 1.0 / 3.0;
  s.impactor.diameter = 2.5e-5 * (1 + 1e-15);
  s.time.dt = 1.2345678901234567e-12;
  s.mesh.seed = 9223372036854775807ull;
  Result<Scene> b = scene_from_text(canonical_scene_text(s));
  ASSERT_TRUE(b.is_ok()) << b.status().to_string();
  EXPECT_EQ(b->glass.young_modulus, s.glass.young_modulus);
  EXPECT_EQ(b->impactor.velocity, s.impactor.velocity);
  EXPECT_EQ(b->impactor.diameter, s.impactor.diameter);
  EXPECT_EQ(*b->time.dt, *s.time.dt);
  EXPECT_EQ(b->mesh.seed, s.mesh.seed);
  EXPECT_EQ(canonical_scene_text(*b), canonical_scene_text(s));
}

// The schema's "default" of every leaf equals the C++ default, the schema names exactly the keys
// scene_to_json writes, and every object level forbids additional properties.
namespace {
void compare_schema(const json& schema, const json& value, const std::string& pointer, int& leaves) {
  ASSERT_TRUE(schema.contains("description")) << pointer << " has no description";
  if (value.is_object()) {
    ASSERT_EQ(schema.value("type", json()), "object") << pointer;
    ASSERT_EQ(schema.value("additionalProperties", json(true)), json(false)) << pointer;
    const json& props = schema.at("properties");
    for (const auto& [key, sub] : value.items()) {
      ASSERT_TRUE(props.contains(key)) << pointer << "/" << key << " is missing from the schema";
      compare_schema(props[key], sub, pointer + "/" + key, leaves);
    }
    for (const auto& [key, sub] : props.items()) {
      EXPECT_TRUE(value.contains(key)) << pointer << "/" << key << " is in the schema but not in scene_to_json";
    }
    if (schema.contains("default")) {
      EXPECT_EQ(schema["default"], value) << pointer;
    }
    return;
  }
  ASSERT_TRUE(schema.contains("default")) << pointer << " has no default";
  EXPECT_EQ(schema["default"], value) << pointer << ": schema default " << schema["default"].dump() << ", C++ default "
                                      << value.dump();
  ++leaves;
}
}  // namespace

TEST(SceneSchema, DefaultsAndKeysMatchTheStruct) {
  json schema = json::parse(read_text(fs::path(PDSFEM_SOURCE_DIR) / "schemas/scene.schema.json"));
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema["$id"], "scene.schema.json");
  int leaves = 0;
  compare_schema(schema, scene_to_json(default_scene()), "", leaves);
  EXPECT_GE(leaves, 30);
}

// "mesh.fine_radius": "auto" is 5 Hertz contact radii of the scene's own impact (Eq. 16, computed
// here from Table 1), stays "auto" in the canonical text (so the job key names the rule), and
// follows the velocity.
TEST(SceneParser, FineRadiusAutoIsFiveHertzContactRadii) {
  for (double v : {100.0, 300.0}) {
    Result<Scene> s =
        scene_from_text(R"({"mesh": {"fine_radius": "auto"}, "impactor": {"velocity": )" + std::to_string(v) + "}}");
    ASSERT_TRUE(s.is_ok()) << s.status().to_string();
    const double R = 12.5e-6, M = 7874.0 * 4.0 / 3.0 * M_PI * R * R * R;
    const double k = 4.0 / 3.0 * 71.9e9 / (1 - 0.23 * 0.23) * std::sqrt(R);
    const double delta = std::pow(5 * M * v * v / (4 * k), 0.4);
    EXPECT_NEAR(s->mesh.fine_radius, 5 * std::sqrt(R * delta), 1e-12);
    EXPECT_TRUE(s->mesh.fine_radius_auto);
    EXPECT_EQ(scene_to_json(*s)["mesh"]["fine_radius"], "auto");
    Result<Scene> again = scene_from_text(canonical_scene_text(*s));
    ASSERT_TRUE(again.is_ok());
    EXPECT_EQ(again->mesh.fine_radius, s->mesh.fine_radius);
  }
}

// "time.damping": "auto" (the default) damps cracking leapfrog runs at 0.1 and nothing else: a
// fracture-free run has no breaks to ring, and the fourth-order schemes cannot carry the force. It
// stays "auto" in the canonical text, so the job key names the rule; a number, 0 included,
// overrides it under any scheme that allows it.
TEST(SceneParser, DampingAutoDampsCrackingLeapfrogRunsOnly) {
  struct Case {
    const char* text;
    double ratio;
    bool is_auto;
  };
  for (const Case& c :
       {Case{"{}", 0.1, true}, Case{R"({"time": {"damping": "auto"}})", 0.1, true},
        Case{R"({"fracture": {"enabled": false}})", 0, true}, Case{R"({"time": {"scheme": "bilateral"}})", 0, true},
        Case{R"({"time": {"scheme": "pefrl", "damping": 0}})", 0, false}, Case{R"({"time": {"damping": 0}})", 0, false},
        Case{R"({"time": {"damping": 0.25}, "fracture": {"enabled": false}})", 0.25, false}}) {
    SCOPED_TRACE(c.text);
    Result<Scene> s = scene_from_text(c.text);
    ASSERT_TRUE(s.is_ok()) << s.status().to_string();
    EXPECT_EQ(damping_ratio(*s), c.ratio);
    EXPECT_EQ(!s->time.damping, c.is_auto);
    const nlohmann::json written = scene_to_json(*s)["time"]["damping"];
    if (c.is_auto)
      EXPECT_EQ(written, "auto");
    else
      EXPECT_EQ(written.get<double>(), c.ratio);
    Result<Scene> again = scene_from_text(canonical_scene_text(*s));
    ASSERT_TRUE(again.is_ok());
    EXPECT_EQ(again->time.damping, s->time.damping);
  }
  EXPECT_EQ(damping_ratio(Scene{}), kAutoDamping);  // a scene built in C++ is "auto" too
}

TEST(SceneParser, IntegralFloatsAreIntegers) {
  Result<Scene> s = scene_from_text(R"({"mesh": {"seed": 7.0}, "output": {"keep_checkpoints": 1e1}})");
  ASSERT_TRUE(s.is_ok()) << s.status().to_string();
  EXPECT_EQ(s->mesh.seed, 7u);
  EXPECT_EQ(s->output.keep_checkpoints, 10);
  EXPECT_FALSE(scene_from_text(R"({"mesh": {"seed": 9.3e18}})").is_ok());
  EXPECT_FALSE(scene_from_text(R"({"mesh": {"seed": 9223372036854775808.0}})").is_ok());
}

TEST(SceneParser, CompressionTestChoicesRoundTrip) {
  EXPECT_EQ(default_scene().fracture.compression_test, CompressionTest::kNormalStress);
  for (const char* name : {"opening", "normal_stress"}) {
    Result<Scene> s = scene_from_text(std::string(R"({"fracture": {"compression_test": ")") + name + "\"}}");
    ASSERT_TRUE(s.is_ok()) << s.status().to_string();
    EXPECT_EQ(s->fracture.compression_test,
              std::string(name) == "opening" ? CompressionTest::kOpening : CompressionTest::kNormalStress);
    EXPECT_EQ(scene_to_json(*s)["fracture"]["compression_test"], name);
  }
}

TEST(SceneParser, NameLengthCountsCodePoints) {
  std::string two_hundred;
  for (int i = 0; i < 200; ++i) two_hundred += "\xc3\xa9";  // U+00E9, two bytes each
  EXPECT_TRUE(scene_from_json(json{{"name", two_hundred}}).is_ok());
  EXPECT_FALSE(scene_from_json(json{{"name", two_hundred + "x"}}).is_ok());
}

TEST(SceneParser, DeepAndHugeValuesAreDescribedBriefly) {
  // nlohmann's dump() recursed once per level: 100000 nested arrays overflowed the stack.
  const int deep = 100000;
  std::string text = "{\"glass\": " + std::string(deep, '[') + std::string(deep, ']') + "}";
  Result<Scene> s = scene_from_text(text);
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.status().field(), "/glass");
  EXPECT_LT(s.status().message().size(), 200u);
  json big = json::array();
  for (int i = 0; i < 1000000; ++i) big.push_back(1.5);
  EXPECT_LE(io::describe_value(big).size(), 60u);
}

TEST(SceneParser, AbsurdNodeCountIsRefusedQuickly) {
  auto start = std::chrono::steady_clock::now();
  Result<Scene> s = scene_from_text(
      R"({"plate": {"size": [1, 1, 1]}, "impactor": {"edge_distance": 0.5},
          "mesh": {"fine_spacing": 1e-9, "coarse_spacing": 1e-9}})");
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.status().field(), "/mesh/fine_spacing");
  EXPECT_LT(seconds, 5.0);
}
