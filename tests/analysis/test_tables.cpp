// realizations.csv and points.csv (analysis/Tables.*): a study result built by hand, written as
// tables, parsed back with an independent RFC 4180 reader, and every cell compared with the value
// report.json holds for it (StudyResult::toJson): the two follow one walk of each result.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/Study.hpp"
#include "analysis/Tables.hpp"
#include "core/util/Errors.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Rows = std::vector<std::vector<std::string>>;

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() / ("riser-tables-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An RFC 4180 reader written for the test: quoted fields with doubled quotes and embedded
// commas / line breaks; records end in LF (or CRLF). Fails the test on malformed input.
Rows parseCsv(const std::string& text) {
  Rows rows;
  std::vector<std::string> rec;
  std::string field;
  bool quoted = false, inQuotes = false, fieldStarted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (inQuotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          inQuotes = false;
        }
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      EXPECT_FALSE(fieldStarted) << "quote inside an unquoted field at byte " << i;
      inQuotes = quoted = fieldStarted = true;
    } else if (c == ',') {
      rec.push_back(field);
      field.clear();
      quoted = fieldStarted = false;
    } else if (c == '\n' || (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
      if (c == '\r') ++i;
      rec.push_back(field);
      rows.push_back(rec);
      rec.clear();
      field.clear();
      quoted = fieldStarted = false;
    } else {
      EXPECT_FALSE(quoted) << "text after a closing quote at byte " << i;
      field += c;
      fieldStarted = true;
    }
  }
  EXPECT_FALSE(inQuotes) << "unterminated quoted field";
  EXPECT_TRUE(rec.empty() && field.empty()) << "the last record does not end with a line break";
  return rows;
}

// The cell a JSON value must read back as: numbers compared as numbers (the text reads back to
// the same double), booleans true/false, null empty, strings verbatim, arrays as JSON.
void expectCell(const std::string& cell, const json& v, const std::string& what) {
  if (v.is_null()) {
    EXPECT_EQ(cell, "") << what;
  } else if (v.is_boolean()) {
    EXPECT_EQ(cell, v.get<bool>() ? "true" : "false") << what;
  } else if (v.is_number_unsigned()) {
    EXPECT_EQ(std::stoull(cell), v.get<unsigned long long>()) << what;
  } else if (v.is_number_integer()) {
    EXPECT_EQ(std::stoll(cell), v.get<long long>()) << what;
  } else if (v.is_number_float()) {
    ASSERT_FALSE(cell.empty()) << what;
    char* end = nullptr;
    double d = std::strtod(cell.c_str(), &end);
    EXPECT_EQ(*end, '\0') << what << ": " << cell;
    EXPECT_EQ(d, v.get<double>()) << what << ": " << cell;  // exact: the shortest round-trip form
  } else if (v.is_string()) {
    EXPECT_EQ(cell, v.get<std::string>()) << what;
  } else {
    EXPECT_EQ(json::parse(cell), v) << what;
  }
}

std::map<std::string, std::size_t> columns(const std::vector<std::string>& header) {
  std::map<std::string, std::size_t> m;
  for (std::size_t i = 0; i < header.size(); ++i) {
    EXPECT_TRUE(m.emplace(header[i], i).second) << "duplicate column " << header[i];
  }
  return m;
}

using riser::analysis::IncludedRealization;
using riser::analysis::PointResult;
using riser::analysis::StudyResult;

IncludedRealization realization(const std::string& id, const std::string& point, int seedIndex, std::uint64_t seed,
                                double u, double rms, bool fromCache) {
  IncludedRealization i;
  i.entry.id = id;
  i.entry.point_id = point;
  i.entry.seed_index = seedIndex;
  i.entry.seed = seed;
  i.entry.values = {{"gas.superficial_velocity", u}, {"geometry.cells", {4, 20}}};
  i.entry.scene_hash = "0123456789abcdef";
  i.entry.path = "runs/" + id + ".h5";
  i.entry.status = riser::layout::RunStatus::Done;
  i.velocity = u;
  i.metrics.scene_hash = "0123456789abcdef";
  i.metrics.seed = 42;
  i.metrics.ny = 4;
  i.metrics.nz = 20;
  i.metrics.width = 0.08;
  i.metrics.height = 2.0;
  i.metrics.rms_abs = rms;
  i.metrics.rms_rel = rms / 3.0;
  i.metrics.rms_excess_rel = rms / 2.0;
  i.from_cache = fromCache;
  i.t_end = 10.0;
  return i;
}

