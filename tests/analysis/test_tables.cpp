// realizations.csv and points.csv (analysis/Tables.*): a report built by hand, written, parsed back
// with an independent RFC 4180 reader, and every cell compared with the JSON it came from.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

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

json metricsOf(double rms, bool ok, json hist, json extra = json::object()) {
  json m = {{"scene_hash", "0123456789abcdef"},
            {"seed", 42},
            {"grid", {{"ny", 4}, {"nz", 20}, {"width", 0.08}, {"height", 2.0}}},
            {"rows", {0, 20}},
            {"t_first", 0.005},
            {"rms_abs", rms},
            {"rms_rel", rms / 3.0},
            {"mass_balance", {{"ok", ok}, {"max_discrepancy", 0}}},
            {"clusters", {{"mean_area", 1.25e-4}, {"size_hist", hist}, {"mean_v_index", nullptr}}}};
  m.update(extra);
  return m;
}

json summary(int n, double mean, double sd, json tci, json bci) {
  return {{"n", n}, {"mean", mean}, {"sd", sd}, {"se", sd / std::sqrt(n)}, {"t_ci", tci}, {"bootstrap_ci", bci}};
}

// Two points, three realizations; ids that need quoting (comma, quote, line break, spaces);
// a grid key with an array value; a metric only one realization has; null and non-ASCII values.
json handReport() {
  json r;
  r["study"] = "hand";
  r["grid_keys"] = {"gas.superficial_velocity", "geometry.cells"};
  r["realizations"] = json::array();
  r["realizations"].push_back({{"id", "r,1"},
                               {"point_id", "p\"a\""},
                               {"seed_index", 0},
                               {"seed", 18446744073709551557ULL},
                               {"values", {{"gas.superficial_velocity", 5.0}, {"geometry.cells", {4, 20}}}},
                               {"velocity", 5.0},
                               {"unstable", true},
                               {"developed", true},
                               {"developed_reason", "plateau, after 0.4 s"},
                               {"path", "runs/r,1.h5"},
                               {"metrics_from_cache", false},
                               {"metrics", metricsOf(0.0123456789012345, true, {1, 2, 3})}});
  r["realizations"].push_back({{"id", "r\n2"},
                               {"point_id", "p\"a\""},
                               {"seed_index", 1},
                               {"seed", 7},
                               {"values", {{"gas.superficial_velocity", 5.0}, {"geometry.cells", {4, 20}}}},
                               {"velocity", 5.0},
                               {"unstable", false},
                               {"path", "runs/r2.h5"},
                               {"metrics_from_cache", true},
                               {"metrics", metricsOf(1e-300, false, {0, 0, 0}, {{"new_metric", -2.5}})}});
  r["realizations"].push_back({{"id", " r3 "},
                               {"point_id", "pb"},
                               {"seed_index", 0},
                               {"seed", 9},
                               {"values", {{"gas.superficial_velocity", 8.0}, {"geometry.cells", {4, 20}}}},
                               {"velocity", nullptr},
                               {"unstable", false},
                               {"developed_reason", "caf\xc3\xa9 \"quoted\""},
                               {"path", "runs/r3.h5"},
                               {"metrics_from_cache", false},
                               {"metrics", metricsOf(0.5, true, {5, 6, 7, 8})}});
  r["points"] = json::array();
  r["points"].push_back({{"point_id", "p\"a\""},
                         {"values", {{"gas.superficial_velocity", 5.0}, {"geometry.cells", {4, 20}}}},
                         {"velocity", 5.0},
                         {"planned", 3},
                         {"n", 2},
                         {"unstable_fraction", 0.5},
                         {"realizations", {"r,1", "r\n2"}},
                         {"representative", "r,1"},
                         {"cluster_size_histogram", {{"total", {1, 2, 3}}}},
                         {"metrics",
                          {{"rms_abs", summary(2, 0.1, 0.01, {0.01, 0.19}, {0.09, 0.11})},
                           {"rms_rel", summary(2, 1.0 / 3.0, 0.02, {0.2, 0.4}, {0.3, 0.36})}}}});
  r["points"].push_back({{"point_id", "pb"},
                         {"values", {{"gas.superficial_velocity", 8.0}, {"geometry.cells", {4, 20}}}},
                         {"velocity", 8.0},
                         {"planned", 3},
                         {"n", 1},
                         {"unstable_fraction", 0.0},
                         {"realizations", {" r3 "}},
                         {"representative", nullptr},
                         {"metrics",
                          {{"rms_abs", summary(1, 0.5, 0.0, nullptr, nullptr)},
                           {"rms_rel", summary(1, 0.5 / 3.0, 0.0, nullptr, {nullptr, nullptr})}}}});
  return r;
}

}  // namespace

