#pragma once
//! A study's results directory (docs/STUDY_LAYOUT.md) -> per-realization metrics -> per-point
//! statistics, pooled cluster histograms and the critical velocity per group of grid points.
//! Reads index.json and the realization files only; never runs the simulator or the ensemble.
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/InputSensitivity.hpp"
#include "analysis/DevelopedVerdict.hpp"
#include "analysis/MetricRegistry.hpp"
#include "analysis/Profiles.hpp"
#include "analysis/Metrics.hpp"
#include "analysis/AnalysisChoices.hpp"
#include "analysis/Settings.hpp"
#include "analysis/Stats.hpp"
#include "analysis/Tables.hpp"
#include "layout/StudyIndex.hpp"
#include "analysis/UlUnderInputs.hpp"

namespace riser::analysis {

struct IncludedRealization {
  layout::IndexRealization entry;
  RealizationMetrics metrics;
  bool from_cache = false;
  double velocity = 0.0;  //!< values[velocity_key], NaN when the key is not in the values
  bool unstable = false;
  DevelopedVerdict developed;  //!< the developed-state check (docs/ANALYSIS.md): true when it passed
  //! What the run is for the threshold (docs/ANALYSIS.md, "Outcomes"): developed; dense when still
  //! choking or accumulating at its end; unresolved otherwise.
  Outcome outcome = Outcome::Developed;
  double t_end = 0.0;  //!< [s] the simulated end of the run (its last snapshot)
};

//! The outcome of a run with verdict `v`: developed, dense (choking or accumulating at the end of the
//! run: the dense branch), else unresolved.
Outcome outcomeOf(const DevelopedVerdict& v);

struct ExcludedRealization {
  layout::IndexRealization entry;
  std::string reason;
};

//! Mean, sd and intervals of one metric at one grid point.
struct MetricSummary {
  std::string name;
  Summary s;
};

//! One box size of a point's filter spectrum (docs/ANALYSIS.md, "Filter"): over its developed
//! realizations, the relative excess RMS and the dispersion index on boxes of `cells` x `cells`
//! solver cells (mean and Student-t interval; no bootstrap).
struct SpectrumSummary {
  int cells = 1;
  double width = 0, height = 0;  // [m] the box
  Summary excess_relative, dispersion_index;
};

struct PointResult {
  std::string point_id, scene_hash;
  nlohmann::json values;
  double velocity = 0.0;
  std::size_t planned = 0;            //!< realizations of this point in the index
  std::vector<std::size_t> members;   //!< developed realizations: indices into StudyResult::included
  std::vector<std::size_t> undeveloped;  //!< included but not developed: listed, never averaged
  std::vector<MetricSummary> metrics;
  double unstable_fraction = 0.0;
  //! Pooled histograms: per bin the mean over realizations of clusters per snapshot, and its
  //! standard error over realizations.
  std::vector<double> size_mean, size_se, position_mean, position_se;
  std::vector<long long> size_total, position_total;
  std::optional<std::size_t> representative;  //!< lowest seed_index among members
  std::optional<PointProfiles> profiles;       //!< riser profiles of the developed members (main analysis)
  std::vector<SpectrumSummary> filter_spectrum;  //!< by box size, the sizes every member has
};

//! Positions of the methods in GroupResult::uc.
inline constexpr std::size_t kUcLevel = ucIndex(Estimator::Level), kUcLogistic = ucIndex(Estimator::Logistic),
                             kUcOnset = ucIndex(Estimator::Onset);

struct GroupResult {
  nlohmann::json fixed;               //!< values of the grid keys other than the velocity key
  std::vector<std::size_t> points;    //!< indices into StudyResult::points
  std::vector<CriticalVelocity> uc;   //!< level (U_L), logistic (U_50), onset (descriptive): kUcLevel, kUcLogistic, kUcOnset
  std::vector<std::string> notes;     //!< e.g. where the methods' intervals disagree
  //! The result of one method (analysis::ucOf on `uc`).
  const CriticalVelocity& ucOf(Estimator m) const { return analysis::ucOf(uc, m); }
};

struct StudyCounts {
  std::size_t planned = 0, done = 0, failed = 0, missing = 0, running = 0, excluded = 0, included = 0,
              from_cache = 0, undeveloped = 0;
  //! Runs continued past run.t_end (docs/ENSEMBLE.md, "Continuation") and the simulated seconds
  //! their continuations added.
  std::size_t continued = 0;
  double continued_seconds = 0;
};

struct StudyResult {
  std::string name, program_version;
  AnalysisSettings settings;
  std::vector<std::string> grid_keys;
  bool velocity_in_grid = false;
  StudyCounts counts;
  std::vector<IncludedRealization> included;
  std::vector<ExcludedRealization> excluded;
  std::vector<layout::IndexRealization> failed, not_done;  //!< failed runs; missing or still running
  std::vector<PointResult> points;
  std::vector<GroupResult> groups;
  std::vector<std::string> warnings;
  //! The critical velocity under alternative analysis choices (threshold, window, region, raw parameter).
  std::vector<ChoiceVariant> choice_variants;  // report.json: `sensitivity`
  //! U_L and U_50 of each group minus the first group's (ucDifferences).
  std::vector<UcDifference> differences;
  //! Sobol' indices of the uncertain inputs, per group of the other grid keys and output (a
  //! Saltelli study only; empty otherwise: report.json then has no such key).
  std::vector<InputSensitivity> input_sensitivity;
  //! U_L under the uncertain inputs (a nested design: input samples crossed with a velocity grid),
  //! per group of the other grid keys; empty otherwise (report.json then has no such key).
  std::vector<UlUnderInputs> ul_under_inputs;
  nlohmann::json toJson() const;
};

//! The walks of one included realization and of one grid point, which report.json (toJson) and the
//! CSV tables (Tables.hpp) both follow: one spelling of every field.
TableRow includedRow(const IncludedRealization& i, const AnalysisSettings& settings);
TableRow pointRow(const PointResult& p, const std::vector<IncludedRealization>& included);

//! The whole study analysis; `studyDir` is results/<name>, `index` its parsed index.json. Progress
//! lines go to `log`. `withVariants` false skips the alternative analyses (they re-read the files).
StudyResult analyzeStudy(const std::string& studyDir, const layout::StudyIndex& index, const AnalysisSettings& settings,
                         std::ostream& log, bool withVariants = true);

//! The three critical-velocity results (kUcLevel, kUcLogistic, kUcOnset) of one group's developed
//! realizations: velocities `u`, order parameters `y` under `rule`, `stratum` their grid point;
//! `gi` the group's index (it seeds what is random).
std::vector<CriticalVelocity> criticalVelocities(const std::vector<double>& u, const std::vector<double>& y,
                                                 const std::vector<int>& stratum, const AnalysisSettings& settings,
                                                 const UnstableRule& rule, std::size_t gi,
                                                 const std::vector<Outcome>& outcome = {});

//! The three critical-velocity results of group `g` (index `gi`) of `r` from its developed
//! realizations, their order parameters read under `rule`.
std::vector<CriticalVelocity> groupCriticalVelocities(const StudyResult& r, const GroupResult& g,
                                                      const AnalysisSettings& settings, const UnstableRule& rule,
                                                      std::size_t gi);

//! Each group's U_L and U_50 minus the first group's (docs/ANALYSIS.md, "Sensitivity and group
//! differences"): one entry per group and method.
std::vector<UcDifference> ucDifferences(const std::vector<GroupResult>& groups);

//! The alternative analyses of `r` (Sensitivity.cpp): other thresholds and the raw parameter refit
//! the groups; a later window or the upper region re-read the files under their own cache tag.
std::vector<ChoiceVariant> choiceVariants(const StudyResult& r, const std::string& studyDir,
                                                    const layout::StudyIndex& index, const AnalysisSettings& base,
                                                    std::ostream& log);

}  // namespace riser::analysis
