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

#include "analysis/SobolIndices.hpp"
#include "analysis/Settings.hpp"
#include "analysis/StudyIndex.hpp"

namespace riser::analysis {

struct StudyResult;

struct InputSensitivity {
  nlohmann::json fixed;             //!< the grid values that are not uncertain inputs
  std::string output;               //!< a per-point metric name, or "unstable" (the indicator y > L)
  std::vector<std::string> inputs;  //!< in the design's order
  std::size_t rows_planned = 0, rows_used = 0;
  std::optional<SobolResult> indices;  //!< none: `why_not`
  std::optional<OutputDistribution> distribution;
  std::string why_not;
  nlohmann::json toJson() const;
};

//! The outputs the indices are computed for: the order parameter, the dispersion index, the
//! unstable indicator and the cluster metrics.
std::vector<std::string> sensitivityOutputs(const AnalysisSettings& settings);

//! Empty when the index has no Saltelli points.
std::vector<InputSensitivity> inputSensitivity(const StudyIndex& index, const StudyResult& r,
                                               const SobolSettings& settings);

}  // namespace riser::analysis
