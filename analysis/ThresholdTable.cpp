#include "analysis/ThresholdTable.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "analysis/ReportDoc.hpp"
#include "analysis/ReportFormat.hpp"
#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"
#include "core/util/TextFile.hpp"

namespace riser::analysis {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

//! RFC 4180 records: quoted fields may hold commas, doubled quotes and line breaks.
std::vector<std::vector<std::string>> parseCsv(const std::string& text, const std::string& origin) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"') {
      if (!field.empty()) throw SceneError(origin + ":" + std::to_string(line) + ": a quote inside an unquoted field");
      quoted = any = true;
    } else if (c == ',') {
      row.push_back(field), field.clear(), any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) row.push_back(field), rows.push_back(row);
      row.clear(), field.clear(), any = false;
      ++line;
    } else {
      field += c, any = true;
    }
  }
  if (quoted) throw SceneError(origin + ": a quoted field is not closed");
  if (any || !field.empty()) row.push_back(field), rows.push_back(row);
  return rows;
}

double number(const std::string& s, const std::string& where) {
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw SceneError(where + ": expected a finite number, got '" + s + "'");
  return v;
}

std::string label(const json& fixed) {
  if (fixed.empty()) return "all points";
  std::string s;
  for (auto it = fixed.begin(); it != fixed.end(); ++it) s += (s.empty() ? "" : ", ") + it.key() + " = " + it->dump();
  return s;
}

std::string rangeText(const CriticalVelocity& c) {
  if (c.method == Estimator::Onset || !c.supported) return "none";
  return ciUc(c);
}

void writeWhole(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary);
    o << text;
    if (!o) throw IoError(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path.string() + ": cannot rename from .tmp");
  }
}

}  // namespace

std::vector<TableRealization> readRealizationsTable(const fs::path& csv, const std::string& velocity_key) {
  const std::string origin = csv.string();
  auto rows = parseCsv(readTextFile(origin, "realizations table"), origin);
  if (rows.empty()) throw SceneError(origin + ": empty (expected a header line)");
  const auto& h = rows.front();
  auto col = [&](const std::string& name) -> std::size_t {
    for (std::size_t i = 0; i < h.size(); ++i)
      if (h[i] == name) return i;
    throw SceneError(origin + ":1: no column '" + name + "' (expected the header of realizations.csv, docs/TABLES.md)");
  };
  const std::size_t cSeed = col("seed"), cU = col("velocity"), cY = col("order_parameter"), cDev = col("developed"),
                    cPoint = col("point_id");
  // Written since outcomes exist (docs/TABLES.md); an older table has neither.
  auto optCol = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < h.size(); ++i)
      if (h[i] == name) return i;
    return std::nullopt;
  };
  const auto cOutcome = optCol("outcome"), cTend = optCol("t_end");
  if (cU <= cSeed) throw SceneError(origin + ":1: 'velocity' must follow 'seed' (the grid values lie between them)");
  std::vector<TableRealization> out;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    const std::string where = origin + ":" + std::to_string(r + 1);
    if (row.size() != h.size())
      throw SceneError(where + ": " + std::to_string(row.size()) + " fields, the header has " + std::to_string(h.size()));
    TableRealization t;
    t.point_id = row[cPoint];
    t.fixed = json::object();
    for (std::size_t c = cSeed + 1; c < cU; ++c) {
      if (h[c] == velocity_key) continue;
      // A grid value is a number or a JSON text (an array, e.g. geometry.cells) or a plain string.
      json v = json::parse(row[c], nullptr, false);
      t.fixed[h[c]] = v.is_discarded() ? json(row[c]) : v;
    }
    t.developed = row[cDev] == "true";
    if (row[cDev] != "true" && row[cDev] != "false")
      throw SceneError(where + ": column 'developed': expected true or false, got '" + row[cDev] + "'");
    if (cOutcome) {
      auto o = outcomeFromString(row[*cOutcome]);
      if (!o)
        throw SceneError(where + ": column 'outcome': expected developed, dense, unresolved or failed, got '" +
                         row[*cOutcome] + "'");
      t.outcome = *o;
      if ((t.outcome == Outcome::Developed) != t.developed)
        throw SceneError(where + ": column 'outcome' is '" + row[*cOutcome] + "' but 'developed' is " + row[cDev]);
    } else {
      t.outcome = t.developed ? Outcome::Developed : Outcome::Failed;
    }
    if (cTend && !row[*cTend].empty()) t.t_end = number(row[*cTend], where + ": column 't_end'");
    if (row[cU].empty()) continue;  // the velocity is not a grid key of this study
    t.u = number(row[cU], where + ": column 'velocity'");
    if (t.developed) t.y = number(row[cY], where + ": column 'order_parameter'");
    else if (!row[cY].empty()) t.y = number(row[cY], where + ": column 'order_parameter'");
    else t.y = std::nan("");
    out.push_back(std::move(t));
  }
  if (out.empty())
    throw SceneError(origin + ": no row has a velocity ('" + velocity_key + "' is not a grid key of this study): "
                     "there is no critical velocity to recompute");
  return out;
}

