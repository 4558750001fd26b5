#pragma once
//! The study's results as CSV tables beside report.json, for pandas, R or a spreadsheet:
//! realizations.csv (one row per included realization) and points.csv (one row per grid point),
//! from the same walk of each result that report.json is written from, so a metric added to the
//! report appears as a column without a change here; and the uncertain inputs' tables from their
//! typed results. Columns, naming and units: docs/TABLES.md.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace riser::analysis {

struct StudyResult;
struct InputSensitivity;
struct UlUnderInputs;

//! A table: header and rows of cells, every cell already in its CSV text form before quoting
//! ("" for a missing value or JSON null).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

//! Where a field of a row goes in its table: the identity columns first (in the row's order), then
//! the grid values, the leading fields (in the row's order), the other scalar fields
//! (alphabetically), the flattened metrics. A field that is not a scalar (an array, an object) is in
//! report.json only.
enum class Column { Identity, Leading, Other };

//! One row of a result, walked once (Study.hpp: includedRow, pointRow): report.json writes it with
//! toJson, the CSV table from its fields, so the two cannot name a value differently.
struct TableRow {
  struct Field {
    std::string name;
    nlohmann::json value;
    Column column = Column::Other;
  };
  std::vector<Field> fields;
  nlohmann::json values = nlohmann::json::object();   //!< grid key -> value
  //! Metric leaves in column order: (dotted path, value); numbers and booleans only.
  std::vector<std::pair<std::string, nlohmann::json>> metrics;
  nlohmann::json metrics_json = nlohmann::json::object();  //!< the same metrics as report.json nests them
  void add(std::string name, nlohmann::json value, Column column = Column::Other) {
    fields.push_back({std::move(name), std::move(value), column});
  }
  //! The fields, "values" and "metrics" as one object (report.json's entry).
  nlohmann::json toJson() const;
};

//! A table of rows: the identity columns, the grid values (`grid_keys` first, then any other value
//! key in first-appearance order), the leading fields, the other scalar fields, the metrics. Column
//! names: fields as named; a grid value by its key, or "values.KEY" when a field has that name; a
//! metric by its dotted path, or "metrics.PATH" when an earlier column has that name.
Table rowsTable(const std::vector<TableRow>& rows, const std::vector<std::string>& grid_keys);

//! Leaves of a nested metrics object as (dotted path, value), in document order. Objects add
//! ".key", arrays ".index"; an entry whose key ends in "_ci" (an interval [lo, hi] or null) always
//! gives the two leaves KEY.lo and KEY.hi; string leaves are left out.
void flattenMetrics(const nlohmann::json& v, const std::string& path,
                    std::vector<std::pair<std::string, nlohmann::json>>& out);

//! realizations.csv: one row per included realization (Study.hpp includedRow). Columns:
//! docs/TABLES.md.
Table realizationsTable(const StudyResult& r);
//! points.csv: one row per grid point (Study.hpp pointRow).
Table pointsTable(const StudyResult& r);

//! profiles.csv (analysis/Profiles.hpp), long form: one row per point, profile and coordinate:
//! point_id, the grid values, velocity, profile (axial_solid_fraction, axial_pressure_gradient,
//! lateral_solid_fraction, lateral_particle_velocity_z, lateral_solids_flux, slip_velocity,
//! region_pressure_gradient, region_suspended_weight), z_lo and z_hi of a lateral band, coordinate
//! (z [m] axial, y/W lateral, empty for the region's numbers), n, mean, t_ci.lo, t_ci.hi.
Table profilesTable(const StudyResult& r);

//! input_sensitivity.csv: per entry of the study's input sensitivity, one row per input (sorted by
//! key) and one for the seed's share (factor "seed", its total columns empty): the group's values,
//! output, factor, rows used / planned, first and total with their interval ends, why_not. An
//! entry without indices gives one row with an empty factor.
Table sensitivityTable(const std::vector<InputSensitivity>& all);
//! ul_samples.csv: one row per input sample of U_L under the inputs: the group's values, run, each
//! input, velocities, realizations, the sample's set (set.lo, set.hi; empty: open) and its
//! interpolated U_L.
Table ulSamplesTable(const std::vector<UlUnderInputs>& all);

//! One CSV record (RFC 4180): fields joined by commas, a field quoted when it holds a comma, a
//! double quote, CR or LF (or starts or ends with a space), quotes doubled; ends with "\n".
std::string csvRecord(const std::vector<std::string>& fields);

//! Writes dir/realizations.csv and dir/points.csv, and profiles.csv, input_sensitivity.csv and
//! ul_samples.csv when the study has those results (each as .tmp, then renamed; a stale one of an earlier report removed).
//! Throws riser::IoError naming the file when it cannot be written; no table is then left
//! half-written.
void writeTables(const StudyResult& r, const std::filesystem::path& dir);

}  // namespace riser::analysis
