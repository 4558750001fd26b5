// What the three estimators share: the result's JSON, its brief and range, and the design note of
// their validity lines. The estimators: UcLevel.cpp (U_L), UcLogistic.cpp (U_50), UcOnset.cpp.
#include "analysis/CriticalVelocity.hpp"

#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "analysis/UcDetail.hpp"

namespace riser::analysis {

using nlohmann::json;
using uc_detail::finiteOrNull;
using uc_detail::fmt;
using uc_detail::kInf;

namespace {

json optNum(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }

std::vector<std::vector<std::size_t>> strataMembers(const std::vector<int>& stratum) {
  std::map<int, std::vector<std::size_t>> m;
  for (std::size_t i = 0; i < stratum.size(); ++i) m[stratum[i]].push_back(i);
  std::vector<std::vector<std::size_t>> out;
  for (auto& [k, v] : m) out.push_back(v);
  return out;
}

}  // namespace

std::string toString(RangeKind k) {
  switch (k) {
    case RangeKind::Set: return "set";
    case RangeKind::Interval: return "ci";
    case RangeKind::Bracket: return "bracket";
    case RangeKind::None: return "none";
  }
  return "none";
}

std::optional<RangeKind> rangeKindFromString(const std::string& name) {
  for (RangeKind k : {RangeKind::Set, RangeKind::Interval, RangeKind::Bracket, RangeKind::None})
    if (toString(k) == name) return k;
  return std::nullopt;
}

RangeKind CriticalVelocity::rangeKind() const {
  if (method == Estimator::Level && supported) return RangeKind::Set;
  if (bracket_lo) return RangeKind::Bracket;
  return supported ? RangeKind::Interval : RangeKind::None;
}

const CriticalVelocity& ucOf(const std::vector<CriticalVelocity>& uc, Estimator m) {
  const std::size_t i = ucIndex(m);
  if (i >= uc.size() || uc[i].method != m)
    throw std::out_of_range("no " + toString(m) + " result at position " + std::to_string(i));
  return uc[i];
}

json CriticalVelocity::toJson() const {
  json j = {{"method", toString(method)},
            {"supported", supported},
            {"decision", decision},
            {"estimate", optNum(estimate)},
            {"ci", (ci_lo || ci_hi || (supported && !bracket_lo)) ? json::array({optNum(ci_lo), optNum(ci_hi)})
                                                                : json(nullptr)},
            {"ci_method", ci_method},
            {"bracket", bracket_lo ? json::array({optNum(bracket_lo), optNum(bracket_hi)}) : json(nullptr)},
            {"breakpoint", optNum(breakpoint)},
            {"validity", validity},
            {"fit", fit}};
  return j;
}

json CriticalVelocity::brief() const {
  json j = {{"method", toString(method)}, {"supported", supported}, {"estimate", optNum(estimate)}, {"breakpoint", optNum(breakpoint)}};
  auto rg = range();
  j["range"] = rg ? json::array({finiteOrNull(rg->lo), finiteOrNull(rg->hi)}) : json(nullptr);
  j["range_kind"] = toString(rangeKind());
  return j;
}

std::optional<Interval> CriticalVelocity::range() const {
  if (!supported) return std::nullopt;
  if (bracket_lo && bracket_hi) return Interval{*bracket_lo, *bracket_hi};
  return Interval{ci_lo ? *ci_lo : -kInf, ci_hi ? *ci_hi : kInf};
}

std::string uc_detail::designNote(const std::vector<int>& stratum, const char* method, double validated) {
  auto strata = strataMembers(stratum);
  std::vector<double> sizes;
  for (const auto& s : strata) sizes.push_back(static_cast<double>(s.size()));
  if (sizes.empty()) return "";
  std::sort(sizes.begin(), sizes.end());
  const double median = gsl_stats_median_from_sorted_data(sizes.data(), 1, sizes.size());
  const std::string counts = "a median of " + fmt("%g", median) + " seeds per velocity (fewest " + fmt("%g", sizes.front()) +
                             ")";
  if (median < validated)
    return std::string(method) + ": " + counts +
           "; the range's coverage was validated from " + fmt("%g", validated) + " seeds per velocity up (docs/results/calibration.md): read "
           "it as indicative";
  return std::string(method) + ": " + counts + "; coverage measured for such designs in docs/results/calibration.md";
}

}  // namespace riser::analysis