TEST(Tables, RealizationsCsvRoundTripsEveryValueOfTheReport) {
  Scratch s("realizations");
  json report = handReport();
  riser::analysis::writeTables(report, s.dir);
  Rows rows = parseCsv(readAll(s.dir / "realizations.csv"));
  ASSERT_EQ(rows.size(), 1u + report["realizations"].size());
  auto col = columns(rows[0]);
  for (auto& r : rows) ASSERT_EQ(r.size(), rows[0].size());

  // Order: identity, grid values, the entry's fields, metrics.
  std::vector<std::string> first = {"id",
                                    "point_id",
                                    "seed_index",
                                    "seed",
                                    "gas.superficial_velocity",
                                    "geometry.cells",
                                    "velocity",
                                    "unstable",
                                    "developed",
                                    "developed_reason",
                                    "metrics_from_cache",
                                    "path"};
  ASSERT_GE(rows[0].size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(rows[0][i], first[i]) << i;
  // Metric leaves with dotted names, arrays by index; the metric that repeats a field is prefixed;
  // strings in metrics are left out.
  for (const char* c :
       {"grid.ny", "grid.width", "rows.0", "rows.1", "rms_abs", "mass_balance.ok", "clusters.size_hist.0",
        "clusters.size_hist.3", "clusters.mean_v_index", "new_metric", "metrics.seed"})
    EXPECT_TRUE(col.count(c)) << c;
  EXPECT_FALSE(col.count("scene_hash")) << "string metric leaves are not columns";
  EXPECT_FALSE(col.count("metrics.scene_hash"));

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
      std::string name = it.key().substr(1);
      for (char& c : name)
        if (c == '/') c = '.';
      if (name == "seed") name = "metrics.seed";
      ASSERT_TRUE(col.count(name)) << name;
      expectCell(row[col[name]], *it, at + name);
      ++compared;
    }
    EXPECT_GT(compared, 10u);
    // What a realization lacks is an empty cell.
    if (!e["metrics"].contains("new_metric")) {
      EXPECT_EQ(row[col["new_metric"]], "") << at;
    }
    if (e["metrics"]["clusters"]["size_hist"].size() < 4) {
      EXPECT_EQ(row[col["clusters.size_hist.3"]], "") << at;
    }
    if (!e.contains("developed")) {
      EXPECT_EQ(row[col["developed"]], "") << at;
    }
  }
  EXPECT_FALSE(fs::exists(s.dir / "realizations.csv.tmp"));
  EXPECT_FALSE(fs::exists(s.dir / "points.csv.tmp"));
}

TEST(Tables, PointsCsvRoundTripsEverySummaryOfTheReport) {
  Scratch s("points");
  json report = handReport();
  riser::analysis::writeTables(report, s.dir);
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
  EXPECT_EQ(rows[0], expected);
  for (std::size_t i = 0; i < report["points"].size(); ++i) {
    const json& p = report["points"][i];
    const auto& row = rows[i + 1];
    std::string at = "point " + std::to_string(i) + " ";
    for (const char* k : {"point_id", "velocity", "n", "planned", "unstable_fraction", "representative"})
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
  riser::analysis::writeTables(handReport(), s.dir);
  std::string text = readAll(s.dir / "realizations.csv");
  EXPECT_NE(text.find("\n\"r,1\",\"p\"\"a\"\"\","), std::string::npos) << text;
  EXPECT_NE(text.find("\n\"r\n2\",\"p\"\"a\"\"\","), std::string::npos) << text;
  EXPECT_NE(text.find("\n\" r3 \",pb,"), std::string::npos) << text;
  EXPECT_NE(text.find(",\"[4,20]\","), std::string::npos) << "an array grid value is JSON, quoted";
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

TEST(Tables, EmptyStudyGivesHeadersOnlyAndRewritesAtomically) {
  Scratch s("empty");
  json report = {
      {"grid_keys", {"gas.superficial_velocity"}}, {"realizations", json::array()}, {"points", json::array()}};
  std::ofstream(s.dir / "points.csv") << "stale\n";
  riser::analysis::writeTables(report, s.dir);
  EXPECT_EQ(readAll(s.dir / "realizations.csv"), "id,point_id,seed_index,seed,gas.superficial_velocity\n");
  EXPECT_EQ(readAll(s.dir / "points.csv"), "point_id,gas.superficial_velocity\n");
}

TEST(Tables, MalformedReportOrUnwritableDirectoryIsAnErrorNamingWhatAndWritesNothing) {
  Scratch s("bad");
  json bad = handReport();
  bad["realizations"][1]["metrics"] = "not an object";
  try {
    riser::analysis::writeTables(bad, s.dir);
    FAIL() << "no error";
  } catch (const riser::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/realizations/1/metrics"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(s.dir));
  json noPoints = handReport();
  noPoints.erase("points");
  EXPECT_THROW(riser::analysis::writeTables(noPoints, s.dir), riser::SceneError);
  EXPECT_TRUE(fs::is_empty(s.dir));

  fs::path missing = s.dir / "no" / "such";
  try {
    riser::analysis::writeTables(handReport(), missing);
    FAIL() << "no error";
  } catch (const riser::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
}
