#include "analysis/ReportFigures.hpp"

#include <algorithm>
#include <filesystem>

#include "analysis/ReportFormat.hpp"
#include "core/io/DatasetNames.hpp"
#include "core/io/H5.hpp"

namespace riser::analysis {

namespace fs = std::filesystem;
namespace names = io::names;

namespace {

class FileReader {
 public:
  FileReader(const StudyResult& r, const std::string& studyDir) : r_(r), studyDir_(studyDir) {}

  std::string path(const IncludedRealization& inc) const { return (fs::path(studyDir_) / inc.entry.path).string(); }

  //! Frames `which` of one realization (and their times); empty on failure with *err set.
  std::vector<std::vector<double>> frames(const IncludedRealization& inc, const std::vector<std::size_t>& which,
                                          std::vector<double>* times, std::string* err) const {
    std::vector<std::vector<double>> out;
    try {
      h5::File f = h5::File::openRead(path(inc));
      auto t = f.readDoubles(names::kFieldTime);
      for (std::size_t k : which) {
        out.push_back(f.readFrame(names::kSolidFraction, k));
        if (times) times->push_back(t.at(k));
      }
    } catch (const std::exception& e) {
      *err = e.what();
      out.clear();
    }
    return out;
  }

  //! The snapshot times of one realization; empty on failure with *err set.
  std::vector<double> times(const IncludedRealization& inc, std::string* err) const {
    try {
      return h5::File::openRead(path(inc)).readDoubles(names::kFieldTime);
    } catch (const std::exception& e) {
      *err = e.what();
      return {};
    }
  }

  //! The snapshots at or after the developed window's start, of these snapshot times.
  std::vector<std::size_t> developedFrames(const std::vector<double>& t) const {
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] + 1e-12 >= r_.settings.developed.t_discard) idx.push_back(k);
    return idx;
  }

 private:
  const StudyResult& r_;
  std::string studyDir_;
};

// One realization per grid point (lowest seed index), its last snapshot, fastest first.
std::optional<SnapshotData> readSnapshots(const StudyResult& r, const FileReader& files,
                                          std::vector<std::string>& notes) {
  std::vector<std::size_t> order;
  for (std::size_t pi = 0; pi < r.points.size(); ++pi)
    if (r.points[pi].representative) order.push_back(pi);
  if (order.empty()) return std::nullopt;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return r.points[a].velocity > r.points[b].velocity; });
  SnapshotData s;
  const RealizationMetrics* geom = nullptr;
  for (std::size_t pi : order) {
    const std::size_t ii = *r.points[pi].representative;
    const auto& inc = r.included[ii];
    if (geom && (inc.metrics.ny != geom->ny || inc.metrics.nz != geom->nz || inc.metrics.width != geom->width ||
                 inc.metrics.height != geom->height)) {
      notes.push_back("snapshots: point " + valuesLabel(r.points[pi].values) + " has a different grid; not shown");
      continue;
    }
    std::string err;
    std::vector<double> t;
    auto f = files.frames(inc, {static_cast<std::size_t>(inc.metrics.frames_total - 1)}, &t, &err);
    if (f.empty()) {
      notes.push_back("snapshots: cannot read " + inc.entry.path + ": " + err);
      continue;
    }
    if (!geom) s.panels.geometry = ii;
    geom = &inc.metrics;
    s.panels.frames.push_back(f[0]);
    s.panels.titles.push_back(valuesLabel(r.points[pi].values) + "\\nt=" + num(t[0], 3) + " s" +
                              (inc.developed ? "" : "\\n(not developed)"));
  }
  if (s.panels.frames.empty()) return std::nullopt;
  return s;
}

