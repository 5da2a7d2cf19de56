// Scene <-> JSON. Reading starts from the defaults and overrides only the keys present; writing
// emits every field so the canonical text names the scene completely (it keys the daemon's jobs).
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/damping_words.h"
#include "io/json_reader.h"
#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"

namespace pdsfem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void read_glass(io::JsonReader& r, GlassParams& g) {
  r.number("young_modulus", g.young_modulus, 0, 1e13, true);
  r.number("poisson_ratio", g.poisson_ratio, -0.99, 0.49);
  r.number("density", g.density, 0, 1e5, true);
  r.number("fracture_energy", g.fracture_energy, 0, 1e6, true);
  r.number("tensile_strength", g.tensile_strength, 0, 1e12);
  r.optional_number("interior_strength", g.interior_strength, 0, 1e12, true);
  r.optional_number("shear_fracture_energy", g.shear_fracture_energy, 0, 1e6, true);
}

// Reads `key` as the name of one of `values` (named by `name`) into `out`; a bad value's error
// lists the names.
template <typename E>
void choose_one(io::JsonReader& r, const char* key, std::initializer_list<E> values, const char* (*name)(E), E& out) {
  std::string listed;
  for (E v : values) listed += (listed.empty() ? "\"" : ", \"") + std::string(name(v)) + "\"";
  // `values` lives until the caller's full expression ends, past the (synchronous) choice.
  r.choice(key, listed, [&](const std::string& text) {
    for (E v : values)
      if (text == name(v)) {
        out = v;
        return true;
      }
    return false;
  });
}

void read_impactor(io::JsonReader& r, ImpactorParams& p) {
  r.number("diameter", p.diameter, 0, 1, true);
  r.number("density", p.density, 0, 1e5, true);
  r.number("velocity", p.velocity, 0, 1e4, true);
  r.number("edge_distance", p.edge_distance, 0, 1, true);
  r.number("restitution", p.restitution, 0, 1);
  choose_one(r, "contact_law", {ContactLaw::kExchange, ContactLaw::kPenalty}, contact_law_name, p.contact_law);
  r.number("penalty_stiffness", p.penalty_stiffness, 0, 1, true);
}

void read_mesh(io::JsonReader& r, MeshParams& m) {
  r.number("fine_spacing", m.fine_spacing, 0, 1, true);
  r.number("coarse_spacing", m.coarse_spacing, 0, 1, true);
  r.number_or_word("fine_radius", m.fine_radius, 0, 1, "auto", m.fine_radius_auto);
  r.number("grading", m.grading, 0, 10, true);
  choose_one(r, "generator", {MeshGenerator::kLattice, MeshGenerator::kIsotropic}, mesh_generator_name, m.generator);
  std::int64_t seed = static_cast<std::int64_t>(m.seed);
  r.integer("seed", seed, 0, std::numeric_limits<std::int64_t>::max());
  m.seed = static_cast<std::uint64_t>(seed);
  r.number("jitter", m.jitter, 0, 0.3);
  r.number("max_nodes", m.max_nodes, 1, 2e9);
}

void read_contact(io::JsonReader& r, ContactParams& c) {
  choose_one(r, "model", {ContactModel::kFrictionless, ContactModel::kCoulomb, ContactModel::kPaper},
             contact_model_name, c.model);
  r.number("friction", c.friction, 0, 10);
  r.number("glass_restitution", c.glass_restitution, 0, 1);
}

void read_time(io::JsonReader& r, TimeParams& t) {
  choose_one(r, "scheme", {Scheme::kLeapfrog, Scheme::kForestRuth, Scheme::kPefrl, Scheme::kBilateral}, scheme_name,
             t.scheme);
  r.optional_number("dt", t.dt, 0, 1e-3);
  r.number("safety", t.safety, 0, 1, true);
  r.boolean("allow_unstable_dt", t.allow_unstable_dt);
  bool damping_auto = !t.damping;
  double damping = t.damping.value_or(0);
  r.number_or_word("damping", damping, 0, 0.5, "auto", damping_auto);
  t.damping = damping_auto ? std::nullopt : std::optional<double>(damping);
  r.number("end_time", t.end_time, 0, 1e-2, true);
  r.number("quiet_time", t.quiet_time, 0, 1e-2);
}