std::vector<TableGroup> thresholdsFromTable(const std::vector<TableRealization>& rows, const AnalysisSettings& s) {
  std::vector<TableGroup> groups;
  std::map<std::string, std::size_t> at;
  struct Data {
    std::vector<double> u, y;
    std::vector<int> stratum;
    std::vector<Outcome> outcome;
    std::map<std::string, int> points;
  };
  std::vector<Data> data;
  for (const auto& r : rows) {
    const std::string key = r.fixed.dump();
    if (!at.count(key)) {
      at[key] = groups.size();
      TableGroup g;
      g.fixed = r.fixed;
      groups.push_back(std::move(g));
      data.emplace_back();
    }
    auto gi = at[key];
    if (!r.developed) {
      ++groups[gi].undeveloped;
      if (r.outcome == Outcome::Dense) ++groups[gi].dense;
      if (r.outcome == Outcome::Unresolved) ++groups[gi].unresolved;
      if (r.outcome == Outcome::Failed) continue;
    } else {
      ++groups[gi].developed;
    }
    auto& d = data[gi];
    auto [it, fresh] = d.points.emplace(r.point_id, static_cast<int>(d.points.size()));
    d.u.push_back(r.u);
    d.y.push_back(r.y);
    d.stratum.push_back(it->second);
    d.outcome.push_back(r.outcome);
  }
  for (std::size_t gi = 0; gi < groups.size(); ++gi)
    groups[gi].uc =
        criticalVelocities(data[gi].u, data[gi].y, data[gi].stratum, s, s.unstable, gi, data[gi].outcome);
  return groups;
}

