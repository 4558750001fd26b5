#pragma once
//! What the report's field plots need from the realization files, read once before anything is
//! drawn: the snapshots, the time sequence and the close-up (with its cluster search). The plots
//! (analysis/ReportPlots.hpp) and the sections only read this; a report without realization files
//! (a test, or a study whose files are gone) is this struct left empty.
#include <optional>
#include <string>
#include <vector>

#include "analysis/Clusters.hpp"
#include "analysis/Study.hpp"

namespace riser::analysis {

//! Solid-fraction frames side by side (the paper's Figs. 2 and 3).
struct FramePanels {
  std::vector<std::vector<double>> frames;  //!< [z, y] per panel
  std::vector<std::string> titles;
  std::size_t geometry = 0;  //!< index into StudyResult::included whose grid the frames have
};

//! The last developed snapshot of each point's representative, fastest first.
struct SnapshotData {
  FramePanels panels;
};

//! The representative of the most unstable point: its last snapshots, sequence_interval apart.
struct SequenceData {
  std::size_t point = 0, included = 0;  //!< indices into StudyResult::points / included
  std::vector<double> times;
  FramePanels panels;
};

//! The largest V-shaped cluster among the representatives, with the fields around it.
struct CloseUpData {
  std::size_t included = 0;
  double time = 0;
  Cluster cluster;
  std::vector<double> c, gas_uy, gas_uz, particle_vy, particle_vz;  //!< particle_vy empty in older files
};

struct FigureInputs {
  std::optional<SnapshotData> snapshots;
  std::optional<SequenceData> sequence;
  std::optional<CloseUpData> closeup;
  std::vector<std::string> notes;  //!< what could not be read or shown, in the report's order
};

//! Reads the frames the plots show from the realization files under `studyDir`; what cannot be read
//! becomes a note. Never throws for a bad file.
FigureInputs readFigureInputs(const StudyResult& r, const std::string& studyDir);

}  // namespace riser::analysis