void read_output(io::JsonReader& r, OutputParams& o) {
  r.number("checkpoint_interval", o.checkpoint_interval, 0, 1e7);
  r.integer("keep_checkpoints", o.keep_checkpoints, 1, 100);
  r.number("force_window", o.force_window, 0, 1e-3);
  r.number("sample_interval", o.sample_interval, 0, 1e-3, true);
  r.boolean("pictures", o.pictures);
}

void read_scene(io::JsonReader& r, Scene& s) {
  r.string("name", s.name, 200);
  r.object("glass", [&](io::JsonReader& c) { read_glass(c, s.glass); });
  r.object("plate", [&](io::JsonReader& c) { c.number_array("size", s.plate.size.data(), 3, 0, 1, true); });
  r.object("impactor", [&](io::JsonReader& c) { read_impactor(c, s.impactor); });
  r.object("mesh", [&](io::JsonReader& c) { read_mesh(c, s.mesh); });
  r.object("contact", [&](io::JsonReader& c) { read_contact(c, s.contact); });
  r.object("fracture", [&](io::JsonReader& c) {
    c.boolean("enabled", s.fracture.enabled);
    choose_one(c, "release", {ReleaseMode::kModeI, ReleaseMode::kPrincipal, ReleaseMode::kTotal}, release_mode_name,
               s.fracture.release);
    c.optional_number("nucleation_radius", s.fracture.nucleation_radius, 0, 1);
    choose_one(c, "compression_test", {CompressionTest::kOpening, CompressionTest::kNormalStress},
               compression_test_name, s.fracture.compression_test);
    c.number("weibull_modulus", s.fracture.weibull_modulus, 0, 1000);
    choose_one(c, "front_reach", {FrontReach::kEdge, FrontReach::kNodes}, front_reach_name, s.fracture.front_reach);
    choose_one(c, "closed_faces", {ClosedFaces::kCollide, ClosedFaces::kCarry}, closed_faces_name,
               s.fracture.closed_faces);
    c.optional_number("max_crack_speed", s.fracture.max_crack_speed, 0, 1e5, false);
    choose_one(c, "branching", {Branching::kFree, Branching::kNoShatteredTets, Branching::kNoJunctions}, branching_name,
               s.fracture.branching);
    c.optional_number("branch_ratio", s.fracture.branch_ratio, 1, 1e12, false);
  });
  r.object("time", [&](io::JsonReader& c) { read_time(c, s.time); });
  r.object("output", [&](io::JsonReader& c) { read_output(c, s.output); });
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

Scene default_scene() { return Scene{}; }

double damping_ratio(const Scene& scene) {
  if (scene.time.damping) return *scene.time.damping;
  return scene.fracture.enabled && scene.time.scheme == Scheme::kLeapfrog ? kAutoDamping : 0.0;
}

std::string damping_words(const Scene& scene) {
  return "time.damping " + fmt(damping_ratio(scene)) + (scene.time.damping ? "" : " (\"auto\")");
}

const char* scheme_name(Scheme scheme) {
  switch (scheme) {
    case Scheme::kLeapfrog:
      return "leapfrog";
    case Scheme::kForestRuth:
      return "forest_ruth";
    case Scheme::kPefrl:
      return "pefrl";
    case Scheme::kBilateral:
      return "bilateral";
  }
  return "?";
}

const char* contact_model_name(ContactModel model) {
  switch (model) {
    case ContactModel::kPaper:
      return "paper";
    case ContactModel::kFrictionless:
      return "frictionless";
    case ContactModel::kCoulomb:
      return "coulomb";
  }
  return "?";
}

const char* contact_law_name(ContactLaw law) { return law == ContactLaw::kPenalty ? "penalty" : "exchange"; }

const char* mesh_generator_name(MeshGenerator generator) {
  return generator == MeshGenerator::kIsotropic ? "isotropic" : "lattice";
}

const char* front_reach_name(FrontReach reach) { return reach == FrontReach::kEdge ? "edge" : "nodes"; }

const char* closed_faces_name(ClosedFaces faces) { return faces == ClosedFaces::kCollide ? "collide" : "carry"; }

const char* branching_name(Branching branching) {
  switch (branching) {
    case Branching::kFree:
      return "free";
    case Branching::kNoShatteredTets:
      return "no_shattered_tets";
    case Branching::kNoJunctions:
      return "no_junctions";
  }
  return "?";
}

const char* release_mode_name(ReleaseMode mode) {
  switch (mode) {
    case ReleaseMode::kModeI:
      return "mode_I";
    case ReleaseMode::kTotal:
      return "total";
    case ReleaseMode::kPrincipal:
      return "principal";
  }
  return "?";
}

double rayleigh_speed(const GlassParams& g) {
  // Bisection of (2 - x)^2 = 4 sqrt(1 - x k) sqrt(1 - x), x = (c/c_S)^2, k = (c_S/c_L)^2, on (0, 1).
  const double mu = g.young_modulus / (2 * (1 + g.poisson_ratio));
  const double lambda = g.young_modulus * g.poisson_ratio / ((1 + g.poisson_ratio) * (1 - 2 * g.poisson_ratio));
  const double cs2 = mu / g.density, k = mu / (lambda + 2 * mu);
  auto f = [k](double x) { return (2 - x) * (2 - x) - 4 * std::sqrt(1 - k * x) * std::sqrt(1 - x); };
  // f < 0 on (0, x_R) and f > 0 on (x_R, 1]: f(0+) ~ -2 (1 - k) x and f(1) = 1.
  double lo = 1e-9, hi = 1;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0 ? lo : hi) = mid;
  }
  return std::sqrt(0.5 * (lo + hi) * cs2);
}

