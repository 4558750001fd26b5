#pragma once
//! The sequential threshold design (docs/ADAPTIVE.md): from the realizations so far and the current
//! U_c estimate, where the next batch runs (new velocities) and how much (more seeds at a velocity
//! already sampled), or why the design stops. A pure function: no files, no clock, no randomness,
//! so a design resumed after a crash takes the decisions an uninterrupted one takes.
//!
//! The rule is the three-phase scheme of sequential sensitivity testing (Wu & Tian 2014; Neyer
//! 1994), with the estimands U_L (level crossing) or U_50 (logistic) in place of a parametric probit:
//!  1. initial: `initial_velocities` evenly spaced over u_range, `seeds.count` seeds each;
//!  2. explore, while the estimator locates nothing: bisect the widest gaps between the
//!     velocities sampled so far (Robbins-Monro style bracketing; under one-sided data only the
//!     side where the transition must lie);
//!  2b. straddle, while it supports none but the developed realizations already change class (one
//!     unstable run is thin evidence): sample between the highest unstable and the lowest stable
//!     velocity, replicating their ends once the lattice between them is used up;
//!  3. refine, once it does. U_L: the set is a union of grid gaps whose interior velocities are all
//!     ambiguous; bisect those gaps (widest first) and give leftover slots as more seeds to the
//!     ambiguous velocities (a two-stage design for the inverse of a monotone regression: Tang,
//!     Banerjee, Michailidis and Mankad). U_50: split the interval or bracket into equal parts. New
//!     velocities are snapped to a lattice of step `resolution`; a lattice site already sampled
//!     gets more seeds instead (probabilistic bisection with batched replicates, Waeber, Frazier and
//!     Henderson 2013; Rodriguez and Ludkovski 2020).
//! Failed or choking realizations are data: a velocity whose realizations mostly choke bounds the
//! range from below, one with two numerical failures gets no more seeds.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/CriticalVelocity.hpp"
#include "ensemble/Spec.hpp"

namespace riser::adaptive {

//! One decided realization as its files say.
struct Outcome {
  enum class Kind { Pending, Developed, Undeveloped, Failed };
  double u = 0;
  int seed_index = 0;
  Kind kind = Kind::Pending;
  double y = 0;             //!< the order parameter (Developed)
  bool unstable = false;    //!< y above the unstable threshold (Developed)
  bool choking = false;     //!< Undeveloped because most of the solids fell out of the bottom
  //! Undeveloped on the dense branch (choking or accumulating at its end): counted above the level
  //! by U_L (analysis::Outcome::Dense); an undeveloped run that is not is unresolved.
  bool dense = false;
  double core_seconds = 0;  //!< recorded wall time of the realization (Developed, Undeveloped, Failed)
  std::string cause;        //!< why not developed, or the failure
};

//! Which rule chose a batch (the three phases above, and the straddle between them).
enum class Phase { Initial, Explore, Straddle, Refine };
//! Why a design stopped: its range is as narrow as asked, the next batch would pass the budget, the
//! cap on batches, or no usable velocity is left.
enum class StopReason { IntervalWidth, Budget, MaxBatches, Exhausted };
//! The names design.json, the report and the log use ("initial", ..., "interval_width", ...).
const char* phaseName(Phase p);
const char* stopReasonName(StopReason s);
std::optional<Phase> parsePhase(const std::string& name);
std::optional<StopReason> parseStopReason(const std::string& name);

struct Decision {
  std::vector<ensemble::DesignPoint> add;  //!< velocities and how many more seeds each gets
  Phase phase = Phase::Initial;            //!< meaningless when stopping
  std::optional<StopReason> stop;          //!< set: the design stops (add is empty)
  std::string why;                         //!< one sentence, for the history and the report
  double predicted_core_hours = 0;         //!< of `add`, from the recorded costs nearby
};

//! The lattice site nearest to u: u_lo + k * step, clamped to [u_lo, u_hi], rounded to 1e-9 m/s so
//! a velocity has one spelling (its point id depends on it).
double snap(const ensemble::AdaptiveDesign& d, double u);

//! The next decision. `est` is the design's estimator on the developed outcomes (null before the
//! first batch); `batches` how many batches were decided before this one.
Decision decide(const ensemble::AdaptiveDesign& d, int seeds_per_velocity, const std::vector<Outcome>& so_far,
                const analysis::CriticalVelocity* est, int batches);

//! Velocities with how many seeds they have, in first-decided order, after applying `add`.
std::vector<ensemble::DesignPoint> accumulate(std::vector<ensemble::DesignPoint> points,
                                              const std::vector<ensemble::DesignPoint>& add);

//! The width of the estimator's range (interval or bracket), +inf when open or unsupported.
double rangeWidth(const analysis::CriticalVelocity* est);

//! The estimator on outcomes directly (the synthetic benchmark; the driver uses the analysis of the
//! files, which calls the same functions): developed outcomes, strata by velocity.
analysis::CriticalVelocity estimate(const std::vector<Outcome>& so_far, layout::Estimator estimator,
                                    const analysis::UcOptions& opt);

}  // namespace riser::adaptive
