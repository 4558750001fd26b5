#pragma once
//! How the report spells numbers, intervals and grid points: shared by its sections and its plots.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/MetricRegistry.hpp"
#include "analysis/Stats.hpp"

namespace riser::analysis {

//! `sig` significant digits; "n/a" when not finite.
std::string num(double v, int sig = 4);
//! A p-value as the report prints it: "< 0.001" below that, else num(p).
std::string pValueText(double p);
//! "[lo, hi]" with `sig` digits, an open side (not finite) named "below range" / "above range": the
//! one spelling of a U_L set, an interval or an effect's bounds in every report and message.
std::string rangeText(double lo, double hi, int sig = 4);
//! "[lo, hi]", or "n/a".
std::string ci(const std::optional<Interval>& i);
//! "mean [lo, hi]" of a summary (its Student-t interval), "-" without values; the mean to `sig` digits.
std::string meanCi(const Summary& s, int sig = 4);
//! A critical velocity's interval, set or bracket with its open sides named.
std::string ciUc(const CriticalVelocity& c);
//! "U=5, e_p=0.9" from grid values; "(single point)" when there are none.
std::string valuesLabel(const nlohmann::json& v);
//! valuesLabel, "all points" for the group of a study without other grid keys.
std::string groupLabel(const nlohmann::json& v);
//! A scene key as an axis label with its symbol and unit ("solids mass flux Q_p [kg/(m^2 s)]"); the
//! key itself for a key the table does not know.
std::string keyLabel(const std::string& key);
//! Writes `text` through a temporary file and a rename, so no half-written report file is left.
void writeText(const std::filesystem::path& p, const std::string& text);

}  // namespace riser::analysis