const char* compression_test_name(CompressionTest test) {
  return test == CompressionTest::kOpening ? "opening" : "normal_stress";
}

ImpactGeometry impact_geometry(const Scene& s) {
  double r = 0.5 * s.impactor.diameter;
  return {r,
          s.impactor.density * 4.0 / 3.0 * M_PI * r * r * r,
          {0.5 * s.plate.size[0], s.plate.size[1], s.plate.size[2] - s.impactor.edge_distance}};
}

Status validate_scene(const Scene& s) {
  const auto& box = s.plate.size;
  if (!(s.impactor.edge_distance < box[2])) {
    return Status::invalid("/impactor/edge_distance", "impact point must lie on the plate: edge_distance " +
                                                          fmt(s.impactor.edge_distance) +
                                                          " must be < plate.size[2] = " + fmt(box[2]));
  }
  // A parameter of the other contact law would be silently ignored: refuse it unless at its default.
  const ImpactorParams defaults;
  if (s.impactor.contact_law == ContactLaw::kPenalty && s.impactor.restitution != defaults.restitution) {
    return Status::invalid("/impactor/restitution",
                           "applies to the momentum exchange (impactor.contact_law "
                           "\"exchange\") only; the penalty contact stores and returns the "
                           "energy, so leave restitution at 1, got " +
                               fmt(s.impactor.restitution));
  }
  if (s.impactor.contact_law == ContactLaw::kExchange && s.impactor.penalty_stiffness != defaults.penalty_stiffness) {
    return Status::invalid("/impactor/penalty_stiffness",
                           "applies to the penalty contact (impactor.contact_law \"penalty\") only, got " +
                               fmt(s.impactor.penalty_stiffness));
  }
  // contact.model is the sphere's, and the crack faces' only when there is fracture and they collide.
  if (s.impactor.contact_law == ContactLaw::kPenalty && s.contact.model != ContactModel::kFrictionless &&
      !(s.fracture.enabled && s.fracture.closed_faces == ClosedFaces::kCollide)) {
    return Status::invalid("/contact/model",
                           std::string("the penalty contact (impactor.contact_law \"penalty\") pushes ") +
                               "along the normal only, and no closed faces collide; contact.model must be "
                               "\"frictionless\", got \"" +
                               contact_model_name(s.contact.model) + "\"");
  }
  // The push is a leapfrog kick; the other schemes' sub-kicks would not see it.
  if (s.impactor.contact_law == ContactLaw::kPenalty && s.time.scheme != Scheme::kLeapfrog) {
    return Status::invalid("/time/scheme",
                           std::string("the penalty contact (impactor.contact_law \"penalty\") is ") +
                               "integrated as a leapfrog kick; time.scheme must be \"leapfrog\", got \"" +
                               scheme_name(s.time.scheme) + "\"");
  }
  if (s.fracture.branch_ratio && s.fracture.branching == Branching::kFree) {
    return Status::invalid(
        "/fracture/branch_ratio",
        std::string("is the ratio at which a break that fracture.branching refuses passes anyway, ") +
            "and fracture.branching \"free\" refuses none: give fracture.branching, got " +
            fmt(*s.fracture.branch_ratio));
  }
  if (s.glass.interior_strength) {
    if (s.glass.tensile_strength == 0) {
      return Status::invalid("/glass/interior_strength",
                             std::string("is the interior's part of the coupled criterion, which ") +
                                 "glass.tensile_strength 0 (the energy condition alone) turns off: give a " +
                                 "tensile_strength, got " + fmt(*s.glass.interior_strength));
    }
    if (*s.glass.interior_strength < s.glass.tensile_strength) {
      return Status::invalid("/glass/interior_strength",
                             "must be at least glass.tensile_strength (" + fmt(s.glass.tensile_strength) +
                                 " Pa): the surface's flaws are the weakest, got " + fmt(*s.glass.interior_strength));
    }
  }
  if (s.glass.shear_fracture_energy) {
    if (s.fracture.release == ReleaseMode::kTotal) {
      return Status::invalid("/glass/shear_fracture_energy",
                             std::string("splits the release into its opening and shear parts, which ") +
                                 "fracture.release \"total\" does not: give \"principal\" or \"mode_I\", got " +
                                 fmt(*s.glass.shear_fracture_energy) + " with \"total\"");
    }
    if (*s.glass.shear_fracture_energy < s.glass.fracture_energy) {
      return Status::invalid("/glass/shear_fracture_energy",
                             "must be at least glass.fracture_energy (" + fmt(s.glass.fracture_energy) +
                                 " J/m^2): below it the shear modes would break more easily than the opening, got " +
                                 fmt(*s.glass.shear_fracture_energy));
    }
  }
  // The damping force is a leapfrog kick's; its stability limit (and the ledger's booking) is that
  // scheme's.
  if (s.time.damping.value_or(0) > 0 && s.time.scheme != Scheme::kLeapfrog) {
    return Status::invalid("/time/damping", std::string("the damping of the mesh's highest modes is ") +
                                                "integrated as a leapfrog kick; time.scheme must be \"leapfrog\" "
                                                "when time.damping > 0, got \"" +
                                                scheme_name(s.time.scheme) + "\"");
  }
  if (s.mesh.generator == MeshGenerator::kIsotropic && s.mesh.jitter != MeshParams{}.jitter) {
    return Status::invalid("/mesh/jitter",
                           "moves the lattice's points (mesh.generator \"lattice\") only; the "
                           "isotropic mesher has no lattice, so leave mesh.jitter at its default " +
                               fmt(MeshParams{}.jitter) + ", got " + fmt(s.mesh.jitter));
  }
  double min_side = std::min({box[0], box[1], box[2]});
  if (!(s.mesh.fine_spacing * 4 <= min_side)) {
    return Status::invalid("/mesh/fine_spacing", "must be at most a quarter of the smallest plate side (" +
                                                     fmt(min_side) + " m), got " + fmt(s.mesh.fine_spacing));
  }
  if (!(s.mesh.coarse_spacing >= s.mesh.fine_spacing)) {
    return Status::invalid("/mesh/coarse_spacing", "must be >= mesh.fine_spacing (" + fmt(s.mesh.fine_spacing) +
                                                       "), got " + fmt(s.mesh.coarse_spacing));
  }
  // The spacing lies in [fine, coarse], so the count lies in [V / coarse^3, V / fine^3]. Decide from
  // those bounds when they suffice: estimate_node_count refines up to 8^12 boxes and took minutes on
  // absurd scenes (fine_spacing 1e-9 in a 1 m plate), so `pdsfem validate` hung on them.
  double volume = box[0] * box[1] * box[2];
  double fewest = volume / (s.mesh.coarse_spacing * s.mesh.coarse_spacing * s.mesh.coarse_spacing);
  double most = volume / (s.mesh.fine_spacing * s.mesh.fine_spacing * s.mesh.fine_spacing);
  double nodes = most <= s.mesh.max_nodes ? most : fewest > s.mesh.max_nodes ? fewest : estimate_node_count(s);
  if (!(nodes <= s.mesh.max_nodes)) {
    return Status::invalid(
        "/mesh/fine_spacing",
        std::string(nodes == fewest ? "the mesh would have at least " : "the mesh would have about ") + fmt(nodes) +
            " nodes, more than mesh.max_nodes = " + fmt(s.mesh.max_nodes) +
            "; coarsen the mesh or raise mesh.max_nodes");
  }
  return Status::ok();
}

