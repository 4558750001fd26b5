#include "analysis/Analyze.hpp"

#include "analysis/ThresholdTable.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"
#include "core/util/TextFile.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace fs = std::filesystem;

json readJsonFile(const fs::path& p, const std::string& what) {
  // A regular file of at most 16 MiB (core/util/TextFile.hpp): never a device or FIFO read forever.
  // Malformed text, 1e999 (hardening finding) and a key given twice are refused naming the file.
  return parseUserJson<json>(readTextFile(p.string(), what), p.string());
}

namespace {

std::string fmtU(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

std::string ucLine(const GroupResult& g, const CriticalVelocity& c) {
  std::string where = " (";
  if (g.fixed.empty()) where += "all points";
  for (auto it = g.fixed.begin(); it != g.fixed.end(); ++it)
    where += (it == g.fixed.begin() ? "" : ", ") + it.key() + "=" + it->dump();
  where += "): ";
  const std::string who = (c.method == Estimator::Level ? "U_L" : c.method == Estimator::Logistic ? "U_50" : "onset") + where;
  if (c.method == Estimator::Onset)
    return who + (c.breakpoint ? "breakpoint " + fmtU(*c.breakpoint) + " m/s on this design (descriptive, no interval)"
                               : "no fit (" + c.decision + ")");
  if (!c.supported) return who + "none (" + c.decision + ")";
  if (c.bracket_lo && c.bracket_hi)
    return who + "between " + fmtU(*c.bracket_lo) + " and " + fmtU(*c.bracket_hi) + " m/s (bracket of the grid)";
  const std::string lo = c.ci_lo ? fmtU(*c.ci_lo) : std::string("below range"),
                    hi = c.ci_hi ? fmtU(*c.ci_hi) : std::string("above range");
  if (c.method == Estimator::Level)
    return who + (c.ci_lo && c.ci_hi ? "between " + lo + " and " + hi + " m/s" : "set [" + lo + ", " + hi + "] m/s") +
           (c.estimate ? " (" + fmtU(*c.estimate) + " interpolated)" : std::string());
  return who + (c.estimate ? fmtU(*c.estimate) + " m/s" : std::string("-")) + ", interval [" + lo + ", " + hi + "]";
}


AnalysisSettings studySettings(const layout::StudyIndex& index, const std::string& index_origin, const json& spec,
                               const std::string& spec_origin) {
  std::string aOrigin = index_origin, dOrigin = index_origin;
  json analysis = index.analysis;
  if (spec.contains("analysis")) {
    analysis = spec["analysis"];
    aOrigin = spec_origin;
  }
  json developed = index.developed;
  if (developed.is_null()) {
    developed = spec.value("developed", json(nullptr));
    dOrigin = spec_origin;
  }
  AnalysisSettings settings = parseSettings(json(nullptr), developed, dOrigin);
  AnalysisSettings a = parseSettings(analysis, json(nullptr), aOrigin);
  a.developed = settings.developed;
  return a;
}

int thresholdCommand(const std::string& specPath, const std::string& tablePath, const std::string& outDir) {
  try {
    json spec = readJsonFile(specPath, "study spec");
    if (!spec.is_object()) throw SceneError(specPath + ": expected a JSON object");
    AnalysisSettings a = studySettings(layout::StudyIndex{}, specPath, spec, specPath);
    auto rows = readRealizationsTable(tablePath, a.velocity_key);
    auto groups = thresholdsFromTable(rows, a);
    fs::path dir = outDir.empty() ? fs::path(tablePath).parent_path() : fs::path(outDir);
    if (dir.empty()) dir = ".";
    writeThresholdReport(groups, a, fs::path(tablePath).filename().string() + " (" + specPath + ")", dir);
    for (const auto& g : groups) {
      GroupResult gr{g.fixed, {}, g.uc, {}};
      for (const auto& c : g.uc) std::cout << ucLine(gr, c) << "\n";
    }
    std::cout << (dir / "threshold.md").string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    return reportCommandError("riser threshold", e);
  }
}

}  // namespace riser::analysis
