#pragma once
//! The critical velocity as a level crossing (docs/ANALYSIS.md, "Critical velocity"):
//!
//!   U_L = the velocity at which P(y > L) = 1/2, y the order parameter of one realization and L the
//!         declared level (`unstable.threshold`): where the median over seeds crosses L, the median
//!         taken as a non-increasing function of U.
//!
//! A property of the physics and the run protocol: it needs no kink, exists for any monotone curve,
//! and the design changes only its precision. Every realization that ran is an outcome (Outcome):
//! a developed run counts with its y, a run still choking or accumulating at the end of its run
//! counts above L (the dense branch), an unresolved run is counted aside (the report says which
//! way it could move the set), only a failed run is left out.
//!
//! The headline set rests on no shape of the seeds' distribution:
//!  - per velocity the counts above and below L and the exact one-sided binomial p-values of
//!    "the median is above L" and "below L" (sign tests);
//!  - two fixed sequences, one up from the lowest velocity (is the median above L here?), one down
//!    from the highest (below?), each at alpha / 2 and stopping at its first non-rejection. Under a
//!    monotone median the first velocity past U_L on each side is the only one a sequence can err at,
//!    so the set misses with probability at most alpha without any division by the number of
//!    velocities (the fixed-sequence procedure: Maurer, Hothorn and Lehmacher 1995);
//!  - a velocity where no rejection is possible (fewer counted runs than the sign test needs at
//!    alpha / 2, six at 95 %, and not the magnitude test's seeds) is skipped, not a stop: its seeds
//!    are independent of the others', so the first tested velocity past U_L still errs with
//!    probability at most alpha / 2; a lone seed never decides a side;
//!  - the magnitude test (the moderated t bound of the mean of log y, below) may reject in the
//!    sequence only where its assumption is checked at that velocity: at least `magnitude_min_seeds`
//!    developed seeds, none dense or unresolved, all on one side of L (no straddle). Each side names
//!    the velocity and the rule that closed it.
//! The point estimate: an antitonic fit of the per-velocity sample medians of log y (a dense run as
//! above L), interpolated at log L; never clamped: a point outside the set is reported as outside.
//! The raw medians' first-to-last crossing is reported beside it (one point when monotone).
//!
//! The magnitude set (today's method before the sign tests, kept beside the headline as the
//! estimator valid for log-symmetric seeds):
//!  - per velocity the mean of z = log y over the developed seeds and a moderated variance: the
//!    velocity's own sample variance combined with a variance model pooled across velocities (log
//!    variance linear in U, fitted to the bias-corrected log sample variances; its prior degrees of
//!    freedom estimated as in Smyth 2004, capped by the degrees of freedom the trend rests on);
//!  - one-sided bounds per velocity at level alpha / k (Bonferroni over the k tested velocities);
//!  - [A, B]: A the highest velocity significantly above L, B the lowest above A significantly below.
//! References: Tang, Banerjee and Michailidis 2011 (Ann. Statist. 39:1, inverse isotonic regression
//! at a point), Smyth 2004 (moderated variances), Maurer, Hothorn and Lehmacher 1995 (fixed-sequence
//! tests).
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riser::analysis {


enum class LevelClass { Above, Below, Ambiguous };
const char* levelClassName(LevelClass c);

//! What one realization is for the threshold (docs/ANALYSIS.md, "Outcomes"). Every run is one.
enum class Outcome {
  Developed,   //!< passed the developed-state check: counts with its order parameter
  Dense,       //!< still choking or accumulating at the end of its run: the dense branch, above L
  Unresolved,  //!< not developed otherwise (not stationary, too few particles): counted aside
  Failed,      //!< a numerical failure or an unusable file: left out
};
const char* outcomeName(Outcome o);
//! The inverse of outcomeName; nullopt for any other text.
std::optional<Outcome> outcomeFromString(const std::string& name);

//! The rule that classed a velocity in the headline set.
enum class LevelRule { None, Sign, Magnitude };
const char* levelRuleName(LevelRule r);

//! One sampled velocity: its data on the log scale and its class against L.
struct LevelPoint {
  double u = 0;
  std::size_t n = 0;
  double mean = 0;      //!< of z = log y
  double sd = 0;        //!< own sample sd of z (0 for n < 2)
  double var = 0;       //!< moderated variance of one realization's z
  double df = 0;        //!< its degrees of freedom (own n - 1 plus the model's prior df)
  double se = 0;        //!< sqrt(var / n)
  double lower = 0, upper = 0;  //!< one-sided bounds of the mean at level alpha / k
  double fitted = 0;    //!< antitonic fit of the means
  LevelClass mag_cls = LevelClass::Ambiguous;  //!< the magnitude set's class (bounds at alpha / k)
  bool tested = false;  //!< magnitude: false when there is no variance information at all

  // The headline (sign tests in fixed sequence, docs/ANALYSIS.md).
  std::size_t dense = 0, unresolved = 0;  //!< realizations of those outcomes (not in n)
  std::size_t above = 0, below = 0;       //!< counted: developed y > L plus dense; developed y <= L
  double p_above = 1, p_below = 1;        //!< exact one-sided binomial p-values against 1/2
  double median_log = 0;                  //!< sample median of log y over the counted (dense as above L)
  double median_fitted = 0;               //!< its antitonic fit
  bool sequence_tested = false;           //!< reached and tested by a sequence
  bool magnitude_allowed = false;         //!< the magnitude test's assumption checked here
  LevelClass cls = LevelClass::Ambiguous; //!< headline class
  LevelRule rule = LevelRule::None;       //!< what put it Above or Below
  std::size_t counted() const { return above + below; }
};

//! The variance model pooled across velocities: log sigma^2(U) = c0 + c1 (U - u0), and the prior
//! degrees of freedom it carries into each velocity's moderated variance.
struct VarianceModel {
  double c0 = 0, c1 = 0, u0 = 0;
  double prior_df = 0;
  std::size_t velocities = 0;  //!< velocities with a sample variance (n >= 2)
  double var(double u) const;
};

//! The variance model from per-velocity sample variances `s2` of log y with `df` degrees of freedom
//! each (>= 1) at velocities `u` (entries may repeat a velocity: e.g. several input samples).
//! `excessTested`: Smyth's prior degrees of freedom from the excess scatter of the log variances
//! around the trend less two of its standard errors (for a model pooled over many
//! one-degree-of-freedom variances, whose untested excess is mostly noise): at the cap until the
//! scatter exceeds the chi^2 sampling's by two SE, falling continuously beyond; false: Smyth's
//! estimate of the whole excess (what a study's own level crossing uses).
VarianceModel varianceModel(const std::vector<double>& u, const std::vector<double>& s2, const std::vector<double>& df,
                            bool excessTested = false);

struct LevelOptions {
  double level = 0.6;        //!< L, on the order parameter's own scale
  double confidence = 0.95;  //!< of the set
  double floor = 0.02;       //!< order parameters below it are clamped before the log
  //! Counted realizations a velocity needs to be tested in the headline's sequences, and developed
  //! ones (all on one side of L) for the magnitude test to decide there (docs/ANALYSIS.md).
  std::size_t magnitude_min_seeds = 5;
  //! A variance model fitted elsewhere, used instead of the one fitted from these velocities: e.g.
  //! pooled over the input samples of a nested design, each of which has too few velocities and
  //! seeds for its own (UlUnderInputs.hpp).
  std::optional<VarianceModel> variance;
};


//! One side of the headline set: where and by which rule it was closed.
struct SetSide {
  double u = std::numeric_limits<double>::quiet_NaN();  //!< the closing velocity (NaN: open)
  LevelRule rule = LevelRule::None;
  std::string text;  //!< "sign test at 5 m/s: 6 of 6 above L (p = 0.016)", or why it is open
};

struct LevelCrossing {
  double level = 0, log_level = 0, confidence = 0;
  double alpha_each = 0;  //!< magnitude set: one-sided level of each velocity's bound (alpha / k)
  double alpha_side = 0;  //!< headline: each sequence's level (alpha / 2)
  std::size_t magnitude_min_seeds = 0;
  std::size_t tested = 0;  //!< magnitude: velocities with a variance
  std::vector<LevelPoint> points;  //!< sorted by U
  VarianceModel variance;
  double lo = -std::numeric_limits<double>::infinity();  //!< the headline set [lo, hi]; +-inf: open
  double hi = std::numeric_limits<double>::infinity();
  SetSide lo_side, hi_side;
  double mag_lo = -std::numeric_limits<double>::infinity();  //!< the magnitude set (log-symmetric seeds)
  double mag_hi = std::numeric_limits<double>::infinity();
  //! The antitonic median fit's crossing of L (when it crosses between two sampled velocities);
  //! reported whether or not it lies in the set (`outside_set`).
  std::optional<double> interpolated;
  bool outside_set = false;
  //! The raw per-velocity medians' first and last crossing of L (equal when they cross once).
  std::optional<double> crossing_first, crossing_last;
  std::size_t unresolved = 0, dense = 0;  //!< over all velocities
  //! The headline set were the unresolved realizations counted above L, or below it (equal to
  //! [lo, hi] when they cannot move it).
  double lo_if_above = 0, hi_if_above = 0, lo_if_below = 0, hi_if_below = 0;
  std::vector<std::string> notes;      //!< non-monotone classes, ambiguous and unclassified points
  std::vector<std::string> violations; //!< the non-monotone classes alone (also in notes)
  bool closed() const;                 //!< both sides of the headline set bounded
  bool magnitudeClosed() const;
  //! The unresolved realizations could move the headline set.
  bool unresolvedMatter() const;
};

//! The sampled velocities of (u, y), ascending, each with the count, mean and sample variance (`var`,
//! 0 for n < 2; `sd` its root) of z = log max(y, floor): the level crossing's first step, before
//! the variances are moderated and the velocities classified.
std::vector<LevelPoint> logPoints(const std::vector<double>& u, const std::vector<double>& y, double floor);

//! `y` the order parameters of the realizations at velocities `u`, each with its outcome (Failed
//! ones are skipped; a Dense one's y may be NaN).
LevelCrossing levelCrossing(const std::vector<double>& u, const std::vector<double>& y,
                            const std::vector<Outcome>& outcome, const LevelOptions& opt);
//! Every realization developed.
LevelCrossing levelCrossing(const std::vector<double>& u, const std::vector<double>& y, const LevelOptions& opt);

//! The exact one-sided sign-test p-value P(X >= k), X ~ Binomial(n, 1/2).
double signTestP(std::size_t k, std::size_t n);
//! The fewest runs at which a sign test can reject at level `alpha` (all on one side): 0.5^n <= alpha.
std::size_t signTestMinRuns(double alpha);

//! Antitonic (non-increasing) weighted least squares fit by pool-adjacent-violators.
std::vector<double> antitonic(const std::vector<double>& x, const std::vector<double>& w);

nlohmann::json toJson(const LevelCrossing& c);

//! The per-velocity table of a crossing, as report.md and threshold.md show it: U, counted (dense,
//! unresolved), above / below L, the sign tests' p-values, the median, the headline class with its
//! rule, and the magnitude set's class.
struct LevelPointTable {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
};
LevelPointTable levelPointTable(const LevelCrossing& c);

}  // namespace riser::analysis
