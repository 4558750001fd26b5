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

}  // namespace riser::app