void writeThresholdReport(const std::vector<TableGroup>& groups, const AnalysisSettings& s, const std::string& source,
                          const fs::path& dir) {
  json j = {{"source", source},
            {"order_parameter", s.unstable.metric},
            {"level", s.unstable.threshold},
            {"confidence", s.confidence},
            {"groups", json::array()}};
  std::ostringstream m;
  m << "# Critical velocity from " << source << "\n\n"
    << "Recomputed from the table's realizations (`riser threshold`, docs/ANALYSIS.md). Order parameter "
    << "`" << s.unstable.metric << "`, level L = " << num(s.unstable.threshold) << ", " << num(100 * s.confidence)
    << " % sets and intervals. Every run is an outcome: developed (its order parameter), dense (still choking or "
       "accumulating at its end: above L), unresolved (counted aside), failed (left out); a table without the "
       "`outcome` column counts its developed rows only.\n\n"
    << "- **U_L**: where P(order parameter > L) = 1/2, the median's crossing of L. Its set: exact sign tests in two "
       "fixed sequences, valid for any distribution of the seeds; whole grid gaps; the point is the antitonic "
       "median fit's crossing.\n"
    << "- **U_50**: a second estimator of the same number (Firth logistic of P(y > L); a bracket of the grid under "
       "separation): where the two disagree, one's assumption has failed.\n"
    << "- **onset**: the breakpoint of a broken-stick fit on this design: descriptive, no interval.\n\n"
    << "| group | developed (dense, unresolved, other) | U_L set [m/s] | U_L interpolated | magnitude set [m/s] | "
       "U_50 [m/s] | U_50 range | onset breakpoint (residual df) |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups) {
    json gj = {{"fixed", g.fixed},          {"developed", g.developed},   {"undeveloped", g.undeveloped},
               {"dense", g.dense},          {"unresolved", g.unresolved}, {"critical_velocity", json::array()}};
    for (const auto& c : g.uc) gj["critical_velocity"].push_back(c.toJson());
    j["groups"].push_back(gj);
    const auto &lv = g.uc[kUcLevel], &lg = g.uc[kUcLogistic], &on = g.uc[kUcOnset];
    std::string magSet = "-";
    if (lv.crossing) {
      auto sideText = [](double v, const char* open) { return std::isfinite(v) ? num(v) : std::string(open); };
      magSet = "[";  // appended: GCC 12's -Wrestrict misfires on "[" + std::string&&
      magSet += sideText(lv.crossing->mag_lo, "below range");
      magSet += ", ";
      magSet += sideText(lv.crossing->mag_hi, "above range");
      magSet += "]";
    }
    m << "| " << label(g.fixed) << " | " << g.developed << " (" << g.dense << ", " << g.unresolved << ", "
      << g.undeveloped - g.dense - g.unresolved << ") | " << rangeText(lv) << " | "
      << (lv.crossing && lv.crossing->interpolated
              ? num(*lv.crossing->interpolated) + (lv.crossing->outside_set ? " (outside the set)" : "")
              : std::string("-"))
      << " | " << magSet << " | " << (lg.supported && lg.estimate ? num(*lg.estimate) : "-")
      << " | " << rangeText(lg) << " | "
      << (on.breakpoint ? num(*on.breakpoint) + " (" + on.fit["residual_df"].dump() + ")" : "-") << " |\n";
  }
  m << "\n";
  std::vector<GroupResult> gr;
  for (const auto& g : groups) gr.push_back({g.fixed, {}, g.uc, {}});
  const auto diffs = ucDifferences(gr);
  j["differences"] = toJson(diffs);
  if (!diffs.empty()) {
    m << "## Differences from " << label(groups.front().fixed) << "\n\n| group | estimand | difference [m/s] | range "
      << "[m/s] | how |\n|---|---|---|---|---|\n";
    for (const auto& d : diffs) {
      auto side = [](double v) { return std::isfinite(v) ? num(v, 3) : std::string("open"); };
      m << "| " << label(d.group) << " | " << (d.method == Estimator::Level ? "U_L" : "U_50") << " | "
        << (d.difference ? num(*d.difference, 3) + (d.method == Estimator::Level ? " (interpolated)" : "")
                         : std::string("-"))
        << " | ";
      if (d.range) m << "[" << side(d.range->lo) << ", " << side(d.range->hi) << "]";
      else m << "-";
      m << " | " << d.note << " |\n";
    }
    m << "\n";
  }
  for (const auto& g : groups) {
    m << "## " << label(g.fixed) << "\n\n";
    for (const auto& c : g.uc) m << "- " << toString(c.method) << ": " << c.decision << "\n";
    const auto& lc = g.uc[kUcLevel].crossing;
    // toMarkdown ends its table with the blank line that closes the group.
    if (lc) {
      LevelPointTable t = levelPointTable(*lc);
      m << "\n" << toMarkdown({"", {TableBlock{std::move(t.head), std::move(t.rows), {}}}});
    } else {
      m << "\n";
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
  writeWhole(dir / "threshold.json", j.dump(2) + "\n");
  writeWhole(dir / "threshold.md", m.str());
}

}  // namespace riser::analysis
