#pragma once
//! `riser analyze SPEC.json [--results DIR]`: reads the spec for its `name` (and `analysis` /
//! `developed` when index.json lacks them), then DIR/<name>/index.json and the realization files,
//! and writes DIR/<name>/report/{report.md, report.html, report.json, *.png}.
//! Exit status: 0 ok, 1 runtime fault, 2 bad input (the message names the file or JSON path).

#include <string>

#include <nlohmann/json.hpp>

#include "analysis/Settings.hpp"

namespace riser::analysis {

//! The settings a study is analysed with: the developed region from the index (what the ensemble
//! resolved; `spec_developed` when the index has none), the `analysis` block from the spec when it
//! has one (it changes no realization, so an edited block takes effect at once), else the index's.
AnalysisSettings studySettings(const nlohmann::json& index, const std::string& index_origin,
                               const nlohmann::json& spec, const std::string& spec_origin);

//! `riser analyze` (its command line: app/analyze.cpp). Messages and progress go to stderr (no
//! progress when quiet), the headline and the report path to stdout.
int analyzeCommand(const std::string& specPath, const std::string& resultsDir, bool quiet);

//! `riser threshold SPEC.json TABLE.csv [--out DIR]`: the critical-velocity estimands recomputed
//! from a realizations.csv under the spec's analysis settings (ThresholdTable.hpp); writes
//! DIR/threshold.{md,json} (DIR: the table's folder) and prints the headline lines.
int thresholdCommand(const std::string& specPath, const std::string& tablePath, const std::string& outDir);

}  // namespace riser::analysis
