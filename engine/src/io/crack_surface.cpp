// Writes the crack surface (see the header for the layout). The HDF5 file is built in memory (the
// core driver without a backing store) and its image written with write_file_atomically, so a
// reader never sees a half-written cracks.h5; the XDMF text goes the same way, after it.
#include "io/crack_surface.h"

#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <sstream>

#include "io/atomic_file.h"
#include "io/quiet_hdf5.h"

namespace pdsfem::io {
namespace {

// Closes an HDF5 id at scope exit.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

bool write_dataset(hid_t file, const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(cols == 0 ? 1 : 2, dims, nullptr), H5Sclose);
  if (!space.ok()) return false;
  Handle set(H5Dcreate2(file, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!set.ok()) return false;
  if (rows == 0) return true;
  return H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
}

bool write_attribute(hid_t file, const char* name, hid_t type, const void* data, hsize_t count) {
  Handle space(count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), H5Sclose);
  if (!space.ok()) return false;
  Handle attr(H5Acreate2(file, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  return attr.ok() && H5Awrite(attr.get(), type, data) >= 0;
}

bool fill_file(hid_t file, const CrackSurface& s) {
  const hsize_t points = s.points.size() / 3, tris = s.triangles.size();
  const int version = kCrackSurfaceFormatVersion;
  return write_dataset(file, "/points", H5T_NATIVE_DOUBLE, s.points.data(), points, 3) &&
         write_dataset(file, "/triangles", H5T_NATIVE_INT64, s.triangles.data(), tris, 3) &&
         write_dataset(file, "/depth", H5T_NATIVE_DOUBLE, s.depth.data(), tris, 0) &&
         write_dataset(file, "/edge", H5T_NATIVE_INT64, s.edge.data(), tris, 0) &&
         write_attribute(file, "format_version", H5T_NATIVE_INT, &version, 1) &&
         write_attribute(file, "box", H5T_NATIVE_DOUBLE, s.box.data(), 3) &&
         write_attribute(file, "impact_point", H5T_NATIVE_DOUBLE, s.impact_point.data(), 3) &&
         write_attribute(file, "sphere_radius", H5T_NATIVE_DOUBLE, &s.sphere_radius, 1) &&
         write_attribute(file, "edge_distance", H5T_NATIVE_DOUBLE, &s.edge_distance, 1) &&
         write_attribute(file, "broken_boundaries", H5T_NATIVE_INT64, &s.broken_boundaries, 1) &&
         write_attribute(file, "broken_area", H5T_NATIVE_DOUBLE, &s.broken_area, 1);
}

// The HDF5 file's bytes, built in memory.
Result<std::string> hdf5_image(const CrackSurface& s) {
  // The image grows by this much at a time: the datasets' bytes and 1 MiB for the metadata, so a
  // large surface is not copied again at every MiB it grows (0.57 s of the 110 MB surface's 0.93 s).
  const std::size_t data_bytes = sizeof(double) * (s.points.size() + s.depth.size()) +
                                 sizeof(std::int64_t) * (3 * s.triangles.size() + s.edge.size());
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.ok() || H5Pset_fapl_core(fapl.get(), data_bytes + (1 << 20), 0) < 0)
    return Status::internal("HDF5: cannot set up an in-memory file");
  Handle file(H5Fcreate("cracks.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!file.ok() || !fill_file(file.get(), s)) return Status::internal("HDF5: cannot write the crack surface datasets");
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) return Status::internal("HDF5: cannot flush the crack surface");
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  if (size <= 0) return Status::internal("HDF5: cannot size the crack surface image");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file.get(), bytes.data(), bytes.size()) != size)
    return Status::internal("HDF5: cannot copy the crack surface image");
  return bytes;
}

std::string xdmf_text(const CrackSurface& s) {
  const std::size_t points = s.points.size() / 3, tris = s.triangles.size();
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
    << "    <Grid Name=\"cracks\" GridType=\"Uniform\">\n"
    << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << tris << "\">\n"
    << "        <DataItem Dimensions=\"" << tris
    << " 3\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">cracks.h5:/triangles</DataItem>\n"
    << "      </Topology>\n"
    << "      <Geometry GeometryType=\"XYZ\">\n"
    << "        <DataItem Dimensions=\"" << points
    << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">cracks.h5:/points</DataItem>\n"
    << "      </Geometry>\n"
    << "      <Attribute Name=\"depth\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << "        <DataItem Dimensions=\"" << tris
    << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">cracks.h5:/depth</DataItem>\n"
    << "      </Attribute>\n"
    << "      <Attribute Name=\"edge\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << "        <DataItem Dimensions=\"" << tris
    << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">cracks.h5:/edge</DataItem>\n"
    << "      </Attribute>\n"
    << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return x.str();
}

// Reads attribute `name` of `count` values of `type` on the file's root; false when it is missing or
// of another size.
bool read_attribute(hid_t file, const char* name, hid_t type, void* data, hssize_t count) {
  if (H5Aexists(file, name) <= 0) return false;
  Handle attr(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) return false;
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  return space.ok() && H5Sget_simple_extent_npoints(space.get()) == count && H5Aread(attr.get(), type, data) >= 0;
}

// The /edge dataset: one-dimensional, of a signed integer type of at most 64 bits, and not claiming
// far more rows than it stores (refused before the allocation would be tried).
Result<std::vector<std::int64_t>> read_edge_ids(hid_t file, const std::string& path) {
  if (H5Lexists(file, "/edge", H5P_DEFAULT) <= 0) return Status::corrupt(path + ": no dataset /edge");
  Handle set(H5Dopen2(file, "/edge", H5P_DEFAULT), H5Dclose);
  if (!set.ok()) return Status::corrupt(path + ": /edge is not a dataset");
  Handle type(H5Dget_type(set.get()), H5Tclose);
  if (!type.ok() || H5Tget_class(type.get()) != H5T_INTEGER || H5Tget_sign(type.get()) != H5T_SGN_2 ||
      H5Tget_size(type.get()) > sizeof(std::int64_t))
    return Status::corrupt(path + ": /edge is not of a signed integer type");
  Handle space(H5Dget_space(set.get()), H5Sclose);
  if (!space.ok() || H5Sget_simple_extent_ndims(space.get()) != 1) return Status::corrupt(path + ": /edge is not 1-D");
  hsize_t rows = 0;
  H5Sget_simple_extent_dims(space.get(), &rows, nullptr);
  // The engine writes /edge uncompressed; a compressed copy may store far fewer bytes than it
  // holds, but not 64 times fewer once it is large.
  const hsize_t stored = H5Dget_storage_size(set.get());
  if (rows * sizeof(std::int64_t) > (hsize_t{64} << 20) && rows / 64 > stored / H5Tget_size(type.get()))
    return Status::corrupt(path + ": /edge claims " + std::to_string(rows) + " rows but stores " +
                           std::to_string(stored) + " bytes");
  std::vector<std::int64_t> edges(rows);
  if (rows > 0 && H5Dread(set.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges.data()) < 0)
    return Status::corrupt(path + ": /edge cannot be read");
  return edges;
}

}  // namespace

