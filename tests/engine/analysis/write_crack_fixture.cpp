// Writes a run folder with a synthetic crack set (cone, chip or empty), force.csv, energy.csv and
// a result.json holding its morphology, for the Python tests of the crack files and the renderer.
// Prints {"triangles": T, "points": P, "broken": B} on stdout.
//   write_crack_fixture DIR cone|chip|empty
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>

#include "analysis/morphology.h"
#include "io/atomic_file.h"
#include "io/crack_surface.h"
#include "synthetic_cracks.h"

using namespace pdsfem;

namespace {

std::string force_csv() {
  std::ostringstream s;
  s << "time_s,force_raw_N,force_smoothed_N,hertz_force_N\n";
  for (int i = 0; i < 600; ++i) {
    const double t = i * 0.1e-9, tc = 41e-9;
    const double hertz = t < tc ? 0.582 * std::pow(std::sin(std::numbers::pi * t / tc), 1.5) : 0;
    const double raw = 0.95 * hertz * (1 + 0.3 * std::sin(i * 1.7));
    s << t << ',' << raw << ',' << 0.95 * hertz << ',' << hertz << '\n';
  }
  return s.str();
}

std::string energy_csv() {
  std::ostringstream s;
  s << "time_s,kinetic_glass_J,kinetic_sphere_J,strain_J,fracture_J,contact_loss_J\n";
  for (int i = 0; i <= 120; ++i) {
    const double t = i * 0.5e-9, x = std::min(1.0, t / 41e-9), e0 = 4.0e-7;
    const double fracture = 0.02 * e0 * x, sphere = (e0 - fracture) * (1 - 0.9 * std::sin(std::numbers::pi * x));
    const double glass = 0.3 * (e0 - sphere - fracture), strain = 0.7 * (e0 - sphere - fracture);
    s << t << ',' << glass << ',' << sphere << ',' << strain << ',' << fracture << ',' << 0.0 << '\n';
  }
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: write_crack_fixture DIR cone|chip|empty\n");
    return 2;
  }
  const std::string dir = argv[1], kind = argv[2];
  testing::Plate p = testing::synthetic_plate(kind == "chip" ? 4e-6 : 20e-6);
  if (kind == "cone") testing::break_cone(p, 5, 30, 8);
  if (kind == "chip") testing::break_chip(p, 6, 4, 5);
  const io::CrackSurface surface = analysis::crack_surface(p.model, p.broken, p.frame);
  const analysis::Morphology m = analysis::analyse_morphology(p.model, p.broken, p.frame);
  nlohmann::json result = {
      {"morphology", analysis::morphology_to_json(m)},
      {"peak_force_window", 1e-9},
      {"scene", {{"impactor", {{"diameter", 25e-6}, {"velocity", 100.0}, {"edge_distance", p.frame.edge_distance}}}}}};
  Status st = io::make_directories(dir);
  if (st) st = io::write_crack_surface(dir, surface);
  if (st) st = io::write_file_atomically(dir + "/force.csv", force_csv());
  if (st) st = io::write_file_atomically(dir + "/energy.csv", energy_csv());
  if (st) st = io::write_file_atomically(dir + "/result.json", result.dump(2) + "\n");
  if (!st) {
    std::fprintf(stderr, "write_crack_fixture: %s\n", st.to_string().c_str());
    return 1;
  }
  std::printf("%s\n", nlohmann::json{{"triangles", surface.triangles.size()},
                                     {"points", surface.points.size() / 3},
                                     {"broken", surface.broken_boundaries},
                                     {"class", m.crack_class}}
                          .dump()
                          .c_str());
  return 0;
}
