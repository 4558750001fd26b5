#pragma once
//! The critical velocity's estimators, one enum for every layer and file that names them: the spec's
//! `design.estimator` (level or logistic), report.json, threshold.json and design.json. They estimate
//! one estimand, the velocity where P(y > L) = 1/2 (docs/ANALYSIS.md, "The estimand: U_L"): the
//! level crossing of the median (U_L, the headline), the logistic's 50 % point (U_50), and the
//! broken-stick onset (a description of the design, not an estimate).
#include <optional>
#include <string>
#include <string_view>

namespace riser::layout {

//! In the order the analysis returns the estimates (the headline first).
enum class Estimator { Level, Logistic, Onset };
//! "level", "logistic", "onset".
std::string toString(Estimator e);
//! The estimator of that name; nothing for any other name (callers name the valid ones).
std::optional<Estimator> estimatorFromName(std::string_view name);
//! An Estimator in a JSON document is its name: without this, nlohmann would write the enum's
//! number, and a design.json written from a struct would silently change.
template <class Json>
void to_json(Json& j, Estimator e) {
  j = toString(e);
}

}  // namespace riser::layout
