#pragma once
//! The report of one study: report.json (every number), report.md, report.html and the PNG plots
//! (gnuplot) beside them in results/<name>/report/. In four steps, each from data: the frames the
//! plots show are read (analysis/ReportFigures.hpp), the plots drawn from them
//! (analysis/ReportPlots.hpp), the sections built as blocks (analysis/ReportSections.hpp), and the
//! blocks rendered as markdown and HTML (analysis/ReportDoc.hpp).
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/ReportDoc.hpp"
#include "analysis/ReportFigures.hpp"
#include "analysis/ReportPlots.hpp"
#include "analysis/Study.hpp"

namespace riser::analysis {

struct ReportOutcome {
  std::string dir;
  int plots_made = 0, plots_failed = 0;
  bool gnuplot = false;
};

//! A section a layer above adds to the report (an adaptive design's history: adaptive/DesignReport.hpp):
//! its blocks go after the study's own sections and before the plots, its charts after the study's
//! plots, and `json` under `json_key` in report.json.
struct ReportExtra {
  std::string json_key;
  nlohmann::json json;
  std::vector<Block> blocks;
  std::vector<RangeChart> charts;
};

//! The whole document from what is already computed: the study, the plots tried, their notes.
ReportDocument reportDocument(const StudyResult& study, const Gnuplot& gp, const std::vector<Figure>& figures,
                              const std::vector<std::string>& plotNotes, const std::vector<ReportExtra>& extras = {});

//! Writes the report files from `inputs` (no realization file is opened); throws riser::IoError when
//! a report file cannot be written. A plot that cannot be made is listed in the report with the
//! reason; it does not fail the report.
ReportOutcome writeReport(const StudyResult& study, const FigureInputs& inputs, const std::string& studyDir,
                          std::ostream& log, const std::vector<ReportExtra>& extras = {});
//! The same after reading the frames the plots show from the study's realization files.
ReportOutcome writeReport(const StudyResult& study, const std::string& studyDir, std::ostream& log,
                          const std::vector<ReportExtra>& extras = {});

}  // namespace riser::analysis