Result<CrackSurfaceRecord> read_crack_surface_record(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    return Status::invalid("RUN_DIR", path + " cannot be read: not a finished run's folder");
  const QuietHdf5 quiet;  // errors are reported as Status, not printed
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) return Status::corrupt(path + " cannot be opened as an HDF5 file");
  int version = 0;
  if (!read_attribute(file.get(), "format_version", H5T_NATIVE_INT, &version, 1))
    return Status::corrupt(path + ": no integer attribute format_version");
  if (version != kCrackSurfaceFormatVersion)
    return Status::corrupt(path + ": format_version is " + std::to_string(version) + ", this engine reads " +
                           std::to_string(kCrackSurfaceFormatVersion));
  CrackSurfaceRecord out;
  if (!read_attribute(file.get(), "box", H5T_NATIVE_DOUBLE, out.box.data(), 3) ||
      !read_attribute(file.get(), "broken_boundaries", H5T_NATIVE_INT64, &out.broken_boundaries, 1) ||
      !read_attribute(file.get(), "broken_area", H5T_NATIVE_DOUBLE, &out.broken_area, 1))
    return Status::corrupt(path + ": the attributes box [3], broken_boundaries and broken_area are required");
  Result<std::vector<std::int64_t>> edges = read_edge_ids(file.get(), path);
  if (!edges) return edges.status();
  out.edges = std::move(*edges);
  std::sort(out.edges.begin(), out.edges.end());
  out.edges.erase(std::unique(out.edges.begin(), out.edges.end()), out.edges.end());
  return out;
}

Status write_crack_surface(const std::string& dir, const CrackSurface& surface) {
  if (surface.points.size() % 3 != 0 || surface.depth.size() != surface.triangles.size() ||
      surface.edge.size() != surface.triangles.size())
    return Status::internal("crack surface arrays disagree in length");
  Result<std::string> image = hdf5_image(surface);
  if (!image) return image.status();
  Status st = write_file_atomically(dir + "/cracks.h5", *image);
  if (!st) return st;
  return write_file_atomically(dir + "/cracks.xdmf", xdmf_text(surface));
}

}  // namespace pdsfem::io
