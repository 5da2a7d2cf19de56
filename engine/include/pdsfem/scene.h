// A scene: everything one impact simulation needs, in SI units. Every field has a default (the
// study's Table 1 values where it gives one); a JSON scene overrides only what differs. The parser
// rejects unknown keys and bad values with the JSON pointer of the field, the rule and the value.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "pdsfem/status.h"

namespace pdsfem {

struct GlassParams {
  double young_modulus = 71.9e9;    // Pa
  double poisson_ratio = 0.23;      // 1
  double density = 2495.0;          // kg/m^3
  double fracture_energy = 7.8125;  // J/m^2, G_c per unit area of a broken dual boundary
  // Pa, sigma_t of the coupled initiation criterion (finite fracture mechanics): a boundary away
  // from every crack breaks only when its normal stress, averaged over the tets round it, reaches
  // this as well as the energy condition. 0: energy condition alone (strength falls as h^-1/2).
  double tensile_strength = 1.2e9;
  // Pa, the strength of the boundaries whose dual facet does not reach a free face (the top face
  // or the chipping wall): glass's strength is that of its surface flaws, and the bulk holds fewer
  // (docs/fracture.md section 41). Front boundaries grow by the energy condition wherever they
  // are. Empty (default): tensile_strength everywhere. At least tensile_strength when given.
  std::optional<double> interior_strength;
  // J/m^2, G_IIc of the mixed-mode rule G_I / G_c + G_rest / G_IIc >= 1 under fracture.release
  // "principal" or "mode_I": G_I is the opening-mode part of a boundary's release, G_rest = dW - G_I
  // the rest of it (mostly the shear modes, with a cross term). Empty (default): only the opening
  // counts, so shear alone does not break glass. At least fracture_energy (docs/fracture.md
  // section 37).
  std::optional<double> shear_fracture_energy;
};

struct PlateParams {
  std::array<double, 3> size = {150e-6, 150e-6, 60e-6};  // m: X (along the edge), Y (depth), Z
};

enum class ContactLaw { kExchange, kPenalty };

struct ImpactorParams {
  double diameter = 25e-6;      // m
  double density = 7874.0;      // kg/m^3 (steel)
  double velocity = 100.0;      // m/s, into the plate (-y)
  double edge_distance = 5e-6;  // m, d: impact point to the chipping wall z = Z
  double restitution = 1.0;     // e_ipt of the sphere-particle momentum exchange (Hertz-matched)
  // How the sphere pushes the glass (docs/fracture.md section 22): kExchange, the study's momentum
  // exchange with restitution, particle by particle; kPenalty, a force k_i (R - |x_i - c|) along the
  // normal on every particle inside the sphere, with k_i / m_i = penalty_stiffness omega_max^2 (the
  // dt bound's).
  ContactLaw contact_law = ContactLaw::kExchange;
  double penalty_stiffness = 0.1;  // dimensionless, (0, 1]
};

// How the plate is meshed: kLattice, a graded body-centred-cubic lattice, jittered, and its
// Delaunay tets (fast, near-congruent tets, but the lattice's planes steer cracks, docs/fracture.md
// section 38); kIsotropic, CGAL Mesh_3's Delaunay refinement with the box's faces and edges
// meshed with the volume, smoothed and exuded (no preferred planes; tens of times slower to mesh).
enum class MeshGenerator { kLattice, kIsotropic };

struct MeshParams {
  double fine_spacing = 0.6e-6;    // m, (volume per node)^(1/3) near the impact point
  double coarse_spacing = 9.6e-6;  // m, the same far from it
  double fine_radius = 15e-6;      // m, radius around the impact point kept at fine spacing
  // JSON "auto": fine_radius = auto_fine_radius(scene), set by the parser and Simulation::create.
  bool fine_radius_auto = false;
  double grading = 0.3;  // spacing growth per unit distance past fine_radius (m/m)
  MeshGenerator generator = MeshGenerator::kLattice;
  std::uint64_t seed = 1;   // the lattice's jitter, or the isotropic mesher's random stream
  double jitter = 0.15;     // the lattice's jitter amplitude as a fraction of the local lattice cell
  double max_nodes = 30e6;  // refuse scenes whose estimated node count is larger
};

// kPaper: the study's exchange on the whole relative velocity (reverses its tangential part);
// kFrictionless: normal part only (Hertz's assumption); kCoulomb: normal exchange plus a
// tangential impulse of at most friction times the normal one that never reverses the sliding.
enum class ContactModel { kPaper, kFrictionless, kCoulomb };
enum class CompressionTest { kOpening, kNormalStress };
// What must reach G_c A. kPrincipal (default): the release of the jump's part along the largest
// principal direction of the boundary's averaged stress, ([u].m) m, the opening the tension
// drives; kModeI: the release of the opening along the boundary's own normal, ([u].n) n, which a
// planar crack through a lattice pays for on every tilted boundary (docs/fracture.md); with both,
// the whole release as well, so that no break creates energy. kTotal: the whole release.
enum class ReleaseMode { kModeI, kTotal, kPrincipal };
// Which intact boundaries a break puts on the crack front (grown by the energy condition alone):
// kEdge, those sharing a tet with it; kNodes, those of every tet holding either of its particles
// (about two cells wide).
enum class FrontReach { kEdge, kNodes };
// What a broken boundary whose particles have closed on each other does. kCarry (default): it
// carries compression again, through the normal stiffness it had before it broke (a spring on the
// normal gap that acts only while the gap is negative; conservative, in the ledger's strain
// energy), and no momentum is exchanged: a closed crack in glass transmits compression, and
// without it the contact zone crushes into debris (docs/fracture.md section 13). kCollide (the
// study's): the particles exchange momentum when they meet (contact.model, glass_restitution).
enum class ClosedFaces { kCollide, kCarry };
// Which breaks would branch a crack within one cell, and are refused (docs/fracture.md section 42).
// kFree (default): none. kNoShatteredTets: a break that would leave a tet with all six of its
// boundaries broken, its four particles cut apart within it. kNoJunctions: a break that would leave
// a face of one of its tets with all three edges broken, three crack facets meeting along one line;
// a cut between two sets of particles never does (a face holds at most two edges that cross it),
// so cracks stay sheets, but a front that turns then cannot leave the one-cell stub it would.
enum class Branching { kFree, kNoShatteredTets, kNoJunctions };

struct ContactParams {
  ContactModel model = ContactModel::kFrictionless;
  double friction = 0.1;           // Coulomb coefficient mu (used by kCoulomb only)
  double glass_restitution = 1.0;  // e_gls across broken boundaries
};

struct FractureParams {
  bool enabled = true;
  ReleaseMode release = ReleaseMode::kPrincipal;
  // m from the impact point within which a crack may start away from existing cracks; empty:
  // mesh.fine_radius. Outside it cracks only grow from their fronts. Griffith on a boundary of size
  // h acts like a flaw of size h, so coarse graded cells would start spurious cracks.
  std::optional<double> nucleation_radius;
  // Which boundaries count as in compression and never break (physics/griffith.h): "opening",
  // those whose particles do not move apart; "normal_stress" (default), also those the stress
  // presses shut, so shear under the sphere does not break them (docs/fracture.md).
  CompressionTest compression_test = CompressionTest::kNormalStress;
  // Weibull modulus of the boundaries' strengths (seeded by mesh.seed): strength of boundary e is
  // glass.tensile_strength * (-ln(1 - q_e) / ln 2)^(1/m), q_e uniform, so the median is the
  // strength; 0: every boundary has glass.tensile_strength.
  double weibull_modulus = 0;
  FrontReach front_reach = FrontReach::kEdge;
  ClosedFaces closed_faces = ClosedFaces::kCarry;
  // m/s: a crack-front boundary may break only once a crack running at this speed from a broken
  // neighbour could have reached it (midpoint distance / speed after that neighbour broke).
  // Empty: the glass's Rayleigh speed. 0: no limit (only the one-ring-per-step rule).
  std::optional<double> max_crack_speed;
  Branching branching = Branching::kFree;
  // With branching other than kFree: a refused break passes anyway once its criterion ratio
  // (opening release / (G_c A), or the mixed-mode rule's sum) reaches this. Empty: never.
  std::optional<double> branch_ratio;
};

enum class Scheme { kLeapfrog, kForestRuth, kPefrl, kBilateral };

struct TimeParams {
  Scheme scheme = Scheme::kLeapfrog;
  std::optional<double> dt;        // s; empty: safety * stable limit
  double safety = 0.9;             // fraction of the stable dt used when dt is empty
  bool allow_unstable_dt = false;  // explicit override to study instability
  // Stiffness-proportional damping of the mesh's highest modes: the ratio of critical damping at
  // omega_max of the dt bound, so beta = 2 damping / omega_max and a mode of frequency omega is
  // damped at damping * omega / omega_max, which vanishes as the mesh is refined. Leapfrog only when
  // > 0; it shortens the stable step by sqrt(1 + damping^2) - damping (docs/stability.md).
  // Empty (JSON "auto", the default): damping_ratio(scene) decides, from the rest of the scene; ask
  // it, not this field, for the ratio a run uses.
  std::optional<double> damping;
  double end_time = 100e-9;   // s
  double quiet_time = 10e-9;  // s without breaks after separation that ends a run
};

struct OutputParams {
  double checkpoint_interval = 300.0;  // wall seconds between checkpoints (0: none)
  int keep_checkpoints = 3;
  double force_window = 1e-9;       // s, moving-average window of the reported contact force
  double sample_interval = 0.5e-9;  // s of simulated time between observer samples
  bool pictures = true;
};

struct Scene {
  std::string name = "scene";
  GlassParams glass;
  PlateParams plate;
  ImpactorParams impactor;
  MeshParams mesh;
  ContactParams contact;
  FractureParams fracture;
  TimeParams time;
  OutputParams output;
};

// The study's values; identical to a value-initialised Scene.
Scene default_scene();

// Parses and validates a scene. Errors carry the JSON pointer of the first bad field.
Result<Scene> scene_from_json(const nlohmann::json& doc);
Result<Scene> scene_from_text(const std::string& text);
Result<Scene> scene_from_file(const std::string& path);

// Every field, keys sorted: the scene as run, and the input of the job key.
nlohmann::json scene_to_json(const Scene& scene);
std::string canonical_scene_text(const Scene& scene);

// Validation rules that need more than one field (impact point inside the plate, node budget).
Status validate_scene(const Scene& scene);

const char* scheme_name(Scheme scheme);
const char* contact_model_name(ContactModel model);
const char* contact_law_name(ContactLaw law);
const char* mesh_generator_name(MeshGenerator generator);
const char* compression_test_name(CompressionTest test);
const char* release_mode_name(ReleaseMode mode);
const char* front_reach_name(FrontReach reach);
const char* closed_faces_name(ClosedFaces faces);
const char* branching_name(Branching branching);

// The fine region that "mesh.fine_radius": "auto" gives (m): 5 Hertz contact radii at the peak
// (Eq. 16's delta_max, a = sqrt(R delta_max)), the reach of the cone crack of docs/fracture.md
// (phi 25 um, 200 m/s: flank end 4.9 a from the impact point), and at least 4 fine spacings.
double auto_fine_radius(const Scene& scene);
// The damping ratio a run uses: time.damping where given; "auto" gives kAutoDamping under leapfrog
// when fracture is on, else 0. The damping is there for the ringing a break leaves in the mesh's
// highest modes, which frees single-cell debris round the crack sheets (docs/fracture.md sections
// 23 and 35); a fracture-free run has none to take, and the fourth-order schemes cannot carry the
// damping force.
inline constexpr double kAutoDamping = 0.1;
double damping_ratio(const Scene& scene);
// Sets mesh.fine_radius from the rule when mesh.fine_radius_auto.
void resolve_auto_fields(Scene& scene);

// Rayleigh wave speed (m/s) of the glass: the root of the Rayleigh equation for its E, nu, rho.
double rayleigh_speed(const GlassParams& glass);

// Derived quantities every layer uses.
struct ImpactGeometry {
  double radius;                       // m
  double mass;                         // kg
  std::array<double, 3> impact_point;  // m, (X/2, Y, Z - d) on the top face
};
ImpactGeometry impact_geometry(const Scene& scene);

}  // namespace pdsfem
