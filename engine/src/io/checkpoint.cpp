// The HDF5 checkpoint writer and reader (layout: checkpoint_format.md). Integrity has two layers:
// the trailer after HDF5's last byte holds a CRC-32 of the whole file, so truncation or any changed
// byte is caught before HDF5 parses anything; each dataset's CRC-32 attribute then proves the
// arrays handed to the state are the ones the writer had (and lets h5py users check them).
#include "io/checkpoint.h"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <new>
#include <regex>

#include "io/atomic_file.h"
#include "io/quiet_hdf5.h"

namespace pdsfem::io {

std::int64_t fault_number(const char* stage) {
  const char* spec = std::getenv("PDSFEM_FAULT");
  if (!spec) return -1;
  std::string s = spec;
  std::int64_t n = 1;
  if (auto colon = s.find(':'); colon != std::string::npos) n = std::atoll(s.c_str() + colon + 1), s.resize(colon);
  return s == stage ? n : -1;
}

namespace {

constexpr char kFormatName[] = "pdsfem-checkpoint";
constexpr char kTrailerMagic[16] = {'p', 'd', 's', 'f', 'e', 'm', '-', 'c', 'k', 'p', 't', '-', 'e', 'n', 'd', '\n'};
constexpr std::size_t kTrailerBytes = 32;
constexpr char kEnergyColumns[] =
    "time,kinetic_glass,kinetic_sphere,strain,fracture,contact_loss,break_loss,damping_loss";
constexpr hsize_t kEnergyCount = 8;
static_assert(sizeof(sim::EnergySample) == kEnergyCount * sizeof(double), "energy_history is stored as [n, 8] doubles");
static_assert(sizeof(model::TetGradient) == 10 * sizeof(double), "grad is stored as [k, 10] doubles");

std::uint32_t crc32_of(const void* data, std::size_t bytes, std::uint32_t crc = 0) {
  return static_cast<std::uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), bytes));
}

// ---- test-only fault injection -------------------------------------------------------------

std::atomic<int> g_writes{0};

// _exit(86) at `stage` when PDSFEM_FAULT names it for this write (see checkpoint.h).
void fault_point(int write_index, const char* stage) {
  if (fault_number(stage) == write_index) ::_exit(86);
}

// ---- HDF5 plumbing ---------------------------------------------------------------------------

// Owns one HDF5 id.
class H5Id {
 public:
  H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H5Id() { reset(); }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  herr_t reset() {
    herr_t rc = 0;
    if (id_ >= 0) rc = close_(id_);
    id_ = -1;
    return rc;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

herr_t innermost_error(unsigned, const H5E_error2_t* e, void* out) {
  auto* s = static_cast<std::string*>(out);
  if (s->empty() && e->desc) *s = e->desc;
  return 0;
}

// The most specific message on HDF5's error stack, shortened to its errno text when it has one.
std::string hdf5_error() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost_error, &desc);
  H5Eclear2(H5E_DEFAULT);
  const std::string key = "error message = '";
  if (auto p = desc.find(key); p != std::string::npos) {
    auto q = desc.find('\'', p + key.size());
    return desc.substr(p + key.size(), q == std::string::npos ? std::string::npos : q - p - key.size());
  }
  return desc.empty() ? "HDF5 error" : desc;
}

struct WriteError {
  std::string what;
};

void check(herr_t rc, const std::string& what) {
  if (rc < 0) throw WriteError{what + ": " + hdf5_error()};
}
hid_t check_id(hid_t id, const std::string& what) {
  if (id < 0) throw WriteError{what + ": " + hdf5_error()};
  return id;
}

template <typename T>
hid_t file_type();
template <>
hid_t file_type<double>() {
  return H5T_IEEE_F64LE;
}
template <>
hid_t file_type<std::int64_t>() {
  return H5T_STD_I64LE;
}
template <>
hid_t file_type<std::int32_t>() {
  return H5T_STD_I32LE;
}
template <>
hid_t file_type<std::uint32_t>() {
  return H5T_STD_U32LE;
}
template <>
hid_t file_type<std::uint8_t>() {
  return H5T_STD_U8LE;
}
template <typename T>
hid_t memory_type();
template <>
hid_t memory_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t memory_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t memory_type<std::int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t memory_type<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t memory_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}

// ---- writing ---------------------------------------------------------------------------------

