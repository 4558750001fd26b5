#include "analysis/Tables.hpp"

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <system_error>
#include <utility>

#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

bool isScalar(const json& v) { return v.is_primitive(); }  // null, boolean, number, string

//! The CSV text of one value before quoting: numbers in the shortest form that reads back to the
//! same double (nlohmann's dump), booleans true/false, null empty, arrays and objects as JSON.
std::string cellText(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.dump();
}

//! One group of columns: source keys in first-appearance order over all rows.
struct Group {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  void add(const std::string& k) {
    if (seen.insert(k).second) keys.push_back(k);
  }
};

//! A row's cells by (group, key). Groups: 0 identity, 1 grid values, 2 leading, 3 other, 4 metrics.
using RowCells = std::map<std::pair<int, std::string>, std::string>;

int groupOf(Column c) { return c == Column::Identity ? 0 : c == Column::Leading ? 2 : 3; }

Table buildTable(const std::vector<TableRow>& rows, const std::vector<std::string>& grid_keys, const TableRow& shape) {
  Group groups[5];
  for (const auto& f : shape.fields)
    if (f.column == Column::Identity) groups[0].add(f.name);
  for (const auto& k : grid_keys) groups[1].add(k);
  std::vector<RowCells> cells(rows.size());
  std::set<std::string> others;  // group 3, sorted
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (const auto& f : rows[r].fields) {
      if (!isScalar(f.value)) continue;
      const int g = groupOf(f.column);
      if (g == 3) others.insert(f.name);
      else groups[g].add(f.name);
      cells[r][{g, f.name}] = cellText(f.value);
    }
    for (auto it = rows[r].values.begin(); it != rows[r].values.end(); ++it) {
      groups[1].add(it.key());
      cells[r][{1, it.key()}] = cellText(*it);
    }
    for (const auto& [path, v] : rows[r].metrics) {
      groups[4].add(path);
      cells[r][{4, path}] = cellText(v);
    }
  }
  for (const auto& o : others) groups[3].add(o);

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
  for (int g : {0, 2, 3})
    for (auto& k : groups[g].keys) claim(g, k, "");
  for (auto& k : groups[1].keys) claim(1, k, "values.");
  for (auto& k : groups[4].keys) claim(4, k, "metrics.");

  Table t;
  std::vector<std::pair<int, std::string>> order;
  for (int g : {0, 1, 2, 3, 4})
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

json TableRow::toJson() const {
  json j = json::object();
  for (const auto& f : fields) j[f.name] = f.value;
  j["values"] = values;
  j["metrics"] = metrics_json;
  return j;
}

void flattenMetrics(const json& v, const std::string& path, std::vector<std::pair<std::string, json>>& out) {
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
      flattenMetrics(*it, join(k), out);
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) flattenMetrics(v[i], join(std::to_string(i)), out);
  } else if (!v.is_string()) {
    out.emplace_back(path, v);
  }
}

Table rowsTable(const std::vector<TableRow>& rows, const std::vector<std::string>& grid_keys) {
  return buildTable(rows, grid_keys, rows.empty() ? TableRow{} : rows.front());
}

Table realizationsTable(const StudyResult& r) {
  std::vector<TableRow> rows;
  for (const auto& i : r.included) rows.push_back(includedRow(i, r.settings));
  // The identity columns even without a row: those of the walk of an empty realization.
  return buildTable(rows, r.grid_keys, includedRow(IncludedRealization{}, r.settings));
}

Table pointsTable(const StudyResult& r) {
  std::vector<TableRow> rows;
  for (const auto& p : r.points) rows.push_back(pointRow(p, r.included));
  return buildTable(rows, r.grid_keys, pointRow(PointResult{}, r.included));
}

namespace {

//! The group's values as cells under the keys `keys` (every group's keys, sorted).
void groupCells(const json& fixed, const std::vector<std::string>& keys, std::vector<std::string>& row) {
  for (const auto& k : keys) row.push_back(fixed.is_object() && fixed.contains(k) ? cellText(fixed[k]) : "");
}

template <class Entries>
std::vector<std::string> groupKeys(const Entries& entries) {
  std::set<std::string> keys;
  for (const auto& e : entries)
    if (e.fixed.is_object())
      for (auto it = e.fixed.begin(); it != e.fixed.end(); ++it) keys.insert(it.key());
  return {keys.begin(), keys.end()};
}

std::string numberCell(double v) { return std::isfinite(v) ? json(v).dump() : ""; }

//! An estimate's value and interval ends, as report.json has them (InputSensitivity.cpp).
void estimateCells(const Estimate* e, std::vector<std::string>& row) {
  row.push_back(e ? json(e->value).dump() : "");
  row.push_back(e && e->ci ? json(e->ci->lo).dump() : "");
  row.push_back(e && e->ci ? json(e->ci->hi).dump() : "");
}

}  // namespace

