// The mass-split cache's entries (layout below, little-endian as this engine's hosts are).
#include "io/mass_split_cache.h"

#include <openssl/evp.h>
#include <signal.h>
#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "io/atomic_file.h"
#include "pdsfem/version.h"

namespace pdsfem::io {
namespace {

// magic (16) | key (64 hex) | tets (int64) | omega_max (double) | tet (int64) | d_half (36 doubles)
// | shares (4 tets floats) | CRC-32 of every byte before it (uint32).
static_assert(std::endian::native == std::endian::little, "entries are the host's bytes, little-endian");
constexpr char kMagic[16] = {'p', 'd', 's', 'f', 'e', 'm', '-', 's', 'p', 'l', 'i', 't', '-', 'v', '1', '\n'};
constexpr std::size_t kKeyBytes = 64;
constexpr std::size_t kHeaderBytes = sizeof kMagic + kKeyBytes + 8 + 8 + 8 + 36 * 8;

template <typename T>
void append(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

template <typename T>
T read_at(const std::string& in, std::size_t at) {
  T value;
  std::memcpy(&value, in.data() + at, sizeof value);
  return value;
}

std::uint32_t crc_of(const char* data, std::size_t bytes) {
  return static_cast<std::uint32_t>(crc32_z(0, reinterpret_cast<const Bytef*>(data), bytes));
}

}  // namespace

std::string mass_split_key(const model::Model& m, int iterations) {
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  bool ok = ctx && EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) == 1;
  auto add = [&](const void* data, std::size_t bytes) { ok = ok && EVP_DigestUpdate(ctx.get(), data, bytes) == 1; };
  std::string head = std::string("pdsfem mass split\n") + engine_version() + "\n" +
                     std::to_string(integrate::MassSplitBound::kRevision) + "\n";
  add(head.data(), head.size());
  const std::int64_t counts[2] = {m.nodes, static_cast<std::int64_t>(m.tets.size())};
  const double material[2] = {m.material.lambda, m.material.mu};
  add(&iterations, sizeof iterations);
  add(counts, sizeof counts);
  add(material, sizeof material);
  add(m.tets.data(), m.tets.size() * sizeof(m.tets[0]));
  add(m.grad.data(), m.grad.size() * sizeof(m.grad[0]));
  add(m.mass.data(), m.mass.size() * sizeof(m.mass[0]));
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  ok = ok && EVP_DigestFinal_ex(ctx.get(), digest, &length) == 1 && length == kKeyBytes / 2;
  if (!ok) return {};  // no key: the run balances its split and stores nothing
  std::string hex;
  char byte[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", digest[i]);
    hex += byte;
  }
  return hex;
}

std::string mass_split_path(const std::string& dir, const std::string& key) {
  return dir + "/mass-split-" + key + ".bin";
}

std::optional<integrate::MassSplitBound> load_mass_split(const std::string& dir, const std::string& key,
                                                         std::int64_t tets, std::string* rejected) {
  rejected->clear();
  const std::string path = mass_split_path(dir, key);
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  const std::size_t expected = kHeaderBytes + 16 * static_cast<std::size_t>(tets) + 4;
  if (bytes.size() != expected) {
    *rejected = path + " holds " + std::to_string(bytes.size()) + " bytes, not the " + std::to_string(expected) +
                " of a split of " + std::to_string(tets) + " tets";
    return std::nullopt;
  }
  if (crc_of(bytes.data(), expected - 4) != read_at<std::uint32_t>(bytes, expected - 4)) {
    *rejected = path + " fails its CRC-32";
    return std::nullopt;
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0 || bytes.compare(sizeof kMagic, kKeyBytes, key) != 0 ||
      read_at<std::int64_t>(bytes, sizeof kMagic + kKeyBytes) != tets) {
    *rejected = path + " is not the split of this model";
    return std::nullopt;
  }
  std::size_t at = sizeof kMagic + kKeyBytes + 8;
  const double omega_max = read_at<double>(bytes, at);
  const std::int64_t tet = read_at<std::int64_t>(bytes, at + 8);
  at += 16;
  std::array<double, 36> d_half;
  std::memcpy(d_half.data(), bytes.data() + at, sizeof d_half);
  at += sizeof d_half;
  std::vector<float> shares(4 * static_cast<std::size_t>(tets));
  std::memcpy(shares.data(), bytes.data() + at, shares.size() * sizeof(float));
  return integrate::MassSplitBound::from_parts(std::move(shares), d_half, omega_max, tet);
}

namespace {

std::string host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "host");
  return host;
}

}  // namespace

int prune_stale_temporaries(const std::string& dir, double max_age_seconds) {
  namespace fs = std::filesystem;
  std::string here = ".";  // ".HOST.", built by appends: GCC 12 warns falsely (-Wrestrict) on "." + s + "."
  here.append(host_name()).append(".");
  const auto now = fs::file_time_type::clock::now();
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::size_t tmp = name.find(".bin.tmp.");
    if (name.rfind("mass-split-", 0) != 0 || tmp == std::string::npos) continue;
    const std::string tail = name.substr(tmp + 8);  // ".HOST.PID"
    bool stale = false;
    if (tail.rfind(here, 0) == 0 && tail.size() > here.size() &&
        tail.find_first_not_of("0123456789", here.size()) == std::string::npos) {
      const long pid = std::atol(tail.c_str() + here.size());
      stale = pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;  // this host's, gone
    }
    std::error_code age_ec;
    const auto written = fs::last_write_time(e.path(), age_ec);
    if (!age_ec && std::chrono::duration<double>(now - written).count() > max_age_seconds) stale = true;
    if (stale && fs::remove(e.path(), age_ec)) ++removed;
  }
  return removed;
}

Status store_mass_split(const std::string& dir, const std::string& key, const integrate::MassSplitBound& bound) {
  if (key.size() != kKeyBytes) return Status::internal("a mass-split key is 64 hex digits");
  Status st = make_directories(dir);
  if (!st) return st;
  prune_stale_temporaries(dir);
  std::string out;
  const std::int64_t tets = static_cast<std::int64_t>(bound.shares().size() / 4);
  out.reserve(kHeaderBytes + bound.shares().size() * sizeof(float) + 4);
  out.append(kMagic, sizeof kMagic);
  out += key;
  append(out, tets);
  append(out, bound.omega_max());
  append(out, bound.tet());
  out.append(reinterpret_cast<const char*>(bound.stiffness_root().data()), sizeof(double) * 36);
  out.append(reinterpret_cast<const char*>(bound.shares().data()), bound.shares().size() * sizeof(float));
  append(out, crc_of(out.data(), out.size()));
  // Writers on other machines may share the folder: the temporary is named by host and process.
  const std::string path = mass_split_path(dir, key);
  return write_file_atomically(path, out, path + ".tmp." + host_name() + "." + std::to_string(::getpid()));
}

}  // namespace pdsfem::io