template <typename T>
void write_attr(hid_t obj, const char* name, const T* values, hsize_t count) {
  H5Id space(check_id(count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), name), H5Sclose);
  H5Id attr(check_id(H5Acreate2(obj, name, file_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT), name), H5Aclose);
  check(H5Awrite(attr.get(), memory_type<T>(), values), name);
}
template <typename T>
void write_attr(hid_t obj, const char* name, T value) {
  write_attr(obj, name, &value, 1);
}

void write_string_attr(hid_t obj, const char* name, const std::string& value) {
  H5Id type(check_id(H5Tcopy(H5T_C_S1), name), H5Tclose);
  check(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), name);
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), name);
  H5Id space(check_id(H5Screate(H5S_SCALAR), name), H5Sclose);
  H5Id attr(check_id(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), name), H5Aclose);
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attr.get(), type.get(), padded.data()), name);
}

// A dataset of `rows` x `cols` values (cols 0: one-dimensional) with its CRC-32 attribute.
template <typename T>
void write_dataset(hid_t group, const char* name, const T* data, hsize_t rows, hsize_t cols = 0) {
  hsize_t dims[2] = {rows, cols};
  H5Id space(check_id(H5Screate_simple(cols ? 2 : 1, dims, nullptr), name), H5Sclose);
  H5Id set(check_id(H5Dcreate2(group, name, file_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name),
           H5Dclose);
  const std::size_t count = rows * std::max<hsize_t>(1, cols);
  if (count > 0) check(H5Dwrite(set.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
  write_attr<std::uint32_t>(set.get(), "crc32", crc32_of(data, count * sizeof(T)));
}
template <typename T>
void write_vector(hid_t group, const char* name, const std::vector<T>& v) {
  write_dataset(group, name, v.data(), v.size());
}

void write_scene(hid_t file, const std::string& text) {
  H5Id type(check_id(H5Tcopy(H5T_C_S1), "scene"), H5Tclose);
  check(H5Tset_size(type.get(), text.size()), "scene");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "scene");
  H5Id space(check_id(H5Screate(H5S_SCALAR), "scene"), H5Sclose);
  H5Id set(check_id(H5Dcreate2(file, "scene", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "scene"),
           H5Dclose);
  check(H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), "scene");
  write_attr<std::uint32_t>(set.get(), "crc32", crc32_of(text.data(), text.size()));
}

H5Id make_group(hid_t parent, const char* name) {
  return H5Id(check_id(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name), H5Gclose);
}

void write_state(hid_t file, const sim::State& s) {
  H5Id g = make_group(file, "state");
  const hid_t h = g.get();
  write_dataset(h, "u", s.u.data(), s.u.size() / 3, 3);
  write_dataset(h, "v", s.v.data(), s.v.size() / 3, 3);
  write_dataset(h, "f", s.f.data(), s.f.size() / 3, 3);
  write_vector(h, "broken", s.broken);
  write_vector(h, "break_step", s.break_step);
  write_vector(h, "break_edge", s.break_edge);
  write_dataset(h, "sphere_position", s.sphere.position.data(), 3);
  write_dataset(h, "sphere_velocity", s.sphere.velocity.data(), 3);
  write_vector(h, "force_history", s.force_history);
  write_dataset(h, "energy_history", reinterpret_cast<const double*>(s.energy_history.data()), s.energy_history.size(),
                kEnergyCount);
  if (!s.damping_work.empty()) {  // a damped run (damping ratio > 0)
    write_dataset(h, "damping_force", s.damping_force.data(), s.damping_force.size() / 3, 3);
    write_dataset(h, "damping_work", s.damping_work.data(), s.damping_work.size() / 3, 3);
  }
  H5Id e(check_id(H5Dopen2(h, "energy_history", H5P_DEFAULT), "energy_history"), H5Dclose);
  write_string_attr(e.get(), "columns", kEnergyColumns);
  write_attr<std::uint8_t>(h, "forces_valid", s.forces_valid ? 1 : 0);
  write_attr<std::int64_t>(h, "step", s.step);
  write_attr(h, "time", s.time);
  write_attr<std::int64_t>(h, "broken_count", s.broken_count);
  write_attr(h, "broken_area", s.broken_area);
  write_attr(h, "last_break_time", s.last_break_time);
  write_attr(h, "initial_energy", s.initial_energy);
  write_attr(h, "fracture_energy", s.fracture_energy);
  write_attr(h, "break_loss", s.break_loss);
  write_attr(h, "contact_loss", s.contact_loss);
  write_attr(h, "first_contact_time", s.first_contact_time);
  write_attr(h, "last_contact_time", s.last_contact_time);
  write_attr(h, "separation_time", s.separation_time);
  write_attr(h, "next_sample_time", s.next_sample_time);
}

void write_contents(hid_t file, const CheckpointMeta& c, const sim::State& state) {
  write_string_attr(file, "format", kFormatName);
  write_attr<std::int32_t>(file, "format_version", c.format_version);
  write_string_attr(file, "engine_version", c.engine_version);
  write_attr<std::int64_t>(file, "step", state.step);
  write_attr(file, "time", state.time);
  write_attr(file, "dt", c.dt);
  write_scene(file, c.scene_json);
  {
    H5Id g = make_group(file, "mesh");
    write_attr<std::int64_t>(g.get(), "nodes", c.mesh.nodes);
    write_attr<std::int64_t>(g.get(), "tets", c.mesh.tets);
    write_attr<std::int64_t>(g.get(), "edges", c.mesh.edges);
    write_attr<std::uint32_t>(g.get(), "content_crc32", c.mesh.crc32.data(), 4);
  }
  write_state(file, state);
  {
    H5Id g = make_group(file, "model");
    write_vector(g.get(), "patched_tets", c.grad.tets);
    write_dataset(g.get(), "patched_grad", reinterpret_cast<const double*>(c.grad.grad.data()), c.grad.grad.size(), 10);
  }
  {
    H5Id g = make_group(file, "wall");
    write_attr(g.get(), "run_seconds", c.wall.run_seconds);
    H5Id stages = make_group(g.get(), "stage_seconds");
    for (const auto& [name, seconds] : c.wall.stage_seconds) write_attr(stages.get(), name.c_str(), seconds);
  }
}

Status errno_status(const std::string& what, const std::string& path) {
  return Status::io(what + " " + path + ": " + std::strerror(errno));
}

// CRC-32 of the first `bytes` bytes of an open file.
bool crc_of_file(int fd, std::uint64_t bytes, std::uint32_t* crc) {
  std::vector<unsigned char> buf(std::size_t{4} << 20);
  std::uint32_t c = 0;
  for (std::uint64_t at = 0; at < bytes;) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(buf.size(), bytes - at));
    ssize_t n = ::pread(fd, buf.data(), want, static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    c = crc32_of(buf.data(), static_cast<std::size_t>(n), c);
    at += static_cast<std::uint64_t>(n);
  }
  *crc = c;
  return true;
}

void encode_trailer(std::uint64_t body, std::uint32_t crc, unsigned char out[kTrailerBytes]) {
  std::memcpy(out, kTrailerMagic, 16);
  for (int i = 0; i < 8; ++i) out[16 + i] = static_cast<unsigned char>(body >> (8 * i));
  for (int i = 0; i < 4; ++i) out[24 + i] = static_cast<unsigned char>(crc >> (8 * i));
  const std::uint32_t self = crc32_of(out, 28);
  for (int i = 0; i < 4; ++i) out[28 + i] = static_cast<unsigned char>(self >> (8 * i));
}

// Appends the trailer to a closed HDF5 file; leaves fd open for the fsync.
Status seal(int fd, const std::string& path) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return errno_status("cannot stat", path);
  const auto body = static_cast<std::uint64_t>(st.st_size);
  std::uint32_t crc = 0;
  if (!crc_of_file(fd, body, &crc)) return errno_status("cannot read back", path);
  unsigned char trailer[kTrailerBytes];
  encode_trailer(body, crc, trailer);
  std::size_t done = 0;
  while (done < kTrailerBytes) {
    ssize_t n = ::pwrite(fd, trailer + done, kTrailerBytes - done, static_cast<off_t>(body + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return errno_status("cannot write the trailer of", path);
    done += static_cast<std::size_t>(n);
  }
  return Status::ok();
}

// The in-memory file grows by its increment, each growth a realloc (and a copy) of all of it, so
// the increment is the whole file's expected size: one allocation for any checkpoint.
std::size_t expected_image_bytes(const CheckpointMeta& c, const sim::State& s) {
  auto bytes = [](const auto& v) { return v.size() * sizeof(v[0]); };
  return bytes(s.u) + bytes(s.v) + bytes(s.f) + bytes(s.broken) + bytes(s.break_step) + bytes(s.break_edge) +
         bytes(s.force_history) + bytes(s.energy_history) + bytes(s.damping_force) + bytes(s.damping_work) +
         bytes(c.grad.tets) + bytes(c.grad.grad) + c.scene_json.size() + (std::size_t{1} << 20);  // + metadata
}

// The checkpoint's HDF5 bytes, built in memory (the core driver without a backing store). HDF5
// then never writes to a file: a full disk is a failed write(2) of ours, with its errno, rather
// than a failed H5Fclose, which leaves the file open inside the library (its exit handler then
// crashes flushing it again, and the unlinked .tmp keeps its blocks while the process lives).
Result<std::string> hdf5_image(const CheckpointMeta& c, const sim::State& state, const std::string& path) {
  const QuietHdf5 quiet;  // errors become a Status; the caller's handler comes back after
  try {
    H5Id fapl(check_id(H5Pcreate(H5P_FILE_ACCESS), "file access list"), H5Pclose);
    check(H5Pset_fapl_core(fapl.get(), expected_image_bytes(c, state), 0), "in-memory file");
    // HDF5's default (oldest) file format, whose superblock has no checksum: an image of an open
    // file in a checksummed format (1.8 or 1.10) fails its superblock checksum when read back, since
    // H5Fget_file_image clears the open-for-write flags in the copy but not the checksum (HDF5
    // 1.10.8). Every byte is still covered: the trailer's CRC-32 is of the whole file.
    H5Id file(check_id(H5Fcreate("checkpoint.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), "create"), H5Fclose);
    write_contents(file.get(), c, state);
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush");
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    if (size <= 0) throw WriteError{"image size: " + hdf5_error()};
    std::string bytes(static_cast<std::size_t>(size), '\0');
    if (H5Fget_file_image(file.get(), bytes.data(), bytes.size()) != size) throw WriteError{"image: " + hdf5_error()};
    check(file.reset(), "close");
    return bytes;
  } catch (const WriteError& e) {
    return Status::io("cannot build the image of checkpoint " + path + ": " + e.what);
  } catch (const std::bad_alloc&) {
    return Status::io("cannot build the image of checkpoint " + path + ": out of memory");
  }
}

// Writes bytes [begin, end) of `image` at the file's offset.
Status write_bytes(int fd, const std::string& image, std::size_t begin, std::size_t end, const std::string& tmp) {
  for (std::size_t done = begin; done < end;) {
    ssize_t n = ::write(fd, image.data() + done, end - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;  // write(2) of a regular file makes progress or sets errno
      return errno_status("cannot write", tmp);
    }
    done += static_cast<std::size_t>(n);
  }
  return Status::ok();
}

// Creates tmp and writes `image` to it, in two halves: the fault stage after_data lies between
// them, where a crash leaves a partly written file.
Status write_image(const std::string& tmp, const std::string& image, int write_index) {
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errno_status("cannot create", tmp);
  fault_point(write_index, "after_create");
  const std::size_t half = image.size() / 2;
  Status st = write_bytes(fd, image, 0, half, tmp);
  if (st) fault_point(write_index, "after_data");
  if (st) st = write_bytes(fd, image, half, image.size(), tmp);
  if (::close(fd) != 0 && st) st = errno_status("cannot close", tmp);
  return st;
}

// Seals, fsyncs and renames tmp onto path, then fsyncs the folder.
Status commit_file(const std::string& tmp, const std::string& path, int write_index) {
  int fd = ::open(tmp.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return errno_status("cannot reopen", tmp);
  Status st = seal(fd, tmp);
  if (st) fault_point(write_index, "after_trailer");
  if (st && ::fsync(fd) != 0) st = errno_status("cannot fsync", tmp);
  if (::close(fd) != 0 && st) st = errno_status("cannot close", tmp);
  if (!st) return st;
  fault_point(write_index, "after_fsync");
  if (::rename(tmp.c_str(), path.c_str()) != 0) return errno_status("cannot rename onto", path);
  fault_point(write_index, "after_rename");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return fsync_directory(dir.empty() ? "." : dir);
}

// ---- reading ---------------------------------------------------------------------------------

struct ReadError {
  ErrorCode code;
  std::string what;
};

[[noreturn]] void corrupt(const std::string& what) { throw ReadError{ErrorCode::kCorrupt, what}; }
hid_t need(hid_t id, const std::string& what) {
  if (id < 0) corrupt(what + ": " + hdf5_error());
  return id;
}
void need(herr_t rc, const std::string& what) {
  if (rc < 0) corrupt(what + ": " + hdf5_error());
}

template <typename T>
T read_attr(hid_t obj, const char* name, const std::string& where) {
  H5Id attr(need(H5Aopen(obj, name, H5P_DEFAULT), "missing attribute " + where + "@" + name), H5Aclose);
  H5Id space(need(H5Aget_space(attr.get()), where + "@" + name), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) corrupt("attribute " + where + "@" + name + " is not a scalar");
  T value{};
  need(H5Aread(attr.get(), memory_type<T>(), &value), "attribute " + where + "@" + name);
  return value;
}

template <typename T, std::size_t N>
std::array<T, N> read_attr_array(hid_t obj, const char* name, const std::string& where) {
  H5Id attr(need(H5Aopen(obj, name, H5P_DEFAULT), "missing attribute " + where + "@" + name), H5Aclose);
  H5Id space(need(H5Aget_space(attr.get()), where + "@" + name), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(N))
    corrupt("attribute " + where + "@" + name + " has the wrong size");
  std::array<T, N> values{};
  need(H5Aread(attr.get(), memory_type<T>(), values.data()), "attribute " + where + "@" + name);
  return values;
}

std::string read_string_attr(hid_t obj, const char* name, const std::string& where) {
  H5Id attr(need(H5Aopen(obj, name, H5P_DEFAULT), "missing attribute " + where + "@" + name), H5Aclose);
  H5Id type(need(H5Aget_type(attr.get()), where + "@" + name), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0)
    corrupt("attribute " + where + "@" + name + " is not a fixed-length string");
  std::string value(H5Tget_size(type.get()), '\0');
  need(H5Aread(attr.get(), type.get(), value.data()), "attribute " + where + "@" + name);
  value.resize(std::strlen(value.c_str()));
  return value;
}

// Reads dataset `name` of `rows` x `cols` values (rows < 0: any) and verifies its CRC-32.
template <typename T>
std::vector<T> read_dataset(hid_t group, const std::string& where, const char* name, std::int64_t rows,
                            hsize_t cols = 0) {
  const std::string path = where + "/" + name;
  H5Id set(need(H5Dopen2(group, name, H5P_DEFAULT), "missing dataset " + path), H5Dclose);
  H5Id space(need(H5Dget_space(set.get()), path), H5Sclose);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank != (cols ? 2 : 1)) corrupt("dataset " + path + " has rank " + std::to_string(rank));
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if ((rows >= 0 && dims[0] != static_cast<hsize_t>(rows)) || (cols && dims[1] != cols))
    corrupt("dataset " + path + " has " + std::to_string(dims[0]) + " rows, expected " + std::to_string(rows));
  std::vector<T> out(dims[0] * std::max<hsize_t>(1, cols));
  if (!out.empty())
    need(H5Dread(set.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read " + path);
  const auto stored = read_attr<std::uint32_t>(set.get(), "crc32", path);
  if (crc32_of(out.data(), out.size() * sizeof(T)) != stored) corrupt("checksum mismatch in dataset " + path);
  return out;
}

std::string read_scene(hid_t file) {
  H5Id set(need(H5Dopen2(file, "scene", H5P_DEFAULT), "missing dataset /scene"), H5Dclose);
  H5Id type(need(H5Dget_type(set.get()), "/scene"), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0)
    corrupt("dataset /scene is not a fixed-length string");
  std::string text(H5Tget_size(type.get()), '\0');
  need(H5Dread(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), "read /scene");
  if (crc32_of(text.data(), text.size()) != read_attr<std::uint32_t>(set.get(), "crc32", "/scene"))
    corrupt("checksum mismatch in dataset /scene");
  return text;
}

template <typename T, std::size_t N>
std::array<T, N> to_array(const std::vector<T>& v) {
  std::array<T, N> a{};
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

void read_state(hid_t file, const MeshDigest& mesh, sim::State& s) {
  H5Id g(need(H5Gopen2(file, "state", H5P_DEFAULT), "missing group /state"), H5Gclose);
  const hid_t h = g.get();
  s.u = read_dataset<double>(h, "/state", "u", mesh.nodes, 3);
  s.v = read_dataset<double>(h, "/state", "v", mesh.nodes, 3);
  s.f = read_dataset<double>(h, "/state", "f", mesh.nodes, 3);
  s.broken = read_dataset<std::uint8_t>(h, "/state", "broken", mesh.edges);
  s.break_step = read_dataset<std::int64_t>(h, "/state", "break_step", -1);
  s.break_edge = read_dataset<std::int32_t>(h, "/state", "break_edge", static_cast<std::int64_t>(s.break_step.size()));
  s.sphere.position = to_array<double, 3>(read_dataset<double>(h, "/state", "sphere_position", 3));
  s.sphere.velocity = to_array<double, 3>(read_dataset<double>(h, "/state", "sphere_velocity", 3));
  s.force_history = read_dataset<double>(h, "/state", "force_history", -1);
  std::vector<double> energy = read_dataset<double>(h, "/state", "energy_history", -1, kEnergyCount);
  s.energy_history.resize(energy.size() / kEnergyCount);
  std::memcpy(s.energy_history.data(), energy.data(), energy.size() * sizeof(double));
  // Present exactly when the run is damped; the simulation checks that against its scene.
  if (H5Lexists(h, "damping_work", H5P_DEFAULT) > 0) {
    s.damping_force = read_dataset<double>(h, "/state", "damping_force", mesh.nodes, 3);
    s.damping_work = read_dataset<double>(h, "/state", "damping_work", mesh.nodes, 3);
  }
  s.forces_valid = read_attr<std::uint8_t>(h, "forces_valid", "/state") != 0;
  s.step = read_attr<std::int64_t>(h, "step", "/state");
  s.time = read_attr<double>(h, "time", "/state");
  s.broken_count = read_attr<std::int64_t>(h, "broken_count", "/state");
  s.broken_area = read_attr<double>(h, "broken_area", "/state");
  s.last_break_time = read_attr<double>(h, "last_break_time", "/state");
  s.initial_energy = read_attr<double>(h, "initial_energy", "/state");
  s.fracture_energy = read_attr<double>(h, "fracture_energy", "/state");
  s.break_loss = read_attr<double>(h, "break_loss", "/state");
  s.contact_loss = read_attr<double>(h, "contact_loss", "/state");
  s.first_contact_time = read_attr<double>(h, "first_contact_time", "/state");
  s.last_contact_time = read_attr<double>(h, "last_contact_time", "/state");
  s.separation_time = read_attr<double>(h, "separation_time", "/state");
  s.next_sample_time = read_attr<double>(h, "next_sample_time", "/state");
}

void read_contents(hid_t file, Checkpoint& checkpoint) {
  CheckpointMeta& c = checkpoint.meta;
  if (read_string_attr(file, "format", "/") != kFormatName) corrupt("not a pdsfem checkpoint (attribute /@format)");
  c.format_version = read_attr<std::int32_t>(file, "format_version", "/");
  if (c.format_version != kCheckpointFormatVersion)
    throw ReadError{ErrorCode::kUnsupported, "checkpoint format version " + std::to_string(c.format_version) +
                                                 " is unknown to this build, which reads version " +
                                                 std::to_string(kCheckpointFormatVersion)};
  c.engine_version = read_string_attr(file, "engine_version", "/");
  c.dt = read_attr<double>(file, "dt", "/");
  c.scene_json = read_scene(file);
  {
    H5Id g(need(H5Gopen2(file, "mesh", H5P_DEFAULT), "missing group /mesh"), H5Gclose);
    c.mesh.nodes = read_attr<std::int64_t>(g.get(), "nodes", "/mesh");
    c.mesh.tets = read_attr<std::int64_t>(g.get(), "tets", "/mesh");
    c.mesh.edges = read_attr<std::int64_t>(g.get(), "edges", "/mesh");
    c.mesh.crc32 = read_attr_array<std::uint32_t, 4>(g.get(), "content_crc32", "/mesh");
    if (c.mesh.nodes < 0 || c.mesh.tets < 0 || c.mesh.edges < 0) corrupt("negative counts in /mesh");
  }
  read_state(file, c.mesh, checkpoint.state);
  if (read_attr<std::int64_t>(file, "step", "/") != checkpoint.state.step) corrupt("/@step differs from /state@step");
  {
    H5Id g(need(H5Gopen2(file, "model", H5P_DEFAULT), "missing group /model"), H5Gclose);
    c.grad.tets = read_dataset<std::int64_t>(g.get(), "/model", "patched_tets", -1);
    std::vector<double> grad =
        read_dataset<double>(g.get(), "/model", "patched_grad", static_cast<std::int64_t>(c.grad.tets.size()), 10);
    c.grad.grad.resize(c.grad.tets.size());
    std::memcpy(c.grad.grad.data(), grad.data(), grad.size() * sizeof(double));
    for (std::int64_t t : c.grad.tets)
      if (t < 0 || t >= c.mesh.tets) corrupt("/model/patched_tets holds a tet id out of range");
  }
  {
    H5Id g(need(H5Gopen2(file, "wall", H5P_DEFAULT), "missing group /wall"), H5Gclose);
    c.wall.run_seconds = read_attr<double>(g.get(), "run_seconds", "/wall");
    H5Id stages(need(H5Gopen2(g.get(), "stage_seconds", H5P_DEFAULT), "missing group /wall/stage_seconds"), H5Gclose);
    H5O_info_t info{};
    need(H5Oget_info2(stages.get(), &info, H5O_INFO_NUM_ATTRS), "/wall/stage_seconds");
    for (hsize_t i = 0; i < info.num_attrs; ++i) {  // in name order: a stage is found by its name
      const auto name_of = [&](char* out, std::size_t size) {
        return H5Aget_name_by_idx(stages.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, out, size, H5P_DEFAULT);
      };
      const ssize_t size = name_of(nullptr, 0);
      if (size <= 0) corrupt("/wall/stage_seconds: attribute " + std::to_string(i) + " has no name");
      std::string name(static_cast<std::size_t>(size), '\0');
      need(static_cast<herr_t>(name_of(name.data(), name.size() + 1)), "/wall/stage_seconds");
      c.wall.stage_seconds.emplace_back(name, read_attr<double>(stages.get(), name.c_str(), "/wall/stage_seconds"));
    }
  }
}

// Checks the trailer and the whole-file CRC before HDF5 parses a byte.
Status verify_trailer(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno_status("cannot open", path);
  struct stat st {};
  Status result = Status::ok();
  unsigned char trailer[kTrailerBytes];
  if (::fstat(fd, &st) != 0) {
    result = errno_status("cannot stat", path);
  } else if (static_cast<std::uint64_t>(st.st_size) < kTrailerBytes) {
    result = Status::corrupt("file of " + std::to_string(st.st_size) + " bytes is too short for a checkpoint");
  } else if (::pread(fd, trailer, kTrailerBytes, st.st_size - static_cast<off_t>(kTrailerBytes)) !=
             static_cast<ssize_t>(kTrailerBytes)) {
    result = errno_status("cannot read the trailer of", path);
  } else {
    const std::uint64_t body = static_cast<std::uint64_t>(st.st_size) - kTrailerBytes;
    std::uint64_t stored_body = 0;
    std::uint32_t stored_crc = 0, stored_self = 0;
    for (int i = 0; i < 8; ++i) stored_body |= std::uint64_t{trailer[16 + i]} << (8 * i);
    for (int i = 0; i < 4; ++i) stored_crc |= std::uint32_t{trailer[24 + i]} << (8 * i);
    for (int i = 0; i < 4; ++i) stored_self |= std::uint32_t{trailer[28 + i]} << (8 * i);
    std::uint32_t crc = 0;
    if (std::memcmp(trailer, kTrailerMagic, 16) != 0 || crc32_of(trailer, 28) != stored_self)
      result = Status::corrupt("no valid trailer (the write did not finish, or the file was truncated or changed)");
    else if (stored_body != body)
      result = Status::corrupt("file is " + std::to_string(st.st_size) + " bytes, the trailer says " +
                               std::to_string(stored_body + kTrailerBytes) + " (truncated or extended)");
    else if (!crc_of_file(fd, body, &crc))
      result = errno_status("cannot read", path);
    else if (crc != stored_crc)
      result = Status::corrupt("whole-file checksum mismatch (a byte changed after the write)");
  }
  ::close(fd);
  return result;
}

}  // namespace

MeshDigest mesh_digest(const Mesh& mesh, std::int64_t edges) {
  MeshDigest d;
  d.nodes = mesh.node_count();
  d.tets = mesh.tet_count();
  d.edges = edges;
  d.crc32 = {crc32_of(mesh.x.data(), mesh.x.size() * sizeof(double)),
             crc32_of(mesh.y.data(), mesh.y.size() * sizeof(double)),
             crc32_of(mesh.z.data(), mesh.z.size() * sizeof(double)),
             crc32_of(mesh.tets.data(), mesh.tets.size() * sizeof(mesh.tets[0]))};
  return d;
}

GradPatch grad_patch(const model::Model& m, const std::vector<std::uint8_t>& broken) {
  GradPatch p;
  for (std::size_t e = 0; e < broken.size(); ++e) {
    if (!broken[e]) continue;
    for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k)
      p.tets.push_back(m.edge_facets[k] / 6);
  }
  std::sort(p.tets.begin(), p.tets.end());
  p.tets.erase(std::unique(p.tets.begin(), p.tets.end()), p.tets.end());
  p.grad.reserve(p.tets.size());
  for (std::int64_t t : p.tets) p.grad.push_back(m.grad[t]);
  return p;
}

Status write_checkpoint_file(const std::string& path, const CheckpointMeta& meta, const sim::State& state) {
  const int write_index = ++g_writes;
  const std::string tmp = path + ".tmp";
  Status st = Status::ok();
  {
    Result<std::string> image = hdf5_image(meta, state, path);
    if (!image) return image.status();
    st = write_image(tmp, *image, write_index);
  }  // the image's memory is given back before the commit reads the file
  if (st) fault_point(write_index, "after_close");
  if (st) st = commit_file(tmp, path, write_index);
  if (!st) ::unlink(tmp.c_str());
  return st;
}

Result<Checkpoint> read_checkpoint_file(const std::string& path) {
  Status trailer = verify_trailer(path);
  if (!trailer) return trailer;
  const QuietHdf5 quiet;  // errors become a Status; the caller's handler comes back after
  Checkpoint c;
  try {
    H5Id file(need(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "not an HDF5 file"), H5Fclose);
    read_contents(file.get(), c);
  } catch (const ReadError& e) {
    return Status(e.code, e.what);
  }
  return c;
}

std::string checkpoint_file_name(std::int64_t step) { return "ckpt-" + std::to_string(step) + ".h5"; }

CheckpointListing list_checkpoints(const std::string& dir) {
  CheckpointListing out;
  static const std::regex done(R"(ckpt-(\d{1,18})\.h5)"), partial(R"(ckpt-\d+\.h5\.tmp)");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (std::regex_match(name, m, done))
      out.files.emplace_back(std::stoll(m[1].str()), entry.path().string());
    else if (std::regex_match(name, partial))
      out.partial.push_back(entry.path().string());
  }
  std::sort(out.files.begin(), out.files.end(), std::greater<>());
  std::sort(out.partial.begin(), out.partial.end());
  return out;
}

Status prune_checkpoints(const std::string& dir, int keep) {
  CheckpointListing l = list_checkpoints(dir);
  for (std::size_t i = static_cast<std::size_t>(std::max(keep, 1)); i < l.files.size(); ++i)
    if (::unlink(l.files[i].second.c_str()) != 0 && errno != ENOENT)
      return errno_status("cannot remove", l.files[i].second);
  return Status::ok();
}

}  // namespace pdsfem::io

namespace pdsfem::io {

Result<std::int64_t> checkpoint_dataset_offset(const std::string& path, const std::string& dataset) {
  const QuietHdf5 quiet;  // errors become a Status; the caller's handler comes back after
  H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) return Status::io("cannot open " + path + ": " + hdf5_error());
  H5Id set(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) return Status::io("no dataset " + dataset + " in " + path);
  haddr_t at = H5Dget_offset(set.get());
  if (at == HADDR_UNDEF) return Status::io("dataset " + dataset + " has no raw data");
  return static_cast<std::int64_t>(at);
}

Status reseal_checkpoint(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return errno_status("cannot open", path);
  struct stat st {};
  Status s = ::fstat(fd, &st) == 0 && st.st_size >= static_cast<off_t>(kTrailerBytes) &&
                     ::ftruncate(fd, st.st_size - static_cast<off_t>(kTrailerBytes)) == 0
                 ? seal(fd, path)
                 : errno_status("cannot strip the trailer of", path);
  ::close(fd);
  return s;
}

}  // namespace pdsfem::io
