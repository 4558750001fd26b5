#pragma once
//! The critical velocity as a level crossing (docs/ANALYSIS.md, "Critical velocity"):
//!
//!   U_L = the velocity at which the median over seeds of the order parameter y crosses the declared
//!         level L (`unstable.threshold`), the median taken as a non-increasing function of U.
//!
//! A property of the physics and the run protocol: it needs no kink, exists for any monotone curve,
//! and the design changes only its precision. Estimator:
//!  - per velocity the mean of z = log y (the median of y for log-symmetric scatter) and a
//!    moderated variance: the velocity's own sample variance combined with a variance model pooled
//!    across velocities (log variance linear in U, fitted to the bias-corrected log sample
//!    variances; its prior degrees of freedom estimated as in Smyth 2004, capped by the degrees of
//!    freedom the trend rests on), so a 2-seed point does not rest on one degree of freedom;
//!  - one-sided bounds per velocity at level alpha / k (Bonferroni over the k tested velocities:
//!    each velocity can err only on its own side of U_L, so the set misses with probability at most
//!    alpha): a velocity is Above L, Below L, or Ambiguous;
//!  - the confidence set [A, B] by test inversion: A the highest velocity significantly above L, B
//!    the lowest velocity above A significantly below it. It is a union of whole grid gaps: only
//!    velocities sampled inside a gap narrow it;
//!  - an antitonic (pool-adjacent-violators) fit of the means, interpolated linearly at log L inside
//!    the set: a point estimate labelled "interpolated".
//! References: Tang, Banerjee and Michailidis 2011 (Ann. Statist. 39:1, inverse isotonic regression
//! at a point), Smyth 2004 (moderated variances).
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riser::analysis {


enum class LevelClass { Above, Below, Ambiguous };
const char* levelClassName(LevelClass c);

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
  LevelClass cls = LevelClass::Ambiguous;
  bool tested = false;  //!< false: no variance information at all (every point has one seed)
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
  //! A variance model fitted elsewhere, used instead of the one fitted from these velocities: e.g.
  //! pooled over the input samples of a nested design, each of which has too few velocities and
  //! seeds for its own (UlUnderInputs.hpp).
  std::optional<VarianceModel> variance;
};


struct LevelCrossing {
  double level = 0, log_level = 0, confidence = 0;
  double alpha_each = 0;  //!< one-sided level of each velocity's bound
  std::size_t tested = 0;
  std::vector<LevelPoint> points;  //!< sorted by U
  VarianceModel variance;
  double lo = -std::numeric_limits<double>::infinity();  //!< the set [lo, hi]; +-inf: open
  double hi = std::numeric_limits<double>::infinity();
  std::optional<double> interpolated;  //!< the antitonic fit's crossing, when the set is closed
  std::vector<std::string> notes;      //!< non-monotone classes, ambiguous and unclassified points
  std::vector<std::string> violations; //!< the non-monotone classes alone (also in notes)
  bool closed() const;                 //!< both sides bounded
};

//! The sampled velocities of (u, y), ascending, each with the count, mean and sample variance (`var`,
//! 0 for n < 2; `sd` its root) of z = log max(y, floor): the level crossing's first step, before
//! the variances are moderated and the velocities classified.
std::vector<LevelPoint> logPoints(const std::vector<double>& u, const std::vector<double>& y, double floor);

//! `y` the order parameters of the developed realizations at velocities `u`.
LevelCrossing levelCrossing(const std::vector<double>& u, const std::vector<double>& y, const LevelOptions& opt);

//! Antitonic (non-increasing) weighted least squares fit by pool-adjacent-violators.
std::vector<double> antitonic(const std::vector<double>& x, const std::vector<double>& w);

nlohmann::json toJson(const LevelCrossing& c);

}  // namespace riser::analysis
