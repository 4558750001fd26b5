#pragma once
//! The command-line layer: every `riser <command>` option is parsed in app/, which calls the
//! libraries (core, ensemble, analysis, adaptive); none of them parses a command line.
#include <CLI/CLI.hpp>

#include "ensemble/Study.hpp"

namespace riser::app {

//! CLI11 parse failures are bad input: exit 2 (help and version requests exit 0).
inline int cliExit(CLI::App& app, const CLI::ParseError& e) {
  const int code = app.exit(e);
  return code == 0 ? 0 : 2;
}

//! `riser study ...` (app/study.cpp); argv[0] is "study".
int studyMain(int argc, char** argv, const ensemble::AdaptiveCommands& adaptive);
//! `riser analyze ...` (app/analyze.cpp); argv[0] is "analyze".
int analyzeMain(int argc, char** argv);
int thresholdMain(int argc, char** argv);
//! `riser bench ...` (app/bench.cpp); argv[0] is "bench".
int benchMain(int argc, char** argv);

}  // namespace riser::app
