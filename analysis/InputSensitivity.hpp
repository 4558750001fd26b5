#pragma once
//! Sobol' indices of a study whose points are the runs of a Saltelli design over uncertain inputs
//! (docs/ENSEMBLE.md, "Uncertain inputs"; docs/SENSITIVITY.md): per group of the other grid keys
//! (e.g. each velocity) and per output, the first-order and total index of every input and the
//! seed's share of the variance, from the developed realizations. A row of the design with a run
//! that has fewer developed realizations than seeds is dropped whole.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Regression.hpp"
#include "analysis/SobolIndices.hpp"
#include "analysis/Settings.hpp"
#include "layout/StudyIndex.hpp"

namespace riser::analysis {

struct StudyResult;

//! Which factor dominates an output's variance: the input with the largest total index, or the seed
//! when its share is larger, and whether the intervals resolve it (its interval's lower end above
//! every other factor's upper end: the total indices for inputs, the share for the seed).
struct DominantFactor {
  std::string factor;  //!< an input key, or "seed"
  bool resolved = false;
  std::string reading;  //!< one sentence for the report
};
DominantFactor dominantFactor(const SobolResult& r, const std::vector<std::string>& inputs);
//! The reading of linear effects: the input with the largest |change per sd|, resolved when the
//! lower end of its |effect| interval lies above every other input's upper end.
std::string linearDominant(const LinearEffects& e, const std::vector<std::string>& inputs);

struct InputSensitivity {
  nlohmann::json fixed;             //!< the grid values that are not uncertain inputs
  std::string output;               //!< a per-point metric name, or "unstable" (the indicator y > L)
  std::vector<std::string> inputs;  //!< in the design's order
  std::size_t rows_planned = 0, rows_used = 0;
  std::optional<SobolResult> indices;  //!< none: `why_not`
  std::optional<DominantFactor> dominant;  //!< with the indices
  //! The linear effects of the inputs on the mean over the seeds, over every run of the design with
  //! all its seeds developed (N (d + 2) samples, not only the rows' differences), intervals at
  //! 1 - alpha / d each: the standardized regression coefficients beside the indices, much tighter
  //! at small N when the response is near linear (R^2 says how near).
  std::optional<LinearEffects> linear;
  std::string linear_dominant;  //!< which input's |effect| dominates, and whether resolved
  std::optional<OutputDistribution> distribution;
  std::string why_not;
  nlohmann::json toJson() const;
};

//! The outputs the indices are computed for: `analysis.sensitivity_outputs` when set, else the
//! order parameter, the dispersion index, the cluster metrics and the unstable indicator.
std::vector<std::string> sensitivityOutputs(const AnalysisSettings& settings);

//! Empty when the index has no Saltelli points.
std::vector<InputSensitivity> inputSensitivity(const layout::StudyIndex& index, const StudyResult& r,
                                               const SobolSettings& settings);

}  // namespace riser::analysis
