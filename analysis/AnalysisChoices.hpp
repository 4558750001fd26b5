#pragma once
//! Two products of a study analysis beside the groups' critical velocities (docs/ANALYSIS.md,
//! "Sensitivity and group differences"): each group's U_L and U_50 minus the first group's, and the
//! critical velocity under alternative analysis choices (the "choice variants"; not the Sobol'
//! sensitivity of InputSensitivity.hpp). Plain records; `toJson` gives report.json's (and
//! threshold.json's) `differences` and `sensitivity`.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/Stats.hpp"

namespace riser::analysis {

//! One group's U_L or U_50 minus the reference group's.
struct UcDifference {
  nlohmann::json group, reference;  //!< the two groups' fixed grid values
  Estimator method = Estimator::Level;
  std::optional<double> difference;  //!< none when either estimate is missing
  bool interpolated = false;         //!< the level's difference of its interpolated points (difference_kind)
  std::optional<Interval> range;     //!< none when not both are supported; non-finite sides are open
  std::string note;                  //!< how the range was formed
  nlohmann::json toJson() const;
};
nlohmann::json toJson(const std::vector<UcDifference>& differences);

//! One group's results under a variant.
struct ChoiceGroup {
  nlohmann::json fixed;
  std::vector<CriticalVelocity> uc;  //!< as GroupResult::uc; report.json keeps their briefs
  std::size_t developed_realizations = 0;
};

//! The critical velocity under one alternative analysis choice (threshold, window, region, raw parameter).
struct ChoiceVariant {
  std::string name, description;
  std::optional<std::string> error;      //!< the variant's analysis failed; then no groups
  std::vector<ChoiceGroup> groups;  //!< in the order of StudyResult::groups
  nlohmann::json toJson() const;
};
nlohmann::json toJson(const std::vector<ChoiceVariant>& variants);

}  // namespace riser::analysis
