#include "layout/Estimator.hpp"

#include <array>

namespace riser::layout {

namespace {
// The one table of the names: every reader and writer goes through it.
constexpr std::array<std::pair<Estimator, const char*>, 3> kNames = {
    {{Estimator::Level, "level"}, {Estimator::Logistic, "logistic"}, {Estimator::Onset, "onset"}}};
}  // namespace

std::string toString(Estimator e) {
  for (const auto& [v, n] : kNames)
    if (v == e) return n;
  return "unknown";
}

std::optional<Estimator> estimatorFromName(std::string_view name) {
  for (const auto& [v, n] : kNames)
    if (name == n) return v;
  return std::nullopt;
}

}  // namespace riser::layout
