#pragma once
//! What `riser analyze` (app/analyze.cpp) and `riser threshold` share: the settings a study is
//! analysed with, the headline lines, a JSON file read with a clear error.
//! Exit status of the commands: 0 ok, 1 runtime fault, 2 bad input (the message names the file or
//! JSON path).

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/Settings.hpp"
#include "analysis/Study.hpp"

namespace riser::analysis {

//! The settings a study is analysed with: the developed region from the index (what the ensemble
//! resolved; `spec_developed` when the index has none), the `analysis` block from the spec when it
//! has one (it changes no realization, so an edited block takes effect at once), else the index's.
AnalysisSettings studySettings(const layout::StudyIndex& index, const std::string& index_origin,
                               const nlohmann::json& spec, const std::string& spec_origin);

//! A JSON document from a regular file; riser::SceneError naming the file when it is not JSON.
nlohmann::json readJsonFile(const std::filesystem::path& p, const std::string& what);

//! One headline line per method: "U_L (all points): between 5 and 5.5 m/s (5.26 interpolated)",
//! "U_50 (all points): 5.3 m/s, interval [5.1, 5.5]", "onset (all points): breakpoint ... (descriptive)".
std::string ucLine(const GroupResult& g, const CriticalVelocity& c);

//! `riser threshold SPEC.json TABLE.csv [--out DIR]`: the critical-velocity estimands recomputed
//! from a realizations.csv under the spec's analysis settings (ThresholdTable.hpp); writes
//! DIR/threshold.{md,json} (DIR: the table's folder) and prints the headline lines.
int thresholdCommand(const std::string& specPath, const std::string& tablePath, const std::string& outDir);

}  // namespace riser::analysis