Result<Scene> scene_from_json(const nlohmann::json& doc) {
  Scene scene = default_scene();
  io::JsonReader reader(doc, "");
  if (!reader.failed()) read_scene(reader, scene);
  Status status = reader.finish();
  if (!status.is_ok()) return status;
  resolve_auto_fields(scene);
  status = validate_scene(scene);
  if (!status.is_ok()) return status;
  return scene;
}

Result<Scene> scene_from_text(const std::string& text) {
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Status::invalid("/", "not valid JSON");
  return scene_from_json(doc);
}

Result<Scene> scene_from_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::io("cannot read scene file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return scene_from_text(text.str());
}

nlohmann::json scene_to_json(const Scene& s) {
  using nlohmann::json;
  json dt = s.time.dt ? json(*s.time.dt) : json(nullptr);
  return json{
      {"name", s.name},
      {"glass",
       {{"young_modulus", s.glass.young_modulus},
        {"poisson_ratio", s.glass.poisson_ratio},
        {"density", s.glass.density},
        {"fracture_energy", s.glass.fracture_energy},
        {"tensile_strength", s.glass.tensile_strength},
        {"interior_strength", s.glass.interior_strength ? json(*s.glass.interior_strength) : json(nullptr)},
        {"shear_fracture_energy",
         s.glass.shear_fracture_energy ? json(*s.glass.shear_fracture_energy) : json(nullptr)}}},
      {"plate", {{"size", s.plate.size}}},
      {"impactor",
       {{"diameter", s.impactor.diameter},
        {"density", s.impactor.density},
        {"velocity", s.impactor.velocity},
        {"edge_distance", s.impactor.edge_distance},
        {"restitution", s.impactor.restitution},
        {"contact_law", contact_law_name(s.impactor.contact_law)},
        {"penalty_stiffness", s.impactor.penalty_stiffness}}},
      {"mesh",
       {{"fine_spacing", s.mesh.fine_spacing},
        {"coarse_spacing", s.mesh.coarse_spacing},
        {"fine_radius", s.mesh.fine_radius_auto ? json("auto") : json(s.mesh.fine_radius)},
        {"grading", s.mesh.grading},
        {"generator", mesh_generator_name(s.mesh.generator)},
        {"seed", s.mesh.seed},
        {"jitter", s.mesh.jitter},
        {"max_nodes", s.mesh.max_nodes}}},
      {"contact",
       {{"model", contact_model_name(s.contact.model)},
        {"friction", s.contact.friction},
        {"glass_restitution", s.contact.glass_restitution}}},
      {"fracture",
       {{"enabled", s.fracture.enabled},
        {"release", release_mode_name(s.fracture.release)},
        {"nucleation_radius", s.fracture.nucleation_radius ? json(*s.fracture.nucleation_radius) : json(nullptr)},
        {"compression_test", compression_test_name(s.fracture.compression_test)},
        {"weibull_modulus", s.fracture.weibull_modulus},
        {"front_reach", front_reach_name(s.fracture.front_reach)},
        {"closed_faces", closed_faces_name(s.fracture.closed_faces)},
        {"max_crack_speed", s.fracture.max_crack_speed ? json(*s.fracture.max_crack_speed) : json(nullptr)},
        {"branching", branching_name(s.fracture.branching)},
        {"branch_ratio", s.fracture.branch_ratio ? json(*s.fracture.branch_ratio) : json(nullptr)}}},
      {"time",
       {{"scheme", scheme_name(s.time.scheme)},
        {"dt", dt},
        {"safety", s.time.safety},
        {"allow_unstable_dt", s.time.allow_unstable_dt},
        {"damping", s.time.damping ? json(*s.time.damping) : json("auto")},
        {"end_time", s.time.end_time},
        {"quiet_time", s.time.quiet_time}}},
      {"output",
       {{"checkpoint_interval", s.output.checkpoint_interval},
        {"keep_checkpoints", s.output.keep_checkpoints},
        {"force_window", s.output.force_window},
        {"sample_interval", s.output.sample_interval},
        {"pictures", s.output.pictures}}},
  };
}

std::string canonical_scene_text(const Scene& scene) { return scene_to_json(scene).dump(); }

}  // namespace pdsfem