// The most unstable point (largest mean order parameter): its representative's last snapshots.
std::optional<SequenceData> readSequence(const StudyResult& r, const FileReader& files,
                                         std::vector<std::string>& notes) {
  std::optional<std::size_t> best;
  double bestRms = -1;
  for (std::size_t pi = 0; pi < r.points.size(); ++pi) {
    if (!r.points[pi].representative) continue;
    double v = r.points[pi].metrics[0].s.mean;
    if (v > bestRms) {
      bestRms = v;
      best = pi;
    }
  }
  if (!best) return std::nullopt;
  SequenceData s;
  s.point = *best;
  s.included = *r.points[*best].representative;
  const auto& inc = r.included[s.included];
  std::string err;
  const std::vector<double> allT = files.times(inc, &err);
  const auto idx = files.developedFrames(allT);
  if (idx.empty()) {
    notes.push_back("sequence: cannot read " + inc.entry.path + ": " + err);
    return std::nullopt;
  }
  // Backward from the last developed snapshot, frames at least sequence_interval apart, so that
  // growth, coalescence and clusters sliding down a wall have time to show.
  std::vector<std::size_t> which;
  for (auto it = idx.rbegin(); it != idx.rend() && which.size() < static_cast<std::size_t>(r.settings.sequence_frames);
       ++it)
    if (which.empty() || allT.at(which.back()) - allT.at(*it) >= r.settings.sequence_interval - 1e-9) which.push_back(*it);
  std::reverse(which.begin(), which.end());
  s.panels.frames = files.frames(inc, which, &s.times, &err);
  if (s.panels.frames.empty()) {
    notes.push_back("sequence: cannot read " + inc.entry.path + ": " + err);
    return std::nullopt;
  }
  for (double v : s.times) s.panels.titles.push_back("t=" + num(v, 4) + " s");
  s.panels.geometry = s.included;
  return s;
}

// The largest V-shaped cluster among the points' representatives (a cluster search over their
// developed frames) and the velocity fields of its frame.
std::optional<CloseUpData> readCloseUp(const StudyResult& r, const FileReader& files, const std::string& studyDir,
                                       std::vector<std::string>& notes) {
  double bestSolids = 0;
  std::size_t bestInc = 0, bestFrame = 0;
  Cluster bestCluster;
  bool found = false;
  for (const auto& p : r.points) {
    if (!p.representative) continue;
    const auto& inc = r.included[*p.representative];
    if (inc.metrics.clusters.v_shaped == 0) continue;
    std::string err;
    auto idx = files.developedFrames(files.times(inc, &err));
    auto fr = files.frames(inc, idx, nullptr, &err);
    FieldGrid g{inc.metrics.ny, inc.metrics.nz, inc.metrics.width, inc.metrics.height};
    for (std::size_t k = 0; k < fr.size(); ++k)
      for (const auto& c : findClusters(fr[k], g, inc.metrics.row_begin, inc.metrics.row_end,
                                        inc.metrics.clusters.threshold, r.settings.cluster))
        if (c.kind == ClusterKind::VShaped && c.solids > bestSolids) {
          bestSolids = c.solids, bestInc = *p.representative, bestFrame = idx[k], bestCluster = c;
          found = true;
        }
  }
  if (!found) {
    notes.push_back("close-up: no V-shaped cluster in the points' representative realizations");
    return std::nullopt;
  }
  CloseUpData d;
  d.included = bestInc;
  d.cluster = bestCluster;
  try {
    h5::File f = h5::File::openRead((fs::path(studyDir) / r.included[bestInc].entry.path).string());
    d.c = f.readFrame(names::kSolidFraction, bestFrame);
    d.gas_uy = f.readFrame(names::kGasVelocityY, bestFrame);
    d.gas_uz = f.readFrame(names::kGasVelocityZ, bestFrame);
    d.particle_vz = f.readFrame(names::kParticleVelocityZ, bestFrame);
    // Files written before the cross-stream particle velocity was recorded lack it (docs/OUTPUT.md); then only
    // the axial component is drawn.
    if (f.exists(names::kParticleVelocityY)) d.particle_vy = f.readFrame(names::kParticleVelocityY, bestFrame);
    d.time = f.readDoubles(names::kFieldTime).at(bestFrame);
  } catch (const std::exception& e) {
    notes.push_back(std::string("close-up: cannot read the velocity fields: ") + e.what());
    return std::nullopt;
  }
  return d;
}

}  // namespace

FigureInputs readFigureInputs(const StudyResult& r, const std::string& studyDir) {
  FigureInputs in;
  if (r.counts.included == 0) return in;
  FileReader files(r, studyDir);
  in.snapshots = readSnapshots(r, files, in.notes);
  in.sequence = readSequence(r, files, in.notes);
  in.closeup = readCloseUp(r, files, studyDir, in.notes);
  return in;
}

}  // namespace riser::analysis
