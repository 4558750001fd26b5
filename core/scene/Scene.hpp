#pragma once
//! A scene: one JSON document (SI units, named keys) parsed once into typed structs and
//! validated. The built-in default document is also the schema of allowed keys: a key that the
//! defaults do not have is unknown, a value whose JSON type differs from the default's is wrong.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/SimpleSettings.hpp"

namespace riser {

enum class SceneKind { Riser, Box, Particle };
enum class GasModel { Simple, Uniform, Off };
enum class Coupling { TwoWay, OneWay };
enum class Weighting { Nearest, CloudInCell };
//! How the gas momentum equation takes the drag reaction F_p (Eq. 21): explicitly, as the paper's
//! source evaluated with the gas velocity the particles saw, or linearised in the new gas velocity
//! (F_p - B (u - u_old), B = -dF_p/du from the particles' drag factors; Simple.cpp).
enum class DragCoupling { Implicit, Explicit };
using MomentumSolver = gas::MomentumSolver;  // SIMPLE's u* update (core/params/SimpleSettings.hpp)
enum class DragLaw { MorsiAlexander, Off };
enum class CollisionScheme { Nanbu, Ntc };
enum class Integrator { Euler = 0, SemiImplicit = 1, Rk2 = 2, Exponential = 3, Cvode = 4 };

struct Geometry {
  double width = 0.080;   // [m] channel width W (y)
  double height = 2.0;    // [m] channel height L (z)
  int ny = 20, nz = 100;  // cells across and along the channel (both phases)
  double dy() const { return width / ny; }
  double dz() const { return height / nz; }
};

struct GasParams {
  GasModel model = GasModel::Simple;
  // The solver's parameters take their defaults from the solver's (one source; their reasons
  // are in docs/PERFORMANCE.md, "The SIMPLE defaults"; core/params/SimpleSettings.hpp).
  double superficial_velocity = gas::kSimpleDefaults.superficial_velocity;  // [m/s] U, eps u_z at the inlet
  double density = gas::kSimpleDefaults.density;  // [kg/m^3] rho_f
  double kinematic_viscosity = 1.515e-5;  // [m^2/s] nu
  std::array<double, 2> uniform_velocity{0.0, 0.0};  // [m/s] (u_y, u_z) for model "uniform"
  Coupling coupling = Coupling::TwoWay;
  Weighting weighting = Weighting::Nearest;
  DragCoupling drag_coupling = DragCoupling::Implicit;
  double eps_min = gas::kSimpleDefaults.eps_min;        // [-] floor of the void fraction in the gas solve
  double tolerance = gas::kSimpleDefaults.tolerance;    // [-] SIMPLE convergence: scaled mass residual
  int max_iterations = gas::kSimpleDefaults.max_iterations;  // SIMPLE outer iterations per step
  int max_unconverged_steps = 50;  // the run fails past this many non-converged steps
  double relax_velocity = gas::kSimpleDefaults.relax_velocity;  // [-] SIMPLE under-relaxation of velocity
  double relax_pressure = gas::kSimpleDefaults.relax_pressure;  // [-] SIMPLE under-relaxation of pressure
  MomentumSolver momentum_solver = gas::kSimpleDefaults.momentum_solver;
  double mu() const { return density * kinematic_viscosity; }  // [Pa s]
};

struct ParticleParams {
  double diameter = 0.5e-3;  // [m] d
  double density = 2620.0;   // [kg/m^3] rho_p
  double restitution = 0.94; // [-] e_p
  double friction = 0.28;    // [-] mu_Fp
  double mass() const;       // [kg] rho_p pi d^3 / 6
  double inertia() const;    // [kg m^2] m d^2 / 10
  double volume() const;     // [m^3] pi d^3 / 6
};

struct WallParams {
  double restitution = 0.94;  // [-] e_w
  double friction = 0.28;     // [-] mu_Fw
};

struct InletParams {
  double solids_mass_flux = 25.0;  // [kg/(m^2 s)] Q_p
  int particles_per_step = 25;     // N_IN
  double mean_velocity = 0.4;      // [m/s] V_i, upward
  double fluctuation = 0.2;        // [m/s] v'_i, magnitude of the isotropic fluctuation
};

struct PhysicsSwitches {
  std::array<double, 2> gravity{0.0, -9.81};  // [m/s^2] (g_y, g_z)
  DragLaw drag = DragLaw::MorsiAlexander;
  bool magnus = true;
  bool saffman = true;
  bool torque = true;
  bool collisions = true;
  bool walls = true;  // false only in the periodic box
};

struct Numerics {
  double dt = 5e-4;  // [s]
  CollisionScheme collision_scheme = CollisionScheme::Nanbu;
  bool subcycling = true;   // per-cell sub-cycling when P_ij > 1/N (Nanbu)
  int max_subcycles = 1024; // refuse (SolverError) beyond this many sub-steps in one cell
  Integrator integrator = Integrator::Euler;
  double rtol = 1e-8;  // [-] relative tolerance of the cvode integrator
};

struct RunParams {
  double t_end = 10.0;  // [s]
};

struct OutputParams {
  double series_interval = 0.01;     // [s] 0 = every step
  double field_interval = 0.05;      // [s] 0 = no field snapshots
  double checkpoint_interval = 0.0;  // [s] 0 = only on signal and at the end when asked
  bool final_particles = true;       // write /particles/final
};

struct BoxParams {
  int particles = 10000;         // simulated particles in the periodic box
  double solid_fraction = 0.01;  // [-] physical solid volume fraction (sets alpha)
  double temperature = 1e-9;     // [J] initial T = (m/3) <|v'|^2>, Maxwellian
};

struct SingleParticle {
  std::array<double, 2> position{0.04, 1.0};      // [m] (y, z)
  std::array<double, 3> velocity{0.0, 0.0, 0.0};  // [m/s]
  std::array<double, 3> spin{0.0, 0.0, 0.0};      // [rad/s]
};

struct Scene {
  SceneKind kind = SceneKind::Riser;
  Geometry geometry;
  GasParams gas;
  ParticleParams particles;
  WallParams walls;
  InletParams inlet;
  PhysicsSwitches physics;
  Numerics numerics;
  RunParams run;
  OutputParams output;
  BoxParams box;
  SingleParticle particle;
  nlohmann::json resolved;  //!< the full validated document (defaults filled in), written to output