riser::analysis::Summary summary(std::size_t n, double mean, double sd, std::optional<riser::analysis::Interval> tci,
                       std::optional<riser::analysis::Interval> bci) {
  riser::analysis::Summary s;
  s.n = n;
  s.mean = mean;
  s.sd = sd;
  s.se = sd / std::sqrt(static_cast<double>(n));
  s.t_ci = tci;
  s.boot_ci = bci;
  return s;
}

// Two points, three realizations; ids that need quoting (comma, quote, line break, spaces); a grid
// key with an array value; a velocity that is not a number; a continued run (t_discard, result_hash)
// and a failed check's reason with non-ASCII text and quotes.
StudyResult handResult() {
  StudyResult r;
  r.name = "hand";
  r.grid_keys = {"gas.superficial_velocity", "geometry.cells"};
  r.included.push_back(realization("r,1", "p\"a\"", 0, (std::uint64_t{1} << 62) + 5, 5.0, 0.0123456789012345, false));
  r.included.back().unstable = true;
  r.included.push_back(realization("r\n2", "p\"a\"", 1, 7, 5.0, 1e-300, true));
  r.included.back().entry.t_discard = 14.0;
  r.included.back().entry.result_hash = "fedcba9876543210";
  r.included.back().t_end = 20.0;
  r.included.push_back(realization(" r3 ", "pb", 0, 9, 8.0, 0.5, false));
  r.included.back().velocity = std::numeric_limits<double>::quiet_NaN();
  r.included.back().outcome = riser::analysis::Outcome::Unresolved;
  r.included.back().developed.failures.push_back(
      {riser::analysis::DevelopedFailure::NotStationary, "caf\xc3\xa9 \"quoted\""});
  PointResult a;
  a.point_id = "p\"a\"";
  a.values = {{"gas.superficial_velocity", 5.0}, {"geometry.cells", {4, 20}}};
  a.velocity = 5.0;
  a.planned = 3;
  a.members = {0, 1};
  a.unstable_fraction = 0.5;
  a.representative = 0;
  a.metrics = {{"rms_rel", summary(2, 1.0 / 3.0, 0.02, riser::analysis::Interval{0.2, 0.4}, riser::analysis::Interval{0.3, 0.36})},
               {"rms_abs", summary(2, 0.1, 0.01, riser::analysis::Interval{0.01, 0.19}, riser::analysis::Interval{0.09, 0.11})}};
  PointResult b;
  b.point_id = "pb";
  b.values = {{"gas.superficial_velocity", 8.0}, {"geometry.cells", {4, 20}}};
  b.velocity = 8.0;
  b.planned = 3;
  b.undeveloped = {2};
  b.metrics = {{"rms_abs", summary(1, 0.5, 0.0, std::nullopt, std::nullopt)},
               {"rms_rel", summary(1, 0.5 / 3.0, 0.0, std::nullopt, std::nullopt)}};
  r.points = {a, b};
  return r;
}

}  // namespace

