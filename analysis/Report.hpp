#pragma once
//! The report of one study: report.json (every number), report.md, report.html and the PNG plots
//! (gnuplot) beside them in results/<name>/report/.
#include <ostream>
#include <string>

#include "analysis/Study.hpp"

namespace riser::analysis {

struct ReportOutcome {
  std::string dir;
  int plots_made = 0, plots_failed = 0;
  bool gnuplot = false;
};

//! Writes the report files; throws riser::IoError when a report file cannot be written. A plot
//! that cannot be made is listed in the report with the reason; it does not fail the report.
ReportOutcome writeReport(const StudyResult& study, const std::string& studyDir, std::ostream& log);

}  // namespace riser::analysis
