#include "analysis/Tables.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <system_error>
#include <utility>

#include "core/util/Errors.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

[[noreturn]] void malformed(const std::string& pointer, const std::string& expected) {
  throw SceneError("report.json: " + pointer + ": expected " + expected);
}

bool isScalar(const json& v) { return v.is_primitive(); }  // null, boolean, number, string

//! The CSV text of one value before quoting: numbers in the shortest form that reads back to the
//! same double (nlohmann's dump), booleans true/false, null empty, arrays and objects as JSON.
std::string cellText(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.dump();
}

//! Leaves of a nested metrics object as (dotted path, value), in document order. Objects add
//! ".key", arrays ".index"; an entry whose key ends in "_ci" (an interval [lo, hi] or null) always
//! gives the two leaves KEY.lo and KEY.hi. With numbersOnly, string leaves are left out.
void flatten(const json& v, const std::string& path, bool numbersOnly, std::vector<std::pair<std::string, json>>& out) {
  auto join = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string& k = it.key();
      if (k.size() > 3 && k.compare(k.size() - 3, 3, "_ci") == 0 &&
          (it->is_null() || (it->is_array() && it->size() == 2))) {
        out.emplace_back(join(k) + ".lo", it->is_null() ? json(nullptr) : (*it)[0]);
        out.emplace_back(join(k) + ".hi", it->is_null() ? json(nullptr) : (*it)[1]);
        continue;
      }
      flatten(*it, join(k), numbersOnly, out);
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) flatten(v[i], join(std::to_string(i)), numbersOnly, out);
  } else if (!(numbersOnly && v.is_string())) {
    out.emplace_back(path, v);
  }
}

//! One group of columns: source keys in first-appearance order over all rows.
struct Group {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  void add(const std::string& k) {
    if (seen.insert(k).second) keys.push_back(k);
  }
};

//! A row's cells by (group, key).
using RowCells = std::map<std::pair<int, std::string>, std::string>;

//! Builds a table from rows of the report (an array of objects at `pointer`).
//! Groups: 0 the fixed identity columns, 1 the grid values, 2 the other scalar fields, 3 the
//! flattened metrics. Column names: fields (groups 0 and 2) as named; a grid value by its key, or
//! "values.KEY" when a field has that name; a metric by its dotted path, or "metrics.PATH" when
//! an earlier column has that name.
using Leaves = std::vector<std::pair<std::string, json>>;
using Flattener = std::function<void(const json& metrics, Leaves& out)>;

Table buildTable(const json& report, const std::string& member, const std::vector<std::string>& fixed,
                 const std::vector<std::string>& preferred, const Flattener& metricLeaves) {
  if (!report.is_object()) malformed("/", "an object (the report)");
  if (!report.contains(member) || !report[member].is_array()) malformed("/" + member, "an array");
  const json& rows = report[member];

  Group groups[4];
  for (auto& f : fixed) groups[0].add(f);
  if (report.contains("grid_keys") && report["grid_keys"].is_array())
    for (auto& k : report["grid_keys"])
      if (k.is_string()) groups[1].add(k.get<std::string>());
  std::set<std::string> skipped(fixed.begin(), fixed.end());
  skipped.insert({"values", "metrics"});

  std::vector<RowCells> cells(rows.size());
  std::set<std::string> others;  // group 2 beyond `preferred`, sorted
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string at = "/" + member + "/" + std::to_string(r);
    const json& row = rows[r];
    if (!row.is_object()) malformed(at, "an object");
    for (auto& f : fixed)
      if (row.contains(f)) {
        if (!isScalar(row[f])) malformed(at + "/" + f, "a string or a number");
        cells[r][{0, f}] = cellText(row[f]);
      }
    if (row.contains("values")) {
      if (!row["values"].is_object()) malformed(at + "/values", "an object (grid key -> value)");
      for (auto it = row["values"].begin(); it != row["values"].end(); ++it) {
        groups[1].add(it.key());
        cells[r][{1, it.key()}] = cellText(*it);
      }
    }
    for (auto it = row.begin(); it != row.end(); ++it) {
      if (skipped.count(it.key()) || !isScalar(*it)) continue;
      if (std::find(preferred.begin(), preferred.end(), it.key()) == preferred.end()) others.insert(it.key());
      cells[r][{2, it.key()}] = cellText(*it);
    }
    if (row.contains("metrics")) {
      if (!row["metrics"].is_object()) malformed(at + "/metrics", "an object");
      Leaves leaves;
      metricLeaves(row["metrics"], leaves);
      for (auto& [path, v] : leaves) {
        groups[3].add(path);
        cells[r][{3, path}] = cellText(v);
      }
    }
  }
  // Field columns: the preferred ones (when any row has them), then the others alphabetically.
  for (auto& p : preferred)
    for (auto& c : cells)
      if (c.count({2, p})) {
        groups[2].add(p);
        break;
      }
  for (auto& o : others) groups[2].add(o);

  // Names: fields first (unique as JSON keys), then grid values, then metrics.
  std::set<std::string> taken;
  std::map<std::pair<int, std::string>, std::string> name;
  auto claim = [&](int g, const std::string& key, const std::string& prefix) {
    std::string n = key;
    if (taken.count(n)) n = prefix + key;
    for (int k = 2; taken.count(n); ++k) n = prefix + key + "~" + std::to_string(k);
    taken.insert(n);
    name[{g, key}] = n;
  };
  for (int g : {0, 2})
    for (auto& k : groups[g].keys) claim(g, k, "");
  for (auto& k : groups[1].keys) claim(1, k, "values.");
  for (auto& k : groups[3].keys) claim(3, k, "metrics.");

  Table t;
  std::vector<std::pair<int, std::string>> order;
  for (int g : {0, 1, 2, 3})
    for (auto& k : groups[g].keys) {
      order.emplace_back(g, k);
      t.header.push_back(name[{g, k}]);
    }
  for (auto& c : cells) {
    std::vector<std::string> row;
    row.reserve(order.size());
    for (auto& col : order) {
      auto it = c.find(col);
      row.push_back(it == c.end() ? std::string() : it->second);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string tableText(const Table& t) {
  std::string s = csvRecord(t.header);
  for (auto& r : t.rows) s += csvRecord(r);
  return s;
}

void writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path.string() + ": cannot write: " + std::strerror(errno));
  out << text;
  out.flush();
  if (!out) throw IoError(path.string() + ": cannot write (disk full?)");
}

}  // namespace