  //! alpha: physical particles per simulated particle per metre of depth (Eq. 16 for the
  //! riser; from the solid fraction in the box; 1 for a single particle).
  double alpha() const;
  //! n/N of Eq. 17 for a collision cell of this geometry.
  double numberDensityPerSimulated() const { return alpha() / (geometry.dy() * geometry.dz()); }
  long long stepCount() const;  //!< steps to reach run.t_end
};

//! The default document: the paper's riser (Table 1, W = 80 mm, U = 5, Q_p = 25), i.e. the
//! member initialisers above written out by sceneJson (the one definition of every default).
const nlohmann::json& defaultSceneJson();
//! The document of a scene's typed values (every key, whatever `resolved` holds); the parser's
//! inverse: sceneJson(parseScene(doc)) == doc for a resolved document.
nlohmann::json sceneJson(const Scene& s);
//! Names of the built-in scenes, and their documents (overlays merged onto the defaults).
std::vector<std::string> builtinSceneNames();
nlohmann::json builtinScene(const std::string& name);  // throws SceneError with the list

//! Merge a user document onto the defaults, checking keys and types; throws SceneError naming the
//! JSON pointer. `origin` (a file name or "--set") prefixes messages.
nlohmann::json resolveScene(const nlohmann::json& user, const std::string& origin = "scene");
//! Apply `key.path=value` (value parsed as JSON, else taken as a string) onto a document.
void applyOverride(nlohmann::json& doc, const std::string& assignment);
//! Typed read plus range and consistency checks of a resolved document.
Scene parseScene(const nlohmann::json& resolved);
//! Load from a file path or a built-in name, apply overrides, resolve and parse.
Scene loadScene(const std::string& fileOrName, const std::vector<std::string>& overrides = {});
//! Parse JSON text, with errors naming `origin` and the line/column.
nlohmann::json parseJsonText(const std::string& text, const std::string& origin);
nlohmann::json readJsonFile(const std::string& path);

//! Closest key by edit distance among `candidates`, or "" if none is close.
std::string closestKey(const std::string& key, const std::vector<std::string>& candidates);
//! The accepted names of an enumerated scene key by its JSON pointer ("/numerics/integrator"), in
//! the parser's order; empty for a key that is not an enumeration. The parser's own table.
std::vector<std::string> sceneChoices(const std::string& pointer);

//! The values a numeric scene key accepts, as its parser checks them.
struct SceneNumberRange {
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  bool integer = false;
  const char* description = "";  //!< as the parser's message says it: "a number in [0, 1]"
  bool contains(double x) const;
};
//! The range of a numeric scene key by its JSON pointer ("/particles/restitution"); none for a key
//! that is not a number. The parser's own table (visitSceneFields), so the two cannot differ.
std::optional<SceneNumberRange> sceneNumberRange(const std::string& pointer);

}  // namespace riser

namespace riser {
//! Hash of a resolved scene document: hex16(fnv1a64(doc.dump())). nlohmann::json keeps object
//! keys sorted, so equal documents hash equally whatever their key order in the file.
std::string sceneHash(const nlohmann::json& resolved);
//! The `--set` assignment that moves a scene's end to `t_end` (how a continuation resumes), spelt
//! so that the resumed scene is exactly sceneRunTo(resolved, t_end).
std::string runToOverride(double t_end);
//! A resolved scene with run.t_end = `t_end`: the scene of a realization continued to that end.
//! Its sceneHash is the one a continued result carries (ensemble/Results.cpp checks it).
nlohmann::json sceneRunTo(const nlohmann::json& resolved, double t_end);
}  // namespace riser
