//! The command line of `riser analyze` (docs/ANALYSIS.md): options parsed here, the command in
//! analysis/Analyze.cpp.
#include "app/cli.hpp"

#include <CLI/CLI.hpp>

#include "analysis/Analyze.hpp"

namespace riser::app {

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
  return analysis::analyzeCommand(specPath, resultsDir, quiet);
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
