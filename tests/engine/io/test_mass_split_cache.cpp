// The mass-split cache (io/mass_split_cache.h): a run of a stored mesh reads the split and ends on
// the bits of a run that balanced it; another mesh does not find it; a damaged, truncated or foreign
// entry is refused, recomputed and replaced; a cache that cannot be written costs nothing else.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "io/mass_split_cache.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "pdsfem/simulation.h"

namespace pdsfem {
namespace {

namespace fs = std::filesystem;

Scene small_scene(double velocity = Scene{}.impactor.velocity) {
  Scene s;
  s.name = "mass_split_cache";
  s.plate.size = {40e-6, 30e-6, 30e-6};
  s.mesh.fine_spacing = 2e-6;
  s.mesh.coarse_spacing = 6e-6;
  s.mesh.fine_radius = 10e-6;
  s.impactor.velocity = velocity;
  s.fracture.enabled = true;
  s.time.end_time = 20e-9;
  s.output.pictures = false;
  return s;
}

std::string fresh_dir(const std::string& name) {
  fs::path p = fs::path(::testing::TempDir()) / ("pdsfem_split_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

struct CachedRun {
  nlohmann::json result;
  std::map<std::string, nlohmann::json> events;  // the mass_split events, by name
};

CachedRun run(const Scene& scene, const std::string& cache, int threads = 1) {
  SimulationOptions o;
  o.threads = threads;
  o.cache_dir = cache;
  CachedRun r;
  o.on_event = [&](const nlohmann::json& e) {
    const std::string name = e.value("event", "");
    if (name.rfind("mass_split", 0) == 0) r.events[name] = e;
  };
  auto sim = Simulation::create(scene, o);
  EXPECT_TRUE(sim) << sim.status().to_string();
  if (!sim) return r;
  EXPECT_TRUE((*sim)->run());
  r.result = (*sim)->result();
  return r;
}

std::vector<fs::path> entries(const std::string& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}

TEST(MassSplitCache, ARunOfAStoredMeshReadsItsSplitAndEndsOnTheSameBits) {
  const std::string cache = fresh_dir("same_bits");
  const CachedRun plain = run(small_scene(), "");
  EXPECT_TRUE(plain.events.empty());
  const CachedRun first = run(small_scene(), cache, 2);  // stored from two threads, read on one
  ASSERT_TRUE(first.events.count("mass_split_stored")) << "no entry stored";
  ASSERT_EQ(entries(cache).size(), 1u);
  const CachedRun second = run(small_scene(), cache);
  ASSERT_TRUE(second.events.count("mass_split_cached"));
  EXPECT_EQ(second.events.at("mass_split_cached")["path"], first.events.at("mass_split_stored")["path"]);
  for (const CachedRun* r : {&first, &second}) {
    EXPECT_EQ(r->result["state_hash"], plain.result["state_hash"]);
    EXPECT_EQ(r->result["dt"], plain.result["dt"]);
    EXPECT_EQ(r->result["omega_max"], plain.result["omega_max"]);
  }
  EXPECT_GT(plain.result["broken_facets"].get<long long>(), 0);  // the stored split also checks breaks
  // Another velocity is the same mesh: the same entry, and that run's bits.
  const CachedRun faster = run(small_scene(1.5 * Scene{}.impactor.velocity), cache);
  EXPECT_TRUE(faster.events.count("mass_split_cached"));
  EXPECT_EQ(faster.result["state_hash"], run(small_scene(1.5 * Scene{}.impactor.velocity), "").result["state_hash"]);
  // Another mesh is another entry.
  Scene finer = small_scene();
  finer.mesh.fine_spacing = 1.8e-6;
  const CachedRun other = run(finer, cache);
  EXPECT_TRUE(other.events.count("mass_split_stored"));
  EXPECT_FALSE(other.events.count("mass_split_cached"));
  EXPECT_EQ(entries(cache).size(), 2u);
}

TEST(MassSplitCache, ADamagedTruncatedOrForeignEntryIsRefusedRecomputedAndReplaced) {
  const std::string cache = fresh_dir("damaged");
  const CachedRun plain = run(small_scene(), "");
  const std::string path = run(small_scene(), cache).events.at("mass_split_stored")["path"];
  const std::string good = [&] {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  auto write = [&](const std::string& bytes) { std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes; };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;  // a share's bits
  // Forged entries under a valid CRC-32 (the entry's last four bytes): another model's key, and
  // this model's key over shares that are not its balanced split (every share halved: a split
  // still, but not the one whose omega_max the entry holds).
  auto sealed = [](std::string bytes) {
    const auto crc =
        static_cast<std::uint32_t>(crc32_z(0, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size() - 4));
    std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
    return bytes;
  };
  std::string foreign = good;
  foreign[20] = foreign[20] == 'a' ? 'b' : 'a';
  std::string halved = good;
  constexpr std::size_t kShares = 16 + 64 + 24 + 36 * 8;  // the header before the shares
  for (std::size_t at = kShares; at + 4 < halved.size(); at += 4) {
    float share;
    std::memcpy(&share, halved.data() + at, 4);
    share *= 0.5f;
    std::memcpy(halved.data() + at, &share, 4);
  }
  const std::pair<std::string, std::string> cases[] = {{flipped, "CRC-32"},
                                                       {good.substr(0, good.size() - 100), "bytes"},
                                                       {sealed(foreign), "not the split of this model"},
                                                       {sealed(halved), "not a bound of this model"}};
  for (const auto& [bytes, why] : cases) {
    write(bytes);
    const CachedRun r = run(small_scene(), cache);
    ASSERT_TRUE(r.events.count("mass_split_rejected")) << why;
    EXPECT_NE(r.events.at("mass_split_rejected")["reason"].get<std::string>().find(why), std::string::npos)
        << r.events.at("mass_split_rejected");
    EXPECT_TRUE(r.events.count("mass_split_stored")) << why;
    EXPECT_EQ(r.result["state_hash"], plain.result["state_hash"]) << why;
    EXPECT_TRUE(run(small_scene(), cache).events.count("mass_split_cached")) << why << ": not replaced";
  }
}

TEST(MassSplitCache, ACacheThatCannotBeWrittenCostsTheRunNothingButTheTime) {
  const std::string parent = fresh_dir("unwritable");
  const std::string blocked = parent + "/file";
  std::ofstream(blocked) << "not a folder";
  const CachedRun r = run(small_scene(), blocked + "/cache");
  ASSERT_TRUE(r.events.count("mass_split_not_stored"));
  EXPECT_EQ(r.result["state_hash"], run(small_scene(), "").result["state_hash"]);
}

// A writer killed mid-write leaves its temporary behind; the next store removes this host's whose
// process is gone and anyone's older than a day, and keeps those a writer may still finish.
TEST(MassSplitCache, AStoreRemovesTheTemporariesOfDeadWritersAndKeepsTheLiveOnes) {
  const std::string cache = fresh_dir("stale");
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  const pid_t gone = ::fork();  // a pid that surely has no process: a child that has exited and been reaped
  if (gone == 0) ::_exit(0);
  ASSERT_GT(gone, 0);
  ASSERT_EQ(::waitpid(gone, nullptr, 0), gone);
  const std::string key(64, 'a');
  const std::string stem = cache + "/mass-split-" + key + ".bin.tmp.";
  const std::string dead = stem + host + "." + std::to_string(gone);
  const std::string live = stem + host + "." + std::to_string(::getpid());
  const std::string elsewhere = stem + "another-host.1";      // its writer cannot be checked from here
  const std::string old_elsewhere = stem + "another-host.2";  // ... but no write takes a day
  const std::string not_ours = cache + "/notes.txt.tmp." + host + "." + std::to_string(gone);  // not an entry's
  for (const std::string& f : {dead, live, elsewhere, old_elsewhere, not_ours}) std::ofstream(f) << "partial";
  fs::last_write_time(old_elsewhere, fs::file_time_type::clock::now() - std::chrono::hours(25));
  EXPECT_EQ(io::prune_stale_temporaries(cache), 2);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(old_elsewhere));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(elsewhere));
  EXPECT_TRUE(fs::exists(not_ours));
  // A run's store prunes too: plant a dead writer's temporary again, then store.
  std::ofstream(dead) << "partial";
  const CachedRun r = run(small_scene(), cache);
  ASSERT_TRUE(r.events.count("mass_split_stored"));
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
}

TEST(MassSplitCache, TheKeyChangesWithEveryInputOfTheBalancing) {
  const Scene s = small_scene();
  Result<Mesh> mesh = build_mesh(s);
  ASSERT_TRUE(mesh);
  const model::Model base = model::build_model(s, *mesh);
  const int rounds = integrate::MassSplitBound::kRounds;
  const std::string key = io::mass_split_key(base, rounds);
  EXPECT_EQ(key.size(), 64u);
  EXPECT_EQ(io::mass_split_key(model::build_model(s, *mesh), rounds), key);  // rebuilt: the same
  EXPECT_NE(io::mass_split_key(base, rounds - 1), key);
  auto changed = [&](auto&& change) {
    model::Model m = base;
    change(m);
    return io::mass_split_key(m, rounds);
  };
  EXPECT_NE(changed([](model::Model& m) { m.mass[7] = std::nextafter(m.mass[7], 1.0); }), key);
  EXPECT_NE(changed([](model::Model& m) { m.grad[11].g[4] = std::nextafter(m.grad[11].g[4], 0.0); }), key);
  EXPECT_NE(changed([](model::Model& m) { std::swap(m.tets[3][1], m.tets[3][2]); }), key);
  EXPECT_NE(changed([](model::Model& m) { m.material.mu *= 1 + 1e-15; }), key);
  EXPECT_NE(changed([](model::Model& m) { m.material.lambda *= 1 + 1e-15; }), key);
  // The velocity is not an input: the velocities of a Table 2 row share the entry.
  Scene faster = s;
  faster.impactor.velocity = 500;
  EXPECT_EQ(io::mass_split_key(model::build_model(faster, *build_mesh(faster)), rounds), key);
}

}  // namespace
}  // namespace pdsfem
