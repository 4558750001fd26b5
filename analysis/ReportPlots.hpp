#pragma once
//! The report's plots: gnuplot data files and scripts from the study's results and the frames read
//! beforehand (analysis/ReportFigures.hpp), then gnuplot. Nothing here opens a realization file.
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/Gnuplot.hpp"
#include "analysis/ReportDoc.hpp"
#include "analysis/ReportFigures.hpp"
#include "analysis/Study.hpp"

namespace riser::analysis {

//! A range per x with a point inside it and an integer label: e.g. an adaptive design's U_c range
//! after each batch against the core-hours spent.
struct RangeChart {
  struct Row {
    double x = 0, mid = 0, lo = 0, hi = 0;
    long long label = 0;
  };
  std::string name, caption, xlabel, ylabel, title, series;
  std::vector<Row> rows;
};

class Plotter {
 public:
  //! Plots go to `dir`, their data and scripts to dir/plot-data.
  Plotter(const StudyResult& r, const std::filesystem::path& dir);
  const Gnuplot& gnuplot() const { return gp_; }
  //! Every plot tried so far, made or not, in order.
  const std::vector<Figure>& figures() const { return figures_; }

  //! The order parameter (raw: the relative RMS with its sampling floor) against U, one group.
  void orderVsU(std::size_t gi, bool raw);
  //! U_L and U_50 of each group against the one numeric key that tells the groups apart.
  void ucVsGroupKey();
  void unstableFraction(std::size_t gi);
  //! Cluster size and position histograms per grid point.
  void histograms();
  //! The riser profiles per group (ReportProfiles.cpp): axial against height, lateral against y/W.
  void profiles();
  //! The order parameter against the filter box per point (ReportFilter.cpp).
  void filterSpectrum();
  void snapshots(const SnapshotData& s);
  void sequence(const SequenceData& s);
  void closeUp(const CloseUpData& c);
  void rangeChart(const RangeChart& c);
  //! Uncertain inputs (ReportUncertainPlots.cpp): entry `si` of input_sensitivity as index bars with
  //! intervals, and its output against each input with the seeds' spread; the CDF of one output, a
  //! curve per group; U_L per input sample of entry `qi` of ul_under_inputs.
  void sobolBars(std::size_t si);
  void inputScatter(std::size_t si);
  void outputCdf(const std::string& output);
  void ulSamples(std::size_t qi);

 private:
  //! One group's filter spectrum plot, filter_spectrum<tag>.png (ReportFilter.cpp).
  void filterSpectrumPlot(const std::string& tag, const std::string& group, const std::vector<std::size_t>& idx);
  //! Writes the script (first line of `body`: the terminal size) and runs gnuplot.
  void run(const std::string& name, const std::string& caption, const std::string& body);
  std::string ucBands(const GroupResult& g) const;
  std::string ucLegend(const GroupResult& g) const;
  std::string panels(const FramePanels& p, const std::string& prefix, const std::string& title) const;

  const StudyResult& r_;
  std::filesystem::path dir_, data_;
  Gnuplot gp_;
  std::vector<Figure> figures_;
};

}  // namespace riser::analysis
