#pragma once
//! A study spec (one JSON document) and its expansion into realizations. Validated once, at
//! load: every error names the spec file and the JSON path, and every grid point's scene is
//! resolved and range-checked before anything runs. Formats: docs/ENSEMBLE.md; ids and seeds:
//! docs/DETERMINISM.md.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/SampleDesign.hpp"
#include "layout/Estimator.hpp"
#include "layout/StudyIndex.hpp"

namespace riser::ensemble {

//! The paper's rule for the inlet count: N_IN = below for U < threshold, `from` for U >= threshold.
struct InletCountRule {
  bool enabled = true;
  double threshold = 8.0;  // [m/s]
  int below = 25;
  int from = 50;
};

//! The developed region that analysis uses (passed through to index.json).
struct Developed {
  double t_discard = 0.0;  // [s]
  double z_min = 0.0;      // [m]
  double z_max = 0.0;      // [m]; 0 in the spec means "the channel height"
  //! [s] a realization not developed at run.t_end is continued up to this end (docs/ENSEMBLE.md,
  //! "Continuation"); < 0: the default, kDefaultExtendFactor x run.t_end; = run.t_end: never.
  double extend_to = -1.0;
  //! [s] the continuation's step, each re-checked on its own window; < 0: the window's length.
  double extend_step = -1.0;
};

//! The default cap of a continuation, a multiple of the protocol's run.t_end. Two: the committed
//! adaptive design's 5 s runs left 8 of 34 undeveloped (3 of 4 at 5.1 m/s), the 10 s protocol of
//! fig4 1 of 6 at 5.0 m/s; twice the length is one to three fresh windows more, at most the cost
//! of the undeveloped share again (docs/ENSEMBLE.md, "Continuation").
inline constexpr double kDefaultExtendFactor = 2.0;

//! How one point's realizations are continued: to `t_end` first, then while the developed check
//! of the window [windowStart(T), T] fails, to min(T + step, cap). The window keeps the study's
//! length, so each check sees the protocol's sample size at the new end.
struct Extension {
  double t_end = 0;      //!< [s] the point's run.t_end (the protocol's end)
  double cap = 0;        //!< [s] the last end; == t_end: no continuation
  double step = 0;       //!< [s]
  double t_discard = 0;  //!< [s] the study's window start at t_end
  bool enabled() const { return cap > t_end; }
  //! The window's start for a run ending at T (rounded to the nanosecond, as next() is).
  double windowStart(double t_run_end) const;
  //! The next end after T on the grid t_end + k step (rounded to the nanosecond, so 0.2 + 0.1 is
  //! written 0.3), or the cap.
  double next(double t) const;
  //! The record's and runs/<id>.extend.json's form (docs/STUDY_LAYOUT.md).
  nlohmann::json toJson() const;
  static Extension fromJson(const nlohmann::json& j, const std::string& origin);
};

//! One key -> value assignment, dotted scene key (`gas.superficial_velocity`).
using Assignment = std::pair<std::string, nlohmann::json>;

//! The estimator a design stops on: level or logistic (layout/Estimator.hpp; the onset is descriptive).
using layout::Estimator;

//! `design.adaptive`: a sequential threshold design (docs/ADAPTIVE.md). The velocities are chosen
//! batch by batch from the results so far; the spec then has no `grid` and no `points`, and
//! `seeds.count` is the number of seeds each newly chosen velocity gets.
struct AdaptiveDesign {
  bool enabled = false;
  std::string target = "critical_velocity";
  Estimator estimator = Estimator::Level;  //!< whose range the stopping rule reads
  std::string velocity_key = "gas.superficial_velocity";  //!< analysis.velocity_key
  double u_lo = 0, u_hi = 0;        //!< [m/s] the range the design may sample
  double interval_width = 0;        //!< [m/s] stop when the U_c interval is at most this wide
  double budget_core_hours = 0;     //!< stop before a batch would take the spent core-hours past this
  int batch = 4;                    //!< realizations per batch (after the first)
  int initial_velocities = 4;       //!< velocities of the first batch, evenly spaced over u_range
  double resolution = 0;            //!< [m/s] lattice the velocities are snapped to (0: interval_width / 2)
  int max_batches = 30;             //!< a hard cap on batches, the initial one included
  double step() const { return resolution > 0 ? resolution : 0.5 * interval_width; }
};

//! `uncertain`: scene inputs drawn from distributions by a sample design (docs/ENSEMBLE.md,
//! "Uncertain inputs"). Each input sample is one point of the study (crossed with the grid), its
//! values the sampled inputs, so its id and seeds follow from its values as for any point and a
//! larger `samples` of an extensible design (Monte Carlo, Sobol', Saltelli) adds points and reruns
//! nothing.
struct UncertainInputs {
  enum class Design { MonteCarlo, LatinHypercube, Sobol, Saltelli };
  struct Input {
    std::string key;  //!< dotted scene key
    sampling::InputDistribution distribution;
    nlohmann::json leaf;  //!< the scene's default value at the key: the JSON type of its samples
  };
  bool enabled = false;
  std::vector<Input> inputs;                        //!< in file order: the design's coordinates
  Design design = Design::Sobol;
  sampling::DesignKind base = sampling::DesignKind::Sobol;  //!< Saltelli: the base sequence of A and B
  std::size_t samples = 0;                          //!< input samples (Saltelli: rows, N (d + 2) runs)
  std::uint64_t seed = 1;                           //!< the design seed
  //! The input samples the design runs: samples, or samples (d + 2) for Saltelli.
  std::size_t runs() const;
};
const char* uncertainDesignName(UncertainInputs::Design d);

//! Bounds on the size of one study, checked by parseSpec before anything is expanded (docs/
//! ENSEMBLE.md): each point holds its resolved scene (~11 KB), each realization ~100 bytes, and
//! every command (plan, status, make, analyze) expands the whole plan.
constexpr std::size_t kMaxPoints = 20000;          //!< grid product x explicit points
constexpr std::size_t kMaxRealizations = 1000000;  //!< points x seeds.count

struct StudySpec {
  std::string origin;    //!< the spec file as given on the command line (prefixes messages)
  std::string base_dir;  //!< directory relative scene paths are taken from
  nlohmann::json raw;    //!< the document as given
  std::string name;
  nlohmann::json scene_user;  //!< the base scene document before resolution (built-in, file or inline)
  std::string scene_origin;   //!< "paper", a path, or "inline"
  std::vector<Assignment> set;
  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid;  //!< in file order
  std::vector<std::string> point_keys;                                    //!< keys of `points`
  std::vector<std::vector<Assignment>> points;
  InletCountRule inlet_rule;
  int seed_count = 1;
  std::uint64_t seed_root = 0;
  Developed developed;
  bool developed_z_max_given = false;
  nlohmann::json analysis = nlohmann::json::object();
  AdaptiveDesign design;  //!< `design.adaptive`; disabled for grid studies
  UncertainInputs uncertain;  //!< `uncertain`; its samples are `points`, described by `point_samples`
  //! Per explicit point drawn by `uncertain`: its run, and for Saltelli its row and block; empty otherwise.
  std::vector<layout::DesignSample> point_samples;
  //! What the spec leaves to a default the reader should know of (a distribution truncated to its
  //! key's valid range without a `range`): printed by every `riser study` command, in index.json
  //! and in the report.
  std::vector<std::string> warnings;
};

struct Point {
  std::string point_id;    //!< hex16 of the canonical grid coordinates (docs/DETERMINISM.md)
  nlohmann::json values;   //!< grid key -> value, as resolved (5 and 5.0 are the same point)
  nlohmann::json derived;  //!< keys set by derived rules, e.g. {"inlet.particles_per_step": 50}
  nlohmann::json scene;    //!< the resolved scene
  std::string scene_hash;  //!< riser::sceneHash(scene)
  std::optional<layout::DesignSample> sample;  //!< an uncertain-input point's place in its design; none otherwise
};

struct Realization {
  std::string id;  //!< hex16(hashCombine(fnv1a64(scene_hash), seed))
  std::size_t point = 0;
  int seed_index = 0;
  std::uint64_t seed = 0;  //!< < 2^63
  std::string path() const { return "runs/" + id + ".h5"; }
};

struct Plan {
  StudySpec spec;
  std::vector<std::string> grid_keys;  //!< grid keys then point keys
  std::vector<Point> points;
  std::vector<Realization> realizations;
  Developed developed;  //!< with z_max filled in
  const Realization* find(const std::string& id) const;
  //! The continuation of one point's realizations.
  Extension extension(const Point& p) const;
};

//! The one rule for a study's name, which names its directory under the results root: a non-empty
//! string of letters, digits, '_', '-', '.' that does not start with '.'. Returns what is wrong
//! with `name` (the spec's message after "/name: ", e.g. "expected a non-empty string of letters,
//! digits, '_', '-', '.', got \"a/b\""), or nothing for a valid name. parseSpec applies it; so must
//! every other reader of a spec's name.
std::optional<std::string> studyNameProblem(const nlohmann::json& name);

//! Parse and check a spec document; throws riser::SceneError naming `origin` and the JSON path.
StudySpec parseSpec(const nlohmann::ordered_json& doc, const std::string& origin, const std::string& base_dir);
StudySpec loadSpec(const std::string& path);
//! Expand to points and realizations; resolves and validates every point's scene.
Plan expand(const StudySpec& spec);
inline Plan loadPlan(const std::string& path) { return expand(loadSpec(path)); }
//! A velocity chosen by an adaptive design and how many seeds it has so far (seed indices 0..seeds-1).
struct DesignPoint {
  double u = 0;
  int seeds = 0;
};
//! The plan of an adaptive spec at the given velocities: one point per velocity (in the order given),
//! its first `seeds` seeds, ids and seeds derived exactly as for a grid point with those values.
Plan expandAt(const StudySpec& spec, const std::vector<DesignPoint>& at);

//! Seed and id derivation (docs/DETERMINISM.md).
std::string pointId(const nlohmann::json& values);
std::uint64_t realizationSeed(std::uint64_t root, const std::string& point_id, int seed_index);
std::string realizationId(const std::string& scene_hash, std::uint64_t seed);

//! Every leaf key of the scene, dotted (`gas.superficial_velocity`); arrays are leaves.
const std::vector<std::string>& sceneLeafKeys();
//! The JSON pointer of a dotted key.
std::string pointerOf(const std::string& dotted);
//! "gas.superficial_velocity=5, particles.restitution=0.9" (for messages and listings).
std::string describeValues(const nlohmann::json& values);

}  // namespace riser::ensemble
