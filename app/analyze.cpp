//! `riser analyze` and `riser threshold` (docs/ANALYSIS.md). `riser analyze SPEC.json [--results
//! DIR]` reads the spec for its `name` (and `analysis` / `developed` when index.json lacks them),
//! then DIR/<name>/index.json, the realization files and an adaptive design's state, and writes
//! DIR/<name>/report/{report.md, report.html, report.json, *.csv, *.png}. The layers meet here: the
//! analysis of the files (analysis/), the design's history (adaptive/) as a section of the report.
#include "app/cli.hpp"

#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "adaptive/DesignReport.hpp"
#include "adaptive/DesignState.hpp"
#include "analysis/Analyze.hpp"
#include "analysis/Report.hpp"
#include "analysis/Study.hpp"
#include "core/util/Errors.hpp"
#include "ensemble/Spec.hpp"

namespace riser::app {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Messages and progress go to stderr (no progress when quiet), the headline and the report path to
// stdout. Exit status: 0 ok, 1 runtime fault, 2 bad input (the message names the file or JSON path).
int analyzeCommand(const std::string& specPath, const std::string& resultsDir, bool quiet) {
  std::ostream nullStream(nullptr);
  std::ostream& log = quiet ? nullStream : std::cerr;
  try {
    json spec = analysis::readJsonFile(specPath, "study spec");
    if (!spec.is_object()) throw SceneError(specPath + ": expected a JSON object");
    // The spec's own rule for the name (it is a directory under the results root).
    if (!spec.contains("name"))
      throw SceneError(specPath + ": /name: missing; expected the study name (letters, digits, '_', '-', '.')");
    if (auto problem = ensemble::studyNameProblem(spec["name"])) throw SceneError(specPath + ": /name: " + *problem);
    const std::string name = spec["name"].get<std::string>();
    fs::path studyDir = fs::path(resultsDir) / name;
    fs::path indexPath = studyDir / "index.json";
    if (!fs::exists(indexPath))
      throw SceneError(indexPath.string() + ": no study index (run `riser study plan/run " + specPath + "` first)");
    const layout::StudyIndex index = layout::readStudyIndex(indexPath.string());
    analysis::AnalysisSettings a = analysis::studySettings(index, indexPath.string(), spec, specPath);
    analysis::StudyResult result = analysis::analyzeStudy(studyDir.string(), index, a, log);
    // An adaptive design's history, from its state file (docs/ADAPTIVE.md), as a section of the report.
    std::vector<analysis::ReportExtra> extras;
    const fs::path designPath = studyDir / "design.json";
    if (fs::exists(designPath)) {
      try {
        extras.push_back(adaptive::designReport(adaptive::readDesignState(designPath.string())));
      } catch (const SceneError& e) {
        log << "warning: " << designPath.string() << ": unreadable (" << e.what() << ")\n";
      }
    }
    analysis::ReportOutcome out = analysis::writeReport(result, studyDir.string(), log, extras);
    // The headline in one line per group and method, then where the report is.
    for (const auto& g : result.groups)
      for (const auto& c : g.uc) std::cout << analysis::ucLine(g, c) << "\n";
    std::cout << (fs::path(out.dir) / "report.html").string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    return reportCommandError("riser analyze", e);
  }
}

}  // namespace

int analyzeMain(int argc, char** argv) {
  CLI::App app{"Analyse a study's realizations and write its report", "riser analyze"};
  std::string specPath, resultsDir = "results";
  bool quiet = false;
  app.add_option("spec", specPath, "study spec (JSON); only its name (and analysis/developed) are read")->required();
  app.add_option("--results", resultsDir, "results root directory (default: results)");
  app.add_flag("--quiet", quiet, "no progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  return analyzeCommand(specPath, resultsDir, quiet);
}

int thresholdMain(int argc, char** argv) {
  CLI::App app{"Recompute the critical velocity (U_L, U_50, onset) from a study's realizations.csv",
               "riser threshold"};
  std::string specPath, tablePath, outDir;
  app.add_option("spec", specPath, "study spec (JSON); its analysis block sets the level and confidence")->required();
  app.add_option("table", tablePath, "realizations.csv written by `riser analyze`")->required();
  app.add_option("--out", outDir, "directory for threshold.md and threshold.json (default: the table's)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  return analysis::thresholdCommand(specPath, tablePath, outDir);
}

}  // namespace riser::app
