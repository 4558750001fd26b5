#pragma once
//! `riser analyze SPEC.json [--results DIR]`: reads the spec for its `name` (and `analysis` /
//! `developed` when index.json lacks them), then DIR/<name>/index.json and the realization files,
//! and writes DIR/<name>/report/{report.md, report.html, report.json, *.png}.
//! Exit status: 0 ok, 1 runtime fault, 2 bad input (the message names the file or JSON path).

namespace riser::analysis {

//! argv[0] is "analyze". Messages go to stderr, progress to stderr, the report path to stdout.
int analyzeMain(int argc, char** argv);

}  // namespace riser::analysis
