#pragma once
//! The critical velocity recomputed from a study's realizations.csv (the table Tables.hpp writes
//! beside report.json; its columns: docs/TABLES.md). The table holds every developed realization's
//! velocity and order parameter, so the estimands can be recomputed from a committed report's
//! table without its HDF5 files: `riser threshold SPEC TABLE` writes threshold.md and
//! threshold.json beside it (docs/ANALYSIS.md, "Critical velocity from a table").
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/CriticalVelocity.hpp"
#include "analysis/Settings.hpp"

namespace riser::analysis {

//! One row of realizations.csv as the estimators need it.
struct TableRealization {
  nlohmann::json fixed;  //!< the grid values other than the velocity key (column -> number or string)
  std::string point_id;
  double u = 0, y = 0;
  bool developed = false;
  //! The `outcome` column; a table without it (written before outcomes existed) reads as then: a
  //! developed row counts, any other is left out (Failed).
  Outcome outcome = Outcome::Failed;
  double t_end = 0;  //!< the `t_end` column (0 when absent)
};

//! Reads realizations.csv (RFC 4180). The grid values are the columns between `seed` and
//! `velocity`. Throws riser::SceneError naming the file and line when the table does not have that
//! shape.
std::vector<TableRealization> readRealizationsTable(const std::filesystem::path& csv, const std::string& velocity_key);

struct TableGroup {
  nlohmann::json fixed;
  std::size_t developed = 0, undeveloped = 0;
  std::size_t dense = 0, unresolved = 0;  //!< of the undeveloped
  std::vector<CriticalVelocity> uc;  //!< kUcLevel, kUcLogistic, kUcOnset (Study.hpp)
};

//! The groups (by the grid values other than the velocity, in first-seen order) and their estimands
//! from the developed rows.
std::vector<TableGroup> thresholdsFromTable(const std::vector<TableRealization>& rows, const AnalysisSettings& s);

//! threshold.json and threshold.md in `dir` (each written whole, then renamed). `source` names the
//! table in the text.
void writeThresholdReport(const std::vector<TableGroup>& groups, const AnalysisSettings& s, const std::string& source,
                          const std::filesystem::path& dir);

}  // namespace riser::analysis
