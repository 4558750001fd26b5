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
#include "analysis/Metrics.hpp"
#include "analysis/Settings.hpp"
#include "analysis/Stats.hpp"

namespace riser::analysis {

struct IndexEntry {
  std::string id, point_id, scene_hash, path, status, error;
  int seed_index = 0;
  long long seed = 0;
  nlohmann::json values;
};

struct IncludedRealization {
  IndexEntry entry;
  RealizationMetrics metrics;
  bool from_cache = false;
  double velocity = 0.0;  //!< values[velocity_key], NaN when the key is not in the values
  bool unstable = false;
  bool developed = true;          //!< passed the developed-state check (docs/ANALYSIS.md)
  std::string developed_reason;   //!< "" when developed; otherwise every failed test, with its numbers
};

//! The developed-state check of one realization: "" when developed, else the reasons ("; "-joined).
std::string developedReason(const RealizationMetrics& m, const DevelopedCheck& check);
//! The order parameter named by `unstable.metric` (isOrderParameter) of one realization.
double orderParameter(const RealizationMetrics& m, const std::string& metric);

struct ExcludedRealization {
  IndexEntry entry;
  std::string reason;
};

//! Mean, sd and intervals of one metric at one grid point.
struct MetricSummary {
  std::string name;
  Summary s;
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
};

//! Positions of the methods in GroupResult::uc.
inline constexpr std::size_t kUcLevel = ucIndex(UcMethod::Level), kUcLogistic = ucIndex(UcMethod::Logistic),
                             kUcOnset = ucIndex(UcMethod::Onset);

struct GroupResult {
  nlohmann::json fixed;               //!< values of the grid keys other than the velocity key
  std::vector<std::size_t> points;    //!< indices into StudyResult::points
  std::vector<CriticalVelocity> uc;   //!< level (U_L), logistic (U_50), onset (descriptive): kUcLevel, kUcLogistic, kUcOnset
  std::vector<std::string> notes;     //!< e.g. where the methods' intervals disagree
  //! The result of one method (analysis::ucOf on `uc`).
  const CriticalVelocity& ucOf(UcMethod m) const { return analysis::ucOf(uc, m); }
};

struct StudyCounts {
  std::size_t planned = 0, done = 0, failed = 0, missing = 0, running = 0, excluded = 0, included = 0,
              from_cache = 0, undeveloped = 0;
};

struct StudyResult {
  std::string name, program_version;
  AnalysisSettings settings;
  std::vector<std::string> grid_keys;
  bool velocity_in_grid = false;
  StudyCounts counts;
  std::vector<IncludedRealization> included;
  std::vector<ExcludedRealization> excluded;
  std::vector<IndexEntry> failed, not_done;  //!< failed runs; missing or still running
  std::vector<PointResult> points;
  std::vector<GroupResult> groups;
  std::vector<std::string> warnings;
  //! The critical velocity under alternative analysis choices (threshold, window, region, raw parameter).
  nlohmann::json sensitivity = nlohmann::json::array();
  //! U_L and U_50 of each group minus the first group's (ucDifferences).
  nlohmann::json differences = nlohmann::json::array();
  nlohmann::json toJson() const;
};

//! Parses index.json content; throws SceneError naming `origin` and the JSON path.
std::vector<IndexEntry> parseIndexRealizations(const nlohmann::json& index, const std::string& origin);

//! The whole study analysis; `studyDir` is results/<name>. Progress lines go to `log`.
//! `withSensitivity` false skips the alternative analyses (they re-read the files).
StudyResult analyzeStudy(const std::string& studyDir, const nlohmann::json& index, const AnalysisSettings& settings,
                         std::ostream& log, bool withSensitivity = true);

//! Names of the per-point metrics, in table order.
const std::vector<std::string>& pointMetricNames();
//! The value of a named per-point metric for one realization.
double metricValue(const RealizationMetrics& m, const std::string& name);

//! The three critical-velocity results (kUcLevel, kUcLogistic, kUcOnset) of one group's developed
//! realizations: velocities `u`, order parameters `y` under `rule`, `stratum` their grid point;
//! `gi` the group's index (it seeds what is random).
std::vector<CriticalVelocity> criticalVelocities(const std::vector<double>& u, const std::vector<double>& y,
                                                 const std::vector<int>& stratum, const AnalysisSettings& settings,
                                                 const UnstableRule& rule, std::size_t gi);

//! Each group's U_L and U_50 minus the first group's (docs/ANALYSIS.md, "Sensitivity and group
//! differences"): one entry per group and method with `difference`, `range` and `note`.
nlohmann::json ucDifferences(const std::vector<GroupResult>& groups);

}  // namespace riser::analysis
