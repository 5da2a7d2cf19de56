// The morphology rules of docs/morphology.md, one function a feature. Every facet is described in
// the impact frame: r and azimuth theta around the load axis (the vertical line through the impact
// point), depth = Y - y, and a local normal from a plane fit of its neighbours' centroids (single
// facet normals of a crack on a tet mesh zig-zag; the plane through their centroids does not).
#include "analysis/morphology.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>

#include "analysis/resolution_guard.h"

namespace pdsfem::analysis {
namespace {

using Vec3 = std::array<double, 3>;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

struct Element {
  CrackFacet facet;
  bool surface = false;  // both nodes on the top face y = Y
  bool wall = false;     // both nodes on the chipping wall z = Z
  double r = 0, theta = 0, depth = 0;
  Vec3 normal{};          // local crack normal (unit)
  bool fitted = false;    // normal from a plane fit of the neighbours, not the facet's own
  double tangential = 0;  // |normal . theta-hat|: 1 for a plane through the load axis
};

bool on_face(const model::Model& m, std::int32_t n, int axis) {
  return std::abs(m.position[3 * n + axis] - m.box[axis]) <= 1e-9 * m.box[axis];
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// A node on k faces of the box owns 1/2^k of a full cell, so its cell volume is scaled by 2^k.
double crack_spacing(const model::Model& m, const std::vector<CrackFacet>& facets) {
  const std::vector<double> volume = cell_volumes(m);
  std::vector<double> h;
  for (const CrackFacet& f : facets)
    for (std::int32_t n : m.edges[f.edge]) {
      double full = volume[n];
      for (int axis = 0; axis < 3; ++axis)
        if (on_face(m, n, axis) || std::abs(m.position[3 * n + axis]) <= 1e-9 * m.box[axis]) full *= 2;
      h.push_back(std::cbrt(full));
    }
  return median(std::move(h));
}

// Local normals: weighted plane fit of the centroids within `radius`, found through a sorted grid.
// The centroids are copied in grid order, so each (x, y) column of three cells is one contiguous
// run, read in the order the cells and their elements sort (the same sums as a search cell by cell).
void fit_local_normals(std::vector<Element>& el, const std::array<double, 3>& box, double radius, double planarity) {
  const auto cells = [&](int i) { return static_cast<std::int64_t>(box[i] / radius) + 1; };
  const std::int64_t ny = cells(1), nz = cells(2);
  auto cell_of = [&](const Vec3& p, int i) { return static_cast<std::int64_t>(std::max(0.0, p[i] / radius)); };
  auto key = [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) { return (ix * ny + iy) * nz + iz; };
  std::vector<std::pair<std::int64_t, std::int32_t>> sorted(el.size());
  for (std::size_t i = 0; i < el.size(); ++i) {
    const Vec3& c = el[i].facet.centroid;
    sorted[i] = {key(cell_of(c, 0), cell_of(c, 1), cell_of(c, 2)), static_cast<std::int32_t>(i)};
  }
  std::sort(sorted.begin(), sorted.end());
  struct Point {
    double x, y, z, area;
  };
  std::vector<std::int64_t> keys(sorted.size());
  std::vector<Point> points(sorted.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const CrackFacet& f = el[sorted[i].second].facet;
    keys[i] = sorted[i].first;
    points[i] = {f.centroid[0], f.centroid[1], f.centroid[2], f.area};
  }
  // |p| > radius, decided on |p|^2 away from radius^2 and by the square root next to it.
  const double r2 = radius * radius, r2_below = r2 * (1 - 1e-12), r2_above = r2 * (1 + 1e-12);
  for (Element& e : el) {
    const Vec3& c = e.facet.centroid;
    // The moment's lower triangle, each entry (area p_i) p_j as the full outer product has it:
    // the eigensolver reads no other.
    double xx = 0, yx = 0, zx = 0, yy = 0, zy = 0, zz = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double weight = 0;
    int count = 0;
    const std::int64_t cz = cell_of(c, 2), z_first = std::max<std::int64_t>(cz - 1, 0),
                       z_last = std::min<std::int64_t>(cz + 1, nz - 1);
    for (std::int64_t ix = cell_of(c, 0) - 1; ix <= cell_of(c, 0) + 1; ++ix)
      for (std::int64_t iy = cell_of(c, 1) - 1; iy <= cell_of(c, 1) + 1; ++iy) {
        if (ix < 0 || iy < 0 || iy >= ny) continue;
        const auto begin = std::lower_bound(keys.begin(), keys.end(), key(ix, iy, z_first));
        const auto end = std::upper_bound(begin, keys.end(), key(ix, iy, z_last));
        for (auto k = begin - keys.begin(); k < end - keys.begin(); ++k) {
          const Point& o = points[static_cast<std::size_t>(k)];
          const Eigen::Vector3d p(o.x - c[0], o.y - c[1], o.z - c[2]);
          const double p2 = p.squaredNorm();
          if (p2 > r2_above || (p2 >= r2_below && p.norm() > radius)) continue;
          const double ax = o.area * p[0], ay = o.area * p[1], az = o.area * p[2];
          xx += ax * p[0], yx += ay * p[0], zx += az * p[0], yy += ay * p[1], zy += az * p[1], zz += az * p[2];
          sum += o.area * p;
          weight += o.area;
          count += 1;
        }
      }
    e.normal = e.facet.normal;
    if (count < 6 || weight <= 0) continue;
    Eigen::Matrix3d moment;
    moment << xx, yx, zx, yx, yy, zy, zx, zy, zz;
    const Eigen::Vector3d mean = sum / weight;
    const Eigen::Matrix3d cov = moment / weight - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
    const Eigen::Vector3d ev = solver.eigenvalues();
    if (!(ev[0] <= planarity * ev[1])) continue;
    for (int i = 0; i < 3; ++i) e.normal[i] = solver.eigenvectors()(i, 0);
    e.fitted = true;
  }
}

std::vector<Element> describe(const model::Model& m, const std::vector<CrackFacet>& facets, const ImpactFrame& f,
                              double h, const MorphologyThresholds& t) {
  std::vector<Element> el(facets.size());
  for (std::size_t i = 0; i < facets.size(); ++i) {
    Element& e = el[i];
    e.facet = facets[i];
    const auto& ab = m.edges[facets[i].edge];
    e.surface = on_face(m, ab[0], 1) && on_face(m, ab[1], 1);
    e.wall = on_face(m, ab[0], 2) && on_face(m, ab[1], 2);
    const double dx = e.facet.centroid[0] - f.point[0], dz = e.facet.centroid[2] - f.point[2];
    e.r = std::hypot(dx, dz);
    e.theta = std::atan2(dz, dx);
    e.depth = m.box[1] - e.facet.centroid[1];
  }
  fit_local_normals(el, m.box, t.normal_radius_h * h, t.normal_planarity);
  for (Element& e : el)
    if (e.r > 1e-3 * h) e.tangential = std::abs(-std::sin(e.theta) * e.normal[0] + std::cos(e.theta) * e.normal[2]);
  return el;
}

// Arc (deg) of the circle of radius r around the impact point that lies inside the plate, and the
// arc of it that the facets within the band cover, in `bins` equal bins, and those facets' area.
struct ArcCoverage {
  double covered_deg = 0, available_deg = 0;
  double area = 0;  // m^2
};

ArcCoverage arc_coverage(const std::vector<const Element*>& els, double r, double half_band, int bins,
                         const ImpactFrame& f, const std::array<double, 3>& box) {
  std::vector<char> covered(static_cast<std::size_t>(bins), 0);
  ArcCoverage a;
  for (const Element* e : els)
    if (std::abs(e->r - r) <= half_band) {
      covered[static_cast<std::size_t>(std::floor((e->theta + kPi) / (2 * kPi) * bins)) % bins] = 1;
      a.area += e->facet.area;
    }
  for (int j = 0; j < bins; ++j) {
    const double th = -kPi + (j + 0.5) * 2 * kPi / bins;
    const double x = f.point[0] + r * std::cos(th), z = f.point[2] + r * std::sin(th);
    if (x < 0 || x > box[0] || z < 0 || z > box[2]) continue;
    a.available_deg += 360.0 / bins;
    if (covered[j]) a.covered_deg += 360.0 / bins;
  }
  return a;
}

// The area-weighted mean radius of the surface facets within h/2 of the fullest h/2-wide bin of
// the band |r_facet - r| <= half: a band can hold two rings, and its own mean lies between them.
double ring_radius_in_band(const std::vector<const Element*>& surface, double r, double half, double h) {
  const double bin = 0.5 * h;
  const int bins = std::max(1, static_cast<int>(std::ceil(2 * half / bin)));
  std::vector<double> area(static_cast<std::size_t>(bins), 0.0);
  for (const Element* e : surface)
    if (std::abs(e->r - r) <= half)
      area[static_cast<std::size_t>(std::clamp(static_cast<int>((e->r - (r - half)) / bin), 0, bins - 1))] +=
          e->facet.area;
  const auto fullest = std::max_element(area.begin(), area.end()) - area.begin();  // the first of equals
  const double centre = r - half + (static_cast<double>(fullest) + 0.5) * bin;
  double weighted = 0, total = 0;
  for (const Element* e : surface)
    if (std::abs(e->r - centre) <= bin) weighted += e->facet.area * e->r, total += e->facet.area;
  return total > 0 ? weighted / total : centre;
}

RingCrack find_ring(const std::vector<Element>& el, const ImpactFrame& f, const std::array<double, 3>& box, double h,
                    const MorphologyThresholds& t) {
  std::vector<const Element*> surface;
  for (const Element& e : el)
    if (e.surface) surface.push_back(&e);
  RingCrack ring;
  if (surface.empty() || h <= 0) return ring;
  auto half_band = [&](double r) { return 0.5 * std::max(t.ring_band_h * h, t.ring_band_fraction * r); };
  auto bins = [&](double r) {
    return std::clamp(static_cast<int>(std::lround(2 * kPi * r / (t.ring_bin_arc_h * h))), 8, 36);
  };
  // Among the bands that cover a ring's arc, the ring's is the one holding the most crack per unit
  // of band width; without such a band, the band of the widest arc (which makes no ring). The widest
  // arc alone chose circles of a few facets round the impact point: near the axis 8 bins of an arc
  // each are few to fill, and next to the chipping wall small circles have the most arc inside the
  // plate (docs/fracture.md section 40).
  const double r_max = std::max(t.ring_max_radius_contact * f.contact_radius, t.ring_max_radius_h * h);
  double widest_r = 0, densest_r = 0, density = -1;
  ArcCoverage widest{-1, 0, 0}, densest;
  for (double r = h; r <= r_max; r += 0.5 * h) {
    const ArcCoverage a = arc_coverage(surface, r, half_band(r), bins(r), f, box);
    if (a.covered_deg > widest.covered_deg + 1e-9) widest = a, widest_r = r;
    if (a.covered_deg < t.ring_min_arc_deg) continue;
    const double d = a.area / (2 * half_band(r));
    if (d > density * (1 + 1e-12)) density = d, densest = a, densest_r = r;
  }
  ring.exists = density >= 0;
  const double band_r = ring.exists ? densest_r : widest_r;
  const ArcCoverage band = ring.exists ? densest : widest;
  ring.radius = ring_radius_in_band(surface, band_r, half_band(band_r), h);
  ring.arc_deg = band.covered_deg;
  ring.available_arc_deg = band.available_deg;
  ring.closed = ring.exists && ring.arc_deg >= t.ring_closed_fraction * ring.available_arc_deg;
  ring.cut_by_wall = ring.radius > f.edge_distance;
  return ring;
}

// Weighted total-least-squares line through (r, depth) points.
struct LineFit {
  double r0 = 0, d0 = 0;  // centroid
  double dr = 1, dd = 0;  // unit direction, dr >= 0
  double rms = 0;
};

LineFit fit_line(const std::vector<const Element*>& els) {
  LineFit fit;
  double w = 0, srr = 0, sdd = 0, srd = 0;
  for (const Element* e : els) w += e->facet.area, fit.r0 += e->facet.area * e->r, fit.d0 += e->facet.area * e->depth;
  if (w <= 0) return fit;
  fit.r0 /= w, fit.d0 /= w;
  for (const Element* e : els) {
    const double a = e->facet.area, x = e->r - fit.r0, y = e->depth - fit.d0;
    srr += a * x * x, sdd += a * y * y, srd += a * x * y;
  }
  srr /= w, sdd /= w, srd /= w;
  const double angle = 0.5 * std::atan2(2 * srd, srr - sdd);  // principal axis of the 2x2 covariance
  fit.dr = std::cos(angle), fit.dd = std::sin(angle);
  if (fit.dr < 0 || (fit.dr == 0 && fit.dd < 0)) fit.dr = -fit.dr, fit.dd = -fit.dd;
  const double minor = 0.5 * (srr + sdd) - std::sqrt(0.25 * (srr - sdd) * (srr - sdd) + srd * srd);
  fit.rms = std::sqrt(std::max(0.0, minor));
  return fit;
}

double azimuth_coverage_deg(const std::vector<const Element*>& els) {
  std::vector<char> bins(36, 0);
  for (const Element* e : els) bins[static_cast<std::size_t>(std::floor((e->theta + kPi) / (2 * kPi) * 36)) % 36] = 1;
  return 10.0 * static_cast<double>(std::count(bins.begin(), bins.end(), 1));
}

// A cluster of cone candidates that passes the cone rules, or nothing.
std::optional<ConeCrack> cone_of(const std::vector<const Element*>& els, double h, const MorphologyThresholds& t) {
  if (els.size() < 3) return std::nullopt;
  const LineFit fit = fit_line(els);
  ConeCrack c;
  c.angle_deg = std::atan2(fit.dd, fit.dr) * kDeg;
  c.fit_rms = fit.rms;
  c.arc_deg = azimuth_coverage_deg(els);
  for (const Element* e : els) c.depth = std::max(c.depth, e->depth), c.area += e->facet.area;
  c.surface_radius = fit.dd > 0 ? fit.r0 - fit.d0 * fit.dr / fit.dd : fit.r0;
  if (c.depth < t.cone_min_depth_h * h || c.arc_deg < t.cone_min_arc_deg) return std::nullopt;
  if (c.angle_deg < t.cone_min_angle_deg || c.angle_deg > t.cone_max_angle_deg) return std::nullopt;
  c.exists = true;
  return c;
}

ConeCrack find_cone(const std::vector<Element>& el, const RingCrack& ring, const ImpactFrame& f, double h,
                    const MorphologyThresholds& t) {
  const double r_in = t.cone_inner_radius_fraction * (ring.exists ? ring.radius : std::max(f.contact_radius, 2 * h));
  std::vector<const Element*> cand;
  for (const Element& e : el)
    if (!e.surface && e.depth > t.surface_layer_h * h && e.r >= r_in && e.tangential < t.axial_plane_min_tangential)
      cand.push_back(&e);
  if (cand.size() < 3) return {};
  // Split nested cones: offsets across the common flank direction, separated by gaps. The flank
  // angle comes from the local normals (their area-weighted median), which a line fit through
  // several parallel cones would not give.
  std::vector<std::pair<double, double>> local;  // (angle to the surface, area)
  double total = 0;
  for (const Element* e : cand) {
    const double radial = std::abs(std::cos(e->theta) * e->normal[0] + std::sin(e->theta) * e->normal[2]);
    local.push_back({std::atan2(radial, std::abs(e->normal[1])), e->facet.area});
    total += e->facet.area;
  }
  std::sort(local.begin(), local.end());
  double flank = local.back().first, seen = 0;
  for (const auto& [angle, area] : local)
    if ((seen += area) >= 0.5 * total) {
      flank = angle;
      break;
    }
  const double sin_a = std::sin(flank), cos_a = std::cos(flank);
  auto offset = [&](const Element* e) { return e->r * sin_a - e->depth * cos_a; };
  std::stable_sort(cand.begin(), cand.end(), [&](const Element* a, const Element* b) { return offset(a) < offset(b); });
  std::vector<ConeCrack> cones;
  std::size_t start = 0;
  for (std::size_t i = 1; i <= cand.size(); ++i) {
    if (i < cand.size() && offset(cand[i]) - offset(cand[i - 1]) <= t.cone_cluster_gap_h * h) continue;
    std::vector<const Element*> cluster(cand.begin() + static_cast<std::ptrdiff_t>(start),
                                        cand.begin() + static_cast<std::ptrdiff_t>(i));
    if (auto c = cone_of(cluster, h, t)) cones.push_back(*c);
    start = i;
  }
  if (cones.empty()) return {};
  std::stable_sort(cones.begin(), cones.end(), [](const ConeCrack& a, const ConeCrack& b) { return a.area > b.area; });
  ConeCrack main = cones[0];
  main.count = static_cast<int>(std::count_if(
      cones.begin(), cones.end(), [&](const ConeCrack& c) { return c.area >= t.cone_min_cluster_share * main.area; }));
  return main;
}

// Groups of the candidates joined, pairwise, by centroid distances of at most `link`, on the top face
// (x, z). Each group is listed in candidate order and the groups in the order of their first
// member, so the result depends on the candidates alone, not on how the pairs were found.
std::vector<std::vector<const Element*>> linked_groups(const std::vector<const Element*>& cand, double link) {
  std::vector<std::int32_t> parent(cand.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](std::int32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  // A sorted grid of cells `link` wide: a partner lies in the same or a neighbouring cell.
  const auto cell = [&](const Element* e, int axis) {
    return static_cast<std::int64_t>(std::floor(e->facet.centroid[axis] / link));
  };
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int32_t>> sorted(cand.size());
  for (std::size_t i = 0; i < cand.size(); ++i)
    sorted[i] = {cell(cand[i], 0), cell(cand[i], 2), static_cast<std::int32_t>(i)};
  std::sort(sorted.begin(), sorted.end());
  const double link2 = link * link;
  for (const auto& [cx, cz, i] : sorted)
    for (std::int64_t nx = cx - 1; nx <= cx + 1; ++nx) {
      auto k = std::lower_bound(sorted.begin(), sorted.end(), std::make_tuple(nx, cz - 1, std::int32_t{-1}));
      for (; k != sorted.end() && std::get<0>(*k) == nx && std::get<1>(*k) <= cz + 1; ++k) {
        const std::int32_t j = std::get<2>(*k);
        const auto& a = cand[i]->facet.centroid;
        const auto& b = cand[j]->facet.centroid;
        const double dx = a[0] - b[0], dz = a[2] - b[2];
        if (j > i && dx * dx + dz * dz <= link2) {
          const std::int32_t ri = root(i), rj = root(j);
          parent[std::max(ri, rj)] = std::min(ri, rj);  // the smaller index stays the root
        }
      }
    }
  std::vector<std::vector<const Element*>> groups;
  std::vector<std::int32_t> group_of(cand.size(), -1);
  for (std::size_t i = 0; i < cand.size(); ++i) {
    std::int32_t& g = group_of[static_cast<std::size_t>(root(static_cast<std::int32_t>(i)))];
    if (g < 0) g = static_cast<std::int32_t>(groups.size()), groups.emplace_back();
    groups[static_cast<std::size_t>(g)].push_back(cand[i]);
  }
  return groups;
}

RadialCracks find_radials(const std::vector<Element>& el, const RingCrack& ring, const ImpactFrame& f,
                          const std::array<double, 3>& box, double h, const MorphologyThresholds& t) {
  const double r_ref = ring.exists ? ring.radius : std::max(f.contact_radius, 2 * h);
  const double r_out =
      ring.exists ? ring.radius + 0.5 * std::max(t.ring_band_h * h, t.ring_band_fraction * ring.radius) : r_ref;
  // A radial crack's plane holds the load axis: its local normal is tangential, as the ring's and
  // the cone's are not. Without that test, surface cracks at every azimuth (broken rings, debris)
  // merge with the radial ones into one group too wide to be a crack. A facet whose neighbours fit
  // no plane has no crack direction to test: its own normal zig-zags with the mesh, and a random
  // direction passes 0.7 three times in ten (docs/fracture.md section 40).
  std::vector<const Element*> cand;
  for (const Element& e : el)
    if (e.surface && e.fitted && e.r > r_out && e.tangential >= t.axial_plane_min_tangential) cand.push_back(&e);
  RadialCracks out;
  if (cand.empty() || !(h > 0)) return out;
  const double min_length = std::max(t.radial_min_length_h * h, t.radial_min_length_ring * r_ref);
  for (const std::vector<const Element*>& group : linked_groups(cand, t.radial_link_h * h)) {
    double sx = 0, sz = 0;
    for (const Element* e : group) sx += e->facet.area * std::cos(e->theta), sz += e->facet.area * std::sin(e->theta);
    const double mean = std::atan2(sz, sx);
    double lo = INFINITY, hi = -INFINITY, wlo = INFINITY, whi = -INFINITY, wall_gap = INFINITY;
    for (const Element* e : group) {
      const double along = e->r * std::cos(e->theta - mean), across = e->r * std::sin(e->theta - mean);
      lo = std::min(lo, along), hi = std::max(hi, along), wlo = std::min(wlo, across), whi = std::max(whi, across);
      wall_gap = std::min(wall_gap, box[2] - e->facet.centroid[2]);
    }
    if (hi - lo < min_length || whi - wlo > t.radial_max_width_ratio * (hi - lo)) continue;
    // The plane through the axis at azimuth theta has the normal theta-hat, whose z part is
    // cos(theta): near the chipping wall z = Z such a crack runs along the wall, as the ends of a
    // ring cut by the wall do when they run off beside it, and is not the study's radial crack,
    // which runs perpendicular to the wall. It is counted apart when the wall is nearer than the
    // crack is long (docs/fracture.md section 40).
    if (std::abs(std::cos(mean)) >= t.radial_wall_parallel_min_cos && wall_gap < hi - lo) {
      out.wall_parallel += 1;
      continue;
    }
    out.azimuth_deg.push_back(mean * kDeg);
    out.length.push_back(hi - lo);
    out.inner_radius.push_back(lo);
  }
  out.count = static_cast<int>(out.azimuth_deg.size());
  return out;
}

PennyCrack find_penny(const std::vector<Element>& el, const ImpactFrame& f, double h, const MorphologyThresholds& t) {
  std::vector<const Element*> cand;
  for (const Element& e : el)
    if (!e.surface && e.depth > t.surface_layer_h * h) cand.push_back(&e);
  PennyCrack best;
  double best_area = 0;
  int best_deg = 0;
  for (int deg = 0; deg < 180; ++deg) {
    const double nx = std::cos(deg / kDeg), nz = std::sin(deg / kDeg);
    double area = 0;
    for (const Element* e : cand) {
      const double dist = (e->facet.centroid[0] - f.point[0]) * nx + (e->facet.centroid[2] - f.point[2]) * nz;
      if (std::abs(dist) <= t.penny_plane_distance_h * h &&
          std::abs(e->normal[0] * nx + e->normal[2] * nz) >= t.penny_min_alignment)
        area += e->facet.area;
    }
    if (area > best_area) best_area = area, best_deg = deg;
  }
  if (best_area <= 0) return best;
  const double nx = std::cos(best_deg / kDeg), nz = std::sin(best_deg / kDeg);
  double top = INFINITY, bottom = 0, s_lo = INFINITY, s_hi = -INFINITY, axis = INFINITY;
  for (const Element* e : cand) {
    const double dx = e->facet.centroid[0] - f.point[0], dz = e->facet.centroid[2] - f.point[2];
    if (std::abs(dx * nx + dz * nz) > t.penny_plane_distance_h * h ||
        std::abs(e->normal[0] * nx + e->normal[2] * nz) < t.penny_min_alignment)
      continue;
    const double s = -dx * nz + dz * nx;
    top = std::min(top, e->depth), bottom = std::max(bottom, e->depth);
    s_lo = std::min(s_lo, s), s_hi = std::max(s_hi, s), axis = std::min(axis, std::abs(s));
  }
  best.normal_azimuth_deg = best_deg;
  best.area = best_area;
  best.depth_top = top, best.depth_bottom = bottom;
  best.width = s_hi - s_lo;
  best.exists = best_area >= t.penny_min_area_h2 * h * h && bottom - top >= t.penny_min_depth_extent_h * h &&
                axis <= t.penny_axis_distance_h * h;
  return best;
}

void describe_fragments(const model::Model& model, const std::vector<std::uint8_t>& broken, const ImpactFrame& frame,
                        const MorphologyThresholds& t, Morphology& out) {
  const Fragments fragments = find_fragments(model, broken);
  out.fragments = static_cast<std::int64_t>(fragments.list.size()) - 1;
  out.main_body_volume = fragments.list.empty() ? 0 : fragments.list[0].volume;
  for (std::size_t i = 1; i < fragments.list.size() && i <= 10; ++i) out.largest_fragments.push_back(fragments.list[i]);
  const double size = std::max(t.chip_min_size_d * frame.edge_distance, t.chip_min_size_h * out.spacing);
  out.chip = find_chip(model, broken, fragments, size * size * size);
  for (std::size_t i = 1; i < fragments.list.size(); ++i) {
    if (out.chip.exists && static_cast<int>(i) == out.chip.fragment) continue;
    out.debris.count += 1;
    out.debris.particles += fragments.list[i].nodes;
    out.debris.volume += fragments.list[i].volume;
    const double cell = std::cbrt(fragments.list[i].volume / static_cast<double>(fragments.list[i].nodes));
    // The resolution guard's factor: cells coarser than this many crack spacings are graded ones.
    if (cell > ResolutionGuard{}.coarse_factor * out.spacing) {
      out.debris.coarse_count += 1;
      out.debris.coarse_volume += fragments.list[i].volume;
    }
  }
  if (out.chip.exists && frame.edge_distance > 0) {
    out.chip_width_over_d = out.chip.width / frame.edge_distance;
    out.chip_height_over_d = out.chip.height / frame.edge_distance;
  }
}

// Boxes of side s anchored at the impact point holding at least one centroid, for s from
// box_min to box_max in four steps; the dimension is the least-squares slope of log N against
// log(1/s). Only facets in cells of at most 1.5 h count: broken coarse cells are sparse at the
// scale h and would read as sheets (a shattered graded mesh measured 2.2 over all its facets,
// 2.75 over its fine ones).
double sheet_dimension(const model::Model& model, const std::vector<CrackFacet>& all, const ImpactFrame& f, double h,
                       const MorphologyThresholds& t) {
  const std::vector<double> volume = cell_volumes(model);
  const double max_cell = 1.5 * 1.5 * 1.5 * h * h * h;
  std::vector<CrackFacet> facets;
  for (const CrackFacet& c : all)
    if (std::max(volume[model.edges[c.edge][0]], volume[model.edges[c.edge][1]]) <= max_cell) facets.push_back(c);
  if (facets.size() < 16 || h <= 0) return 0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const int steps = 4;
  std::vector<std::array<std::int64_t, 3>> boxes;
  for (int k = 0; k <= steps; ++k) {
    const double side = h * t.sheet_box_min_h * std::pow(t.sheet_box_max_h / t.sheet_box_min_h, double(k) / steps);
    boxes.clear();
    for (const CrackFacet& c : facets) {
      std::array<std::int64_t, 3> b;
      for (int i = 0; i < 3; ++i) b[i] = static_cast<std::int64_t>(std::floor((c.centroid[i] - f.point[i]) / side));
      boxes.push_back(b);
    }
    std::sort(boxes.begin(), boxes.end());
    const double n = static_cast<double>(std::unique(boxes.begin(), boxes.end()) - boxes.begin());
    const double x = -std::log(side), y = std::log(n);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double m = steps + 1;
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

void describe_crushed_zone(const model::Model& model, const std::vector<Element>& el, const ImpactFrame& f,
                           const MorphologyThresholds& t, double h, Morphology& out) {
  const std::vector<double> volume = cell_volumes(model);
  std::vector<std::int32_t> cells;
  for (const Element& e : el) {
    const double dx = e.facet.centroid[0] - f.point[0], dz = e.facet.centroid[2] - f.point[2];
    if (dx * dx + dz * dz > f.contact_radius * f.contact_radius || e.depth <= t.surface_layer_h * h) continue;
    out.crushed.boundaries += 1;
    out.crushed.depth = std::max(out.crushed.depth, e.depth);
    cells.push_back(model.edges[e.facet.edge][0]);
    cells.push_back(model.edges[e.facet.edge][1]);
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  for (std::int32_t n : cells) out.crushed.volume += volume[n];
}

std::string class_of(const Morphology& m) {
  if (m.broken_boundaries == 0) return "none";
  if (m.chip.exists) return "chip";
  if (m.cone.exists) return "cone";
  if (m.ring.exists) return "ring";
  return "surface";
}

}  // namespace

MorphologyThresholds default_morphology_thresholds() { return {}; }

Morphology analyse_morphology(const model::Model& model, const std::vector<std::uint8_t>& broken,
                              const ImpactFrame& frame, const MorphologyThresholds& t) {
  Morphology out;
  const std::vector<CrackFacet> facets = crack_facets(model, broken);
  if (!facets.empty()) out.spacing = crack_spacing(model, facets);
  describe_fragments(model, broken, frame, t, out);
  out.broken_boundaries = static_cast<std::int64_t>(facets.size());
  for (const CrackFacet& f : facets) out.broken_area += model.edge_area[f.edge];
  out.shattered = !model.edges.empty() &&
                  static_cast<double>(facets.size()) >= t.shattered_fraction * static_cast<double>(model.edges.size());
  if (!facets.empty()) {
    const std::vector<Element> el = describe(model, facets, frame, out.spacing, t);
    for (const Element& e : el) {
      out.max_depth = std::max(out.max_depth, e.depth);
      if (!e.surface && e.depth > t.surface_layer_h * out.spacing) out.surface_only = false;
      if (e.wall) out.side_area += model.edge_area[e.facet.edge];
    }
    out.side = std::count_if(el.begin(), el.end(), [](const Element& e) { return e.wall; }) >= t.side_min_boundaries;
    out.ring = find_ring(el, frame, model.box, out.spacing, t);
    out.cone = find_cone(el, out.ring, frame, out.spacing, t);
    out.multiple_cones = out.cone.count >= 2;
    out.radials = find_radials(el, out.ring, frame, model.box, out.spacing, t);
    out.radial = out.radials.count > 0;
    out.penny_crack = find_penny(el, frame, out.spacing, t);
    out.penny = out.penny_crack.exists;
    describe_crushed_zone(model, el, frame, t, out.spacing, out);
    out.sheet_dimension = sheet_dimension(model, facets, frame, out.spacing, t);
  }
  out.crack_class = class_of(out);
  return out;
}

nlohmann::json morphology_to_json(const Morphology& m) {
  using nlohmann::json;
  json fragments = json::array();
  for (const Fragment& f : m.largest_fragments)
    fragments.push_back({{"nodes", f.nodes},
                         {"volume", f.volume},
                         {"mass", f.mass},
                         {"bbox_min", f.lo},
                         {"bbox_max", f.hi},
                         {"touches_chipping_wall", f.touches_chipping_wall},
                         {"touches_top_face", f.touches_top_face}});
  return json{
      {"class", m.crack_class},
      {"flags", {{"radial", m.radial}, {"side", m.side}, {"multiple_cones", m.multiple_cones}, {"penny", m.penny}}},
      {"surface_only", m.surface_only},
      {"shattered", m.shattered},
      {"broken_boundaries", m.broken_boundaries},
      {"broken_area", m.broken_area},
      {"spacing", m.spacing},
      {"max_depth", m.max_depth},
      {"chip",
       {{"exists", m.chip.exists},
        {"volume", m.chip.volume},
        {"mass", m.chip.mass},
        {"W", m.chip.width},
        {"H", m.chip.height},
        {"W_over_d", m.chip_width_over_d},
        {"H_over_d", m.chip_height_over_d},
        {"pieces", m.chip.pieces}}},
      {"ring",
       {{"exists", m.ring.exists},
        {"radius", m.ring.radius},
        {"arc_deg", m.ring.arc_deg},
        {"available_arc_deg", m.ring.available_arc_deg},
        {"closed", m.ring.closed},
        {"cut_by_wall", m.ring.cut_by_wall}}},
      {"cone",
       {{"exists", m.cone.exists},
        {"count", m.cone.count},
        {"depth", m.cone.depth},
        {"angle_deg", m.cone.angle_deg},
        {"surface_radius", m.cone.surface_radius},
        {"arc_deg", m.cone.arc_deg},
        {"fit_rms", m.cone.fit_rms},
        {"area", m.cone.area}}},
      {"radial",
       {{"count", m.radials.count},
        {"azimuth_deg", m.radials.azimuth_deg},
        {"length", m.radials.length},
        {"inner_radius", m.radials.inner_radius},
        {"wall_parallel", m.radials.wall_parallel}}},
      {"penny",
       {{"exists", m.penny_crack.exists},
        {"normal_azimuth_deg", m.penny_crack.normal_azimuth_deg},
        {"area", m.penny_crack.area},
        {"depth_top", m.penny_crack.depth_top},
        {"depth_bottom", m.penny_crack.depth_bottom},
        {"width", m.penny_crack.width}}},
      {"side", {{"exists", m.side}, {"area", m.side_area}}},
      {"fragments", {{"count", m.fragments}, {"main_body_volume", m.main_body_volume}, {"largest", fragments}}},
      {"debris",
       {{"count", m.debris.count},
        {"particles", m.debris.particles},
        {"volume", m.debris.volume},
        {"coarse_count", m.debris.coarse_count},
        {"coarse_volume", m.debris.coarse_volume}}},
      {"crushed_zone",
       {{"boundaries", m.crushed.boundaries}, {"volume", m.crushed.volume}, {"depth", m.crushed.depth}}},
      {"sheet_dimension", m.sheet_dimension},
  };
}

}  // namespace pdsfem::analysis
