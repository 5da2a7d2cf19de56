// Automatic crack morphology of a run: fragments and the chip, the ring crack, the cone crack,
// radial, side and penny (median) cracks, and one class per run. The rules and every threshold are
// documented in docs/morphology.md; the thresholds live in MorphologyThresholds and nowhere else.
//
// Lengths in the rules are measured in h, the crack's node spacing: the median over the broken
// boundaries' end nodes of (cell volume)^(1/3), so the same rules hold on coarse and fine meshes.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/crack_facets.h"
#include "analysis/fragments.h"
#include "model/model.h"

namespace pdsfem::analysis {

struct MorphologyThresholds {
  // Fragments.
  // A chip is at least max(chip_min_size_d d, chip_min_size_h h) across (as a cube); smaller
  // detached pieces are debris.
  double chip_min_size_d = 0.5;
  double chip_min_size_h = 3.0;
  // Sheet measure: box-counting dimension of the facet centroids between these box sizes (h).
  double sheet_box_min_h = 2.0;
  double sheet_box_max_h = 4.0;
  double shattered_fraction = 0.5;  // broken share of all boundaries that flags "shattered"
  // Local crack normals: plane fit of the facet centroids within this radius (h).
  double normal_radius_h = 2.5;
  double normal_planarity = 0.3;  // smallest/middle eigenvalue at most this, else facet normal
  // Surface layer: a facet lies on the surface when both its nodes do; below it when its centroid
  // is deeper than this (h).
  double surface_layer_h = 1.0;
  // Ring crack: surface facets in a band of radius r around the impact point.
  double ring_max_radius_contact = 4.0;  // search radii up to this many contact radii ...
  double ring_max_radius_h = 12.0;       // ... and at least this many h
  double ring_band_h = 2.0;              // band width: max(band_h h, band_fraction r)
  double ring_band_fraction = 0.25;
  double ring_bin_arc_h = 2.0;         // angular bins of about this arc length (8 to 36 bins)
  double ring_min_arc_deg = 90.0;      // a ring covers at least this arc
  double ring_closed_fraction = 0.85;  // closed: covers this share of the arc inside the plate
  // Cone crack: subsurface facets whose normal lies in the (radial, vertical) plane.
  double axial_plane_min_tangential = 0.7;  // |n . theta| at least this: a plane through the axis
  double cone_inner_radius_fraction = 0.5;  // ignore facets inside this share of the ring radius
  double cone_min_depth_h = 3.0;
  double cone_min_angle_deg = 5.0;   // angle of the cone's flank to the surface
  double cone_max_angle_deg = 75.0;  // steeper is a vertical wall, not spreading outward
  double cone_min_arc_deg = 60.0;
  double cone_cluster_gap_h = 1.5;      // separate cones: offsets across the flank differ by this
  double cone_min_cluster_share = 0.2;  // a second cone holds at least this share of the largest
  // Radial cracks: surface facets outside the ring whose fitted local plane holds the load axis
  // (tangential at least axial_plane_min_tangential), joined into cracks by centroid distances.
  double radial_link_h = 1.5;        // facets this close (h) belong to one crack
  double radial_min_length_h = 3.0;  // radial extent at least max(this h, this share of r_ring)
  double radial_min_length_ring = 0.5;
  double radial_max_width_ratio = 0.5;  // lateral width at most this share of the radial extent
  // A crack that passes those rules but runs along the chipping wall (|cos azimuth| at least this,
  // within 45 degrees of the wall's direction) nearer the wall than it is long is wall-parallel.
  double radial_wall_parallel_min_cos = 0.7;
  // Penny (median) crack: a plane through the load axis.
  double penny_plane_distance_h = 1.0;
  double penny_min_alignment = 0.7;  // |n . plane normal|
  double penny_min_area_h2 = 12.0;
  double penny_min_depth_extent_h = 3.0;
  double penny_axis_distance_h = 1.5;  // the plane's facets come this close to the axis
  // Side cracks: boundaries on the chipping wall z = Z.
  std::int64_t side_min_boundaries = 3;
};

MorphologyThresholds default_morphology_thresholds();

struct RingCrack {
  bool exists = false;
  double radius = 0;               // m, area-weighted mean radius of the band's facets
  double arc_deg = 0;              // covered arc
  double available_arc_deg = 360;  // arc of the circle inside the plate (the wall cuts it when r > d)
  bool closed = false;
  bool cut_by_wall = false;
};

struct ConeCrack {
  bool exists = false;
  int count = 0;              // separate cones found (multiple_cones when >= 2)
  double depth = 0;           // m, deepest facet of the main cone
  double angle_deg = 0;       // flank angle to the surface (line fit in the r-depth plane)
  double surface_radius = 0;  // m, the fit's radius at depth 0
  double arc_deg = 0;
  double fit_rms = 0;  // m
  double area = 0;     // m^2
};

struct RadialCracks {
  int count = 0;
  std::vector<double> azimuth_deg;   // angle from +x towards +z around the impact point
  std::vector<double> length;        // m, radial extent
  std::vector<double> inner_radius;  // m, its nearest candidate facet's distance along it
  int wall_parallel = 0;             // cracks that passed the rules but run along the chipping wall
};

struct PennyCrack {
  bool exists = false;
  double normal_azimuth_deg = 0;           // plane normal, from +x towards +z
  double area = 0;                         // m^2
  double depth_top = 0, depth_bottom = 0;  // m
  double width = 0;                        // m, horizontal extent in the plane
};

// Detached fragments that are not the chip.
struct Debris {
  std::int64_t count = 0, particles = 0;
  double volume = 0;  // m^3
  // The part of it in coarse cells: fragments whose mean cell, (volume / particles)^(1/3), is
  // coarser than 1.5 times the crack's spacing (graded cells, where a crack is under-resolved).
  std::int64_t coarse_count = 0;
  double coarse_volume = 0;  // m^3
};

// Damage under the contact: broken boundaries whose midpoint lies within the Hertz contact
// radius of the load axis, below the surface layer. A crushed zone, not a chip or a cone.
struct CrushedZone {
  std::int64_t boundaries = 0;
  double volume = 0;  // m^3, cells that hold such a boundary
  double depth = 0;   // m, deepest such boundary
};

struct Morphology {
  std::string crack_class = "none";  // none, surface, ring, cone, chip
  bool radial = false, side = false, multiple_cones = false, penny = false;
  bool surface_only = true;  // every broken boundary within the surface layer
  bool shattered = false;
  std::int64_t broken_boundaries = 0;
  double broken_area = 0;  // m^2
  double spacing = 0;      // m, h
  double max_depth = 0;    // m, deepest facet centroid
  Chip chip;
  double chip_width_over_d = 0, chip_height_over_d = 0;
  std::int64_t fragments = 0;               // detached from the main body
  double main_body_volume = 0;              // m^3
  std::vector<Fragment> largest_fragments;  // the largest detached ones (at most 10)
  RingCrack ring;
  ConeCrack cone;
  RadialCracks radials;
  PennyCrack penny_crack;
  double side_area = 0;  // m^2 of boundaries on the chipping wall
  Debris debris;
  CrushedZone crushed;
  // Box-counting dimension of the centroids of the facets in cells of at most 1.5 h, between
  // sheet_box_min_h and sheet_box_max_h: about 2 for crack sheets, 3 for a volume of broken cells;
  // 0 with fewer than 16 such facets.
  double sheet_dimension = 0;
};

Morphology analyse_morphology(const model::Model& model, const std::vector<std::uint8_t>& broken,
                              const ImpactFrame& frame,
                              const MorphologyThresholds& thresholds = default_morphology_thresholds());

nlohmann::json morphology_to_json(const Morphology& m);

}  // namespace pdsfem::analysis
