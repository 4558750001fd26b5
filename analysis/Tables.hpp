#pragma once
//! The study's results as CSV tables beside report.json, for pandas, R or a spreadsheet:
//! realizations.csv (one row per included realization) and points.csv (one row per grid point).
//! Derived generically from the report.json document, so a metric added to the report appears as a
//! column without a change here. Columns, naming and units: docs/TABLES.md.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace riser::analysis {

//! A table: header and rows of cells, every cell already in its CSV text form before quoting
//! ("" for a missing value or JSON null).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

//! The rows of report["realizations"]: id, point_id, seed_index, seed; the grid values (columns
//! named by the grid key); velocity, order_parameter, unstable, developed, developed_reason, then
//! every other scalar field of the entry (alphabetical); then every number and boolean of
//! "metrics", flattened with dotted names (arrays by index: clusters.size_hist.0, ...). Throws
//! riser::SceneError naming the JSON path when the document does not have the report's shape.
Table realizationsTable(const nlohmann::json& report);
//! The rows of report["points"]: point_id; the grid values; velocity, n, planned,
//! unstable_fraction, then every other scalar field (alphabetical); then for each metric of
//! "metrics" (in the report's order) NAME.n, NAME.mean, NAME.sd, NAME.se, NAME.t_ci.lo,
//! NAME.t_ci.hi, NAME.bootstrap_ci.lo, NAME.bootstrap_ci.hi (and any further field of the summary).
Table pointsTable(const nlohmann::json& report);

//! report["input_sensitivity"] as rows: the group's values, output, factor (an input, or "seed" for
//! the seed's share, whose total columns are empty), rows used / planned, first and total with their
//! interval ends, why_not. No rows (and no header) when the report has no such key.
Table sensitivityTable(const nlohmann::json& report);
//! report["ul_under_inputs"] as rows, one per input sample: the group's values, run, each input,
//! velocities, realizations, the sample's set (set.lo, set.hi; empty: open) and interpolated U_L.
Table ulSamplesTable(const nlohmann::json& report);

//! One CSV record (RFC 4180): fields joined by commas, a field quoted when it holds a comma, a
//! double quote, CR or LF (or starts or ends with a space), quotes doubled; ends with "\n".
std::string csvRecord(const std::vector<std::string>& fields);

//! Writes dir/realizations.csv and dir/points.csv, and input_sensitivity.csv and ul_samples.csv when the
//! report has those keys (each as .tmp, then renamed). Throws
//! riser::IoError naming the file when it cannot be written, riser::SceneError (as above) when the
//! report is malformed; in both cases no table is left half-written.
void writeTables(const nlohmann::json& report, const std::filesystem::path& dir);

}  // namespace riser::analysis
