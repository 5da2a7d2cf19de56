// The crack surface of a run as a triangle mesh on disk: DIR/cracks.h5 holds the data and
// DIR/cracks.xdmf describes it for ParaView (and any XDMF 3 reader). The format is in
// docs/morphology.md ("Crack surface files").
//
//   cracks.h5  /points      float64 [P, 3]  m, reference positions of the triangle corners
//              /triangles   int64   [T, 3]  corner indices into /points
//              /depth       float64 [T]     m, Y - y of the triangle's centroid
//              /edge        int64   [T]     id of the broken dual boundary (model edge) it belongs to
//              attributes on /: box [3] (m), impact_point [3] (m), sphere_radius (m),
//              edge_distance (m), broken_boundaries, broken_area (m^2), format_version
//
// An empty crack set writes the same datasets with zero rows and an XDMF file whose grid has no
// cells; readers see an empty surface rather than a missing file.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pdsfem/status.h"

namespace pdsfem::io {

inline constexpr int kCrackSurfaceFormatVersion = 1;

struct CrackSurface {
  std::vector<double> points;  // packed xyz
  std::vector<std::array<std::int64_t, 3>> triangles;
  std::vector<double> depth;       // per triangle
  std::vector<std::int64_t> edge;  // per triangle
  // Run metadata the renderer needs, stored as attributes.
  std::array<double, 3> box{}, impact_point{};
  double sphere_radius = 0, edge_distance = 0;
  std::int64_t broken_boundaries = 0;
  double broken_area = 0;
};

// Writes DIR/cracks.h5 and DIR/cracks.xdmf, each atomically (temporary file, fsync, rename).
Status write_crack_surface(const std::string& dir, const CrackSurface& surface);

// What a finished run's cracks.h5 says about its broken set: the distinct /edge ids (ascending) and
// the attributes that tie the file to the model it was cut from. Enough to rebuild the broken set
// on the scene's model and describe it again (analysis/describe_run.h).
struct CrackSurfaceRecord {
  std::vector<std::int64_t> edges;
  std::array<double, 3> box{};
  std::int64_t broken_boundaries = 0;
  double broken_area = 0;  // m^2
};

// A missing file is bad input naming `path`; a file that is not this format (not HDF5, another
// version, missing datasets or attributes, /edge not a 1-D signed integer dataset, or claiming far
// more rows than it stores) is corrupt, with the reason.
Result<CrackSurfaceRecord> read_crack_surface_record(const std::string& path);

}  // namespace pdsfem::io