Table profilesTable(const StudyResult& r) {
  Table t;
  t.header = {"point_id"};
  t.header.insert(t.header.end(), r.grid_keys.begin(), r.grid_keys.end());
  for (const char* c : {"velocity", "profile", "z_lo", "z_hi", "coordinate", "n", "mean", "t_ci.lo", "t_ci.hi"})
    t.header.push_back(c);
  for (const auto& p : r.points) {
    if (!p.profiles) continue;
    const PointProfiles& q = *p.profiles;
    auto row = [&](const char* profile, const std::string& zlo, const std::string& zhi, const std::string& coord,
                   const Summary& s) {
      std::vector<std::string> c = {p.point_id};
      for (const auto& k : r.grid_keys) c.push_back(p.values.contains(k) ? cellText(p.values[k]) : "");
      c.push_back(numberCell(p.velocity));
      c.push_back(profile);
      c.push_back(zlo);
      c.push_back(zhi);
      c.push_back(coord);
      c.push_back(std::to_string(s.n));
      c.push_back(s.n ? numberCell(s.mean) : "");
      c.push_back(s.t_ci ? numberCell(s.t_ci->lo) : "");
      c.push_back(s.t_ci ? numberCell(s.t_ci->hi) : "");
      t.rows.push_back(std::move(c));
    };
    for (int iz = 0; iz < q.nz; ++iz) row("axial_solid_fraction", "", "", numberCell(q.z(iz)), q.c_z.values[iz]);
    for (int iz = 0; iz < q.nz; ++iz) row("axial_pressure_gradient", "", "", numberCell(q.z(iz)), q.dpdz_z.values[iz]);
    for (std::size_t b = 0; b < q.band_rows.size(); ++b) {
      const std::string lo = numberCell(q.band_rows[b].first * q.height / q.nz),
                        hi = numberCell(q.band_rows[b].second * q.height / q.nz);
      for (int iy = 0; iy < q.ny; ++iy) row("lateral_solid_fraction", lo, hi, numberCell(q.yOverW(iy)), q.c_y[b].values[iy]);
      for (int iy = 0; iy < q.ny; ++iy)
        row("lateral_particle_velocity_z", lo, hi, numberCell(q.yOverW(iy)), q.vz_y[b].values[iy]);
      for (int iy = 0; iy < q.ny; ++iy) row("lateral_solids_flux", lo, hi, numberCell(q.yOverW(iy)), q.flux_y[b].values[iy]);
    }
    row("slip_velocity", "", "", "", q.slip);
    row("region_pressure_gradient", "", "", "", q.dpdz_region);
    row("region_suspended_weight", "", "", "", q.weight_region);
  }
  return t;
}

Table sensitivityTable(const std::vector<InputSensitivity>& all) {
  Table t;
  if (all.empty()) return t;
  const auto keys = groupKeys(all);
  t.header = keys;
  for (const char* c : {"output", "factor", "rows_used", "rows_planned", "first", "first.lo", "first.hi", "total",
                        "total.lo", "total.hi", "why_not"})
    t.header.push_back(c);
  for (const auto& e : all) {
    auto row = [&](const std::string& factor, const Estimate* first, const Estimate* total) {
      std::vector<std::string> r;
      groupCells(e.fixed, keys, r);
      r.push_back(e.output);
      r.push_back(factor);
      r.push_back(std::to_string(e.rows_used));
      r.push_back(std::to_string(e.rows_planned));
      estimateCells(first, r);
      estimateCells(total, r);
      r.push_back(e.why_not);
      t.rows.push_back(r);
    };
    if (!e.indices) {
      row("", nullptr, nullptr);
      continue;
    }
    // The inputs by key, each with its place in the design.
    std::map<std::string, std::size_t> byKey;
    for (std::size_t i = 0; i < e.inputs.size() && i < e.indices->first.size(); ++i) byKey.emplace(e.inputs[i], i);
    for (const auto& [key, i] : byKey) row(key, &e.indices->first[i], i < e.indices->total.size() ? &e.indices->total[i] : nullptr);
    row("seed", &e.indices->seed_share, nullptr);
  }
  return t;
}

Table ulSamplesTable(const std::vector<UlUnderInputs>& all) {
  Table t;
  if (all.empty()) return t;
  const auto keys = groupKeys(all);
  std::set<std::string> inputSet;
  for (const auto& e : all) inputSet.insert(e.inputs.begin(), e.inputs.end());
  const std::vector<std::string> inputs(inputSet.begin(), inputSet.end());
  t.header = keys;
  t.header.push_back("run");
  t.header.insert(t.header.end(), inputs.begin(), inputs.end());
  for (const char* c : {"velocities", "velocities_planned", "realizations", "set.lo", "set.hi", "interpolated"})
    t.header.push_back(c);
  for (const auto& e : all)
    for (const auto& s : e.samples) {
      std::vector<std::string> r;
      groupCells(e.fixed, keys, r);
      r.push_back(std::to_string(s.run));
      for (const auto& k : inputs) {
        auto it = std::find(e.inputs.begin(), e.inputs.end(), k);
        const std::size_t i = static_cast<std::size_t>(it - e.inputs.begin());
        r.push_back(it != e.inputs.end() && i < s.x.size() ? numberCell(s.x[i]) : "");
      }
      r.push_back(std::to_string(s.velocities));
      r.push_back(std::to_string(s.velocities_planned));
      r.push_back(std::to_string(s.realizations));
      r.push_back(numberCell(s.lo));
      r.push_back(numberCell(s.hi));
      r.push_back(s.interpolated ? json(*s.interpolated).dump() : "");
      t.rows.push_back(r);
    }
  return t;
}

void writeTables(const StudyResult& r, const fs::path& dir) {
  // Every table is built before anything is written.
  std::vector<std::pair<std::string, std::string>> files = {{"realizations.csv", tableText(realizationsTable(r))},
                                                            {"points.csv", tableText(pointsTable(r))}};
  std::vector<std::string> stale;  // a table an earlier report wrote that this one has no data for
  if (std::any_of(r.points.begin(), r.points.end(), [](const PointResult& p) { return p.profiles.has_value(); }))
    files.push_back({"profiles.csv", tableText(profilesTable(r))});
  else stale.push_back("profiles.csv");
  if (!r.input_sensitivity.empty()) files.push_back({"input_sensitivity.csv", tableText(sensitivityTable(r.input_sensitivity))});
  else stale.push_back("input_sensitivity.csv");
  if (!r.ul_under_inputs.empty()) files.push_back({"ul_samples.csv", tableText(ulSamplesTable(r.ul_under_inputs))});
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
