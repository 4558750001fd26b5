#pragma once
//! The command-line layer: every `riser <command>` option is parsed in app/, which calls the
//! libraries (core, ensemble, analysis, adaptive); none of them parses a command line.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "ensemble/Study.hpp"

namespace riser::app {

//! CLI11 parse failures are bad input: exit 2 (help and version requests exit 0).
//! Their message has the form of every command's errors (riser::reportCommandError): "riser run: ...".
inline int cliExit(CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: printed by CLI11
  std::fprintf(stderr, "%s: %s\nRun with --help for more information.\n", app.get_name().c_str(), e.what());
  return 2;
}

//! `riser study ...` (app/study.cpp); argv[0] is "study".
int studyMain(int argc, char** argv, const ensemble::AdaptiveCommands& adaptive);
//! `riser analyze ...` (app/analyze.cpp); argv[0] is "analyze".
int analyzeMain(int argc, char** argv);
int thresholdMain(int argc, char** argv);
//! `riser bench ...` (app/bench.cpp); argv[0] is "bench".
int benchMain(int argc, char** argv);

}  // namespace riser::app