std::string csvRecord(const std::vector<std::string>& fields) {
  std::string s;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string& f = fields[i];
    if (i) s += ',';
    bool quote =
        f.find_first_of(",\"\r\n") != std::string::npos || (!f.empty() && (f.front() == ' ' || f.back() == ' '));
    if (!quote) {
      s += f;
      continue;
    }
    s += '"';
    for (char c : f) {
      if (c == '"') s += '"';
      s += c;
    }
    s += '"';
  }
  s += '\n';
  return s;
}

Table realizationsTable(const json& report) {
  return buildTable(report, "realizations", {"id", "point_id", "seed_index", "seed"},
                    {"velocity", "order_parameter", "unstable", "developed", "developed_reason", "outcome", "t_end"},
                    [](const json& metrics, Leaves& out) { flatten(metrics, "", true, out); });
}

Table pointsTable(const json& report) {
  return buildTable(report, "points", {"point_id"}, {"velocity", "n", "planned", "unstable_fraction"},
                    [](const json& metrics, std::vector<std::pair<std::string, json>>& out) {
                      // Each summary's fields in a fixed order: n, mean, sd, se, t_ci, bootstrap_ci,
                      // then any other (document order).
                      static const char* const first[] = {"n", "mean", "sd", "se", "t_ci", "bootstrap_ci"};
                      for (auto it = metrics.begin(); it != metrics.end(); ++it) {
                        if (!it->is_object()) {
                          flatten(*it, it.key(), true, out);
                          continue;
                        }
                        json head = json::object(), rest = json::object();
                        for (auto f = it->begin(); f != it->end(); ++f)
                          (std::find_if(std::begin(first), std::end(first),
                                        [&](const char* k) { return f.key() == k; }) != std::end(first)
                               ? head
                               : rest)[f.key()] = *f;
                        for (const char* k : first)
                          if (head.contains(k)) flatten(json{{k, head[k]}}, it.key(), true, out);
                        flatten(rest, it.key(), true, out);
                      }
                    });
}

namespace {

json ciEnd(const json& e, std::size_t k) {
  return e.is_object() && e.contains("ci") && e["ci"].is_array() && e["ci"].size() == 2 ? e["ci"][k] : json(nullptr);
}

//! The group's values as cells under the keys `keys` (every group's keys, sorted).
void groupCells(const json& fixed, const std::vector<std::string>& keys, std::vector<std::string>& row) {
  for (const auto& k : keys) row.push_back(fixed.is_object() && fixed.contains(k) ? cellText(fixed[k]) : "");
}

std::vector<std::string> groupKeys(const json& entries) {
  std::set<std::string> keys;
  for (const auto& e : entries)
    if (e.contains("fixed") && e["fixed"].is_object())
      for (auto it = e["fixed"].begin(); it != e["fixed"].end(); ++it) keys.insert(it.key());
  return {keys.begin(), keys.end()};
}

}  // namespace