TEST(Tables, RealizationsCsvRoundTripsEveryValueOfTheReport) {
  Scratch s("realizations");
  const StudyResult result = handResult();
  const json report = result.toJson();
  riser::analysis::writeTables(result, s.dir);
  Rows rows = parseCsv(readAll(s.dir / "realizations.csv"));
  ASSERT_EQ(rows.size(), 1u + report["realizations"].size());
  auto col = columns(rows[0]);
  for (auto& r : rows) ASSERT_EQ(r.size(), rows[0].size());

  // Order: identity, grid values, the leading fields, the other scalar fields (alphabetical),
  // metrics.
  std::vector<std::string> first = {"id",         "point_id",       "seed_index",      "seed",
                                    "gas.superficial_velocity",      "geometry.cells",  "velocity",
                                    "order_parameter",               "unstable",        "developed",
                                    "developed_reason",              "outcome",         "t_end",
                                    "metrics_from_cache",            "path",            "result_hash",
                                    "scene_hash",                    "status",          "t_discard"};
  ASSERT_GE(rows[0].size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(rows[0][i], first[i]) << i;
  // Metric leaves with dotted names, arrays by index; the metric that repeats a field is prefixed;
  // strings in metrics are left out.
  for (const char* c : {"grid.ny", "grid.width", "rows.0", "rows.1", "rms_abs", "mass_balance.ok", "clusters.size_hist.0",
                        "clusters.mean_v_index", "metrics.seed", "metrics.scene_hash"})
    EXPECT_EQ(col.count(c), std::size_t{std::string(c) != "metrics.scene_hash"}) << c;

  for (std::size_t i = 0; i < report["realizations"].size(); ++i) {
    const json& e = report["realizations"][i];
    const auto& row = rows[i + 1];
    std::string at = "realization " + std::to_string(i) + " ";
    for (auto it = e.begin(); it != e.end(); ++it) {
      if (it.key() == "values" || it.key() == "metrics") continue;
      ASSERT_TRUE(col.count(it.key())) << it.key();
      expectCell(row[col[it.key()]], *it, at + it.key());
    }
    for (auto it = e["values"].begin(); it != e["values"].end(); ++it)
      expectCell(row[col[it.key()]], *it, at + it.key());
    json flat = e["metrics"].flatten();  // "/clusters/size_hist/0" -> value
    std::size_t compared = 0;
    for (auto it = flat.begin(); it != flat.end(); ++it) {
      if (it->is_string()) continue;
      // An empty array (a realization without a filter spectrum) holds no value: no cell.
      if (const json& orig = e["metrics"][json::json_pointer(it.key())]; orig.is_array() && orig.empty()) continue;
      std::string name = it.key().substr(1);
      for (char& c : name)
        if (c == '/') c = '.';
      if (name == "seed") name = "metrics.seed";
      ASSERT_TRUE(col.count(name)) << "no column " << name;
      expectCell(row[col[name]], *it, at + name);
      ++compared;
    }
    EXPECT_GT(compared, 10u);
    // What a realization lacks is an empty cell: only the continued one has t_discard.
    if (!e.contains("t_discard")) {
      EXPECT_EQ(row[col["t_discard"]], "") << at;
    }
  }
  EXPECT_EQ(rows[2][col["t_discard"]], "14.0");
  EXPECT_EQ(rows[3][col["velocity"]], "") << "a velocity that is not a number is an empty cell";
  EXPECT_FALSE(fs::exists(s.dir / "realizations.csv.tmp"));
  EXPECT_FALSE(fs::exists(s.dir / "points.csv.tmp"));
}

TEST(Tables, PointsCsvRoundTripsEverySummaryOfTheReport) {
  Scratch s("points");
  const StudyResult result = handResult();
  const json report = result.toJson();
  riser::analysis::writeTables(result, s.dir);
  Rows rows = parseCsv(readAll(s.dir / "points.csv"));
  ASSERT_EQ(rows.size(), 1u + report["points"].size());
  auto col = columns(rows[0]);
  for (auto& r : rows) ASSERT_EQ(r.size(), rows[0].size());
  std::vector<std::string> expected = {"point_id",
                                       "gas.superficial_velocity",
                                       "geometry.cells",
                                       "velocity",
                                       "n",
                                       "planned",
                                       "unstable_fraction",
                                       "not_developed",
                                       "representative",
                                       "rms_abs.n",
                                       "rms_abs.mean",
                                       "rms_abs.sd",
                                       "rms_abs.se",
                                       "rms_abs.t_ci.lo",
                                       "rms_abs.t_ci.hi",
                                       "rms_abs.bootstrap_ci.lo",
                                       "rms_abs.bootstrap_ci.hi",
                                       "rms_rel.n",
                                       "rms_rel.mean",
                                       "rms_rel.sd",
                                       "rms_rel.se",
                                       "rms_rel.t_ci.lo",
                                       "rms_rel.t_ci.hi",
                                       "rms_rel.bootstrap_ci.lo",
                                       "rms_rel.bootstrap_ci.hi"};
  EXPECT_EQ(rows[0], expected) << "the metrics by name, whatever the result's order";
  for (std::size_t i = 0; i < report["points"].size(); ++i) {
    const json& p = report["points"][i];
    const auto& row = rows[i + 1];
    std::string at = "point " + std::to_string(i) + " ";
    for (const char* k : {"point_id", "velocity", "n", "planned", "unstable_fraction", "not_developed", "representative"})
      expectCell(row[col[k]], p[k], at + k);
    for (auto it = p["values"].begin(); it != p["values"].end(); ++it)
      expectCell(row[col[it.key()]], *it, at + it.key());
    for (auto m = p["metrics"].begin(); m != p["metrics"].end(); ++m) {
      for (const char* k : {"n", "mean", "sd", "se"})
        expectCell(row[col[m.key() + "." + k]], (*m)[k], at + m.key() + k);
      for (const char* k : {"t_ci", "bootstrap_ci"}) {
        const json& ci = (*m)[k];
        expectCell(row[col[m.key() + "." + k + ".lo"]], ci.is_null() ? json(nullptr) : ci[0], at + m.key() + k);
        expectCell(row[col[m.key() + "." + k + ".hi"]], ci.is_null() ? json(nullptr) : ci[1], at + m.key() + k);
      }
    }
  }
}

TEST(Tables, QuotingFollowsRfc4180) {
  using riser::analysis::csvRecord;
  EXPECT_EQ(csvRecord({"a", "b,c", "say \"hi\"", "", "line\nbreak", " pad", "x"}),
            "a,\"b,c\",\"say \"\"hi\"\"\",,\"line\nbreak\",\" pad\",x\n");
  EXPECT_EQ(csvRecord({}), "\n");
  // The ids of the hand report as written in the file.
  Scratch s("quoting");
  riser::analysis::writeTables(handResult(), s.dir);
  std::string text = readAll(s.dir / "realizations.csv");
  EXPECT_NE(text.find("\n\"r,1\",\"p\"\"a\"\"\","), std::string::npos) << text;
  EXPECT_NE(text.find("\n\"r\n2\",\"p\"\"a\"\"\","), std::string::npos) << text;
  EXPECT_NE(text.find("\n\" r3 \",pb,"), std::string::npos) << text;
  EXPECT_NE(text.find(",\"[4,20]\","), std::string::npos) << "an array grid value is JSON, quoted";
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

TEST(Tables, EmptyStudyGivesHeadersOnlyAndRewritesAtomically) {
  Scratch s("empty");
  StudyResult r;
  r.grid_keys = {"gas.superficial_velocity"};
  std::ofstream(s.dir / "points.csv") << "stale\n";
  std::ofstream(s.dir / "ul_samples.csv") << "stale\n";
  riser::analysis::writeTables(r, s.dir);
  EXPECT_EQ(readAll(s.dir / "realizations.csv"), "id,point_id,seed_index,seed,gas.superficial_velocity\n");
  EXPECT_EQ(readAll(s.dir / "points.csv"), "point_id,gas.superficial_velocity\n");
  EXPECT_FALSE(fs::exists(s.dir / "ul_samples.csv")) << "a table this study has no data for is removed";
}

TEST(Tables, AnUnwritableDirectoryIsAnErrorNamingItAndWritesNothing) {
  Scratch s("bad");
  fs::path missing = s.dir / "no" / "such";
  try {
    riser::analysis::writeTables(handResult(), missing);
    FAIL() << "no error";
  } catch (const riser::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(s.dir));
}