Table sensitivityTable(const json& report) {
  Table t;
  if (!report.contains("input_sensitivity")) return t;
  const json& all = report["input_sensitivity"];
  if (!all.is_array()) malformed("/input_sensitivity", "an array");
  const auto keys = groupKeys(all);
  t.header = keys;
  for (const char* c : {"output", "factor", "rows_used", "rows_planned", "first", "first.lo", "first.hi", "total",
                        "total.lo", "total.hi", "why_not"})
    t.header.push_back(c);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const json& e = all[i];
    auto row = [&](const std::string& factor, const json& first, const json& total) {
      std::vector<std::string> r;
      groupCells(e.value("fixed", json::object()), keys, r);
      r.push_back(e.value("output", ""));
      r.push_back(factor);
      r.push_back(cellText(e.value("rows_used", json(nullptr))));
      r.push_back(cellText(e.value("rows_planned", json(nullptr))));
      for (const json* x : {&first, &total}) {
        r.push_back(x->is_object() ? cellText(x->value("value", json(nullptr))) : "");
        r.push_back(cellText(ciEnd(*x, 0)));
        r.push_back(cellText(ciEnd(*x, 1)));
      }
      r.push_back(e.value("why_not", ""));
      t.rows.push_back(r);
    };
    if (!e.contains("indices")) {
      row("", json(nullptr), json(nullptr));
      continue;
    }
    const json& ix = e["indices"];
    if (!ix.contains("first") || !ix["first"].is_object())
      malformed("/input_sensitivity/" + std::to_string(i) + "/indices/first", "an object");
    for (auto it = ix["first"].begin(); it != ix["first"].end(); ++it)
      row(it.key(), *it, ix.contains("total") ? ix["total"].value(it.key(), json(nullptr)) : json(nullptr));
    row("seed", ix.value("seed_share", json(nullptr)), json(nullptr));
  }
  return t;
}

Table ulSamplesTable(const json& report) {
  Table t;
  if (!report.contains("ul_under_inputs")) return t;
  const json& all = report["ul_under_inputs"];
  if (!all.is_array()) malformed("/ul_under_inputs", "an array");
  const auto keys = groupKeys(all);
  std::set<std::string> inputSet;
  for (const auto& e : all)
    for (const auto& k : e.value("inputs", json::array())) inputSet.insert(k.get<std::string>());
  const std::vector<std::string> inputs(inputSet.begin(), inputSet.end());
  t.header = keys;
  t.header.push_back("run");
  t.header.insert(t.header.end(), inputs.begin(), inputs.end());
  for (const char* c : {"velocities", "velocities_planned", "realizations", "set.lo", "set.hi", "interpolated"})
    t.header.push_back(c);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const json& e = all[i];
    if (!e.contains("samples") || !e["samples"].is_array())
      malformed("/ul_under_inputs/" + std::to_string(i) + "/samples", "an array");
    for (const auto& s : e["samples"]) {
      std::vector<std::string> r;
      groupCells(e.value("fixed", json::object()), keys, r);
      r.push_back(cellText(s.value("run", json(nullptr))));
      const json x = s.value("inputs", json::object());
      for (const auto& k : inputs) r.push_back(x.contains(k) ? cellText(x[k]) : "");
      r.push_back(cellText(s.value("velocities", json(nullptr))));
      r.push_back(cellText(s.value("velocities_planned", json(nullptr))));
      r.push_back(cellText(s.value("realizations", json(nullptr))));
      const json set = s.value("set", json::array({nullptr, nullptr}));
      r.push_back(set.is_array() && set.size() == 2 ? cellText(set[0]) : "");
      r.push_back(set.is_array() && set.size() == 2 ? cellText(set[1]) : "");
      r.push_back(cellText(s.value("interpolated", json(nullptr))));
      t.rows.push_back(r);
    }
  }
  return t;
}

void writeTables(const json& report, const fs::path& dir) {
  // Every table is built (and checked) before anything is written.
  std::vector<std::pair<std::string, std::string>> files = {{"realizations.csv", tableText(realizationsTable(report))},
                                                            {"points.csv", tableText(pointsTable(report))}};
  // The uncertain-input tables: a JSON type error inside them is the report's malformation too.
  auto guarded = [&](const char* key, Table (*build)(const json&)) {
    try {
      return tableText(build(report));
    } catch (const json::exception& e) {
      malformed(std::string("/") + key, std::string("the report's shape (") + e.what() + ")");
    }
  };
  std::vector<std::string> stale;  // a table an earlier report wrote that this one has no data for
  if (report.contains("input_sensitivity")) files.push_back({"input_sensitivity.csv", guarded("input_sensitivity", sensitivityTable)});
  else stale.push_back("input_sensitivity.csv");
  if (report.contains("ul_under_inputs")) files.push_back({"ul_samples.csv", guarded("ul_under_inputs", ulSamplesTable)});
  else stale.push_back("ul_samples.csv");
  for (const auto& f : stale) {
    std::error_code ec;
    fs::remove(dir / f, ec);
  }
  std::vector<fs::path> tmps;
  try {
    for (auto& [name, text] : files) {
      fs::path tmp = dir / (name + ".tmp");
      tmps.push_back(tmp);
      writeFile(tmp, text);
    }
    for (std::size_t i = 0; i < tmps.size(); ++i) {
      std::error_code ec;
      fs::rename(tmps[i], dir / files[i].first, ec);
      if (ec) throw IoError((dir / files[i].first).string() + ": cannot rename from .tmp: " + ec.message());
    }
  } catch (...) {
    std::error_code ec;
    for (auto& t : tmps) fs::remove(t, ec);
    throw;
  }
}

}  // namespace riser::analysis
