//! computeMetrics: one realization's file -> its metrics (the layout of docs/OUTPUT.md). Their JSON
//! form and the per-file cache are MetricsCache.cpp.
#include "analysis/Metrics.hpp"

#include <cmath>
#include <sstream>

#include "core/io/DatasetNames.hpp"
#include "core/io/H5.hpp"
#include "analysis/Filter.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace names = io::names;

std::pair<int, int> developedRows(int nz, double height, const DevelopedRegion& d) {
  double dz = height / nz;
  int b = nz, e = 0;
  for (int iz = 0; iz < nz; ++iz) {
    double z = (iz + 0.5) * dz;
    if (z >= d.z_min && z <= d.z_max) {
      b = std::min(b, iz);
      e = std::max(e, iz + 1);
    }
  }
  if (e <= b) return {0, 0};
  return {b, e};
}

namespace {

int sizeBin(int cells) {
  int k = 0;
  while ((2 << k) <= cells && k < kSizeBins - 1) ++k;
  return k;
}

}  // namespace

RealizationMetrics computeMetrics(const std::string& path, const AnalysisSettings& settings) {
  h5::File f = h5::File::openRead(path);
  RealizationMetrics m;
  if (!f.hasAttribute("/", "status")) throw RealizationRejected(path + ": no 'status' attribute");
  std::string status = f.readStringAttribute("/", "status");
  if (status != "complete") throw RealizationRejected(path + ": status is '" + status + "', not 'complete'");
  if (!f.hasAttribute("/", "scene_hash")) throw RealizationRejected(path + ": no 'scene_hash' attribute");
  m.scene_hash = f.readStringAttribute("/", "scene_hash");
  m.seed = f.hasAttribute("/", "seed") ? f.readIntAttribute("/", "seed") : 0;

  // Mass balance over every series sample.
  auto injected = f.readInts(names::kInjected);
  auto inDomain = f.readInts(names::kParticlesInDomain);
  auto leftTop = f.readInts(names::kLeftTop);
  auto leftBottom = f.readInts(names::kLeftBottom);
  if (injected.size() != inDomain.size() || injected.size() != leftTop.size() || injected.size() != leftBottom.size())
    throw RealizationRejected(path + ": /series datasets have different lengths");
  m.mass.samples = static_cast<long long>(injected.size());
  for (std::size_t i = 0; i < injected.size(); ++i) {
    long long d = std::llabs(injected[i] - inDomain[i] - leftTop[i] - leftBottom[i]);
    m.mass.max_discrepancy = std::max(m.mass.max_discrepancy, d);
  }
  m.mass.ok = m.mass.max_discrepancy == 0;
  if (!injected.empty()) {
    m.mass.injected = injected.back();
    m.mass.in_domain = inDomain.back();
    m.mass.left_top = leftTop.back();
    m.mass.left_bottom = leftBottom.back();
  }
  // The developed window of the series: particles injected, the domain's gain and the outflows.
  if (f.exists(names::kSeriesTime)) {
    auto st = f.readDoubles(names::kSeriesTime);
    if (st.size() == injected.size()) {
      std::size_t i0 = st.size();
      for (std::size_t i = 0; i < st.size(); ++i)
        if (st[i] + 1e-12 >= settings.developed.t_discard) {
          i0 = i;
          break;
        }
      if (i0 + 1 < st.size()) {
        const std::size_t i1 = st.size() - 1;
        auto& d = m.developed;
        d.window_samples = static_cast<long long>(i1 - i0 + 1);
        d.window_injected = injected[i1] - injected[i0];
        d.window_gain = inDomain[i1] - inDomain[i0];
        d.window_left_top = leftTop[i1] - leftTop[i0];
        d.window_left_bottom = leftBottom[i1] - leftBottom[i0];
        long double sd = 0;
        for (std::size_t i = i0; i <= i1; ++i) sd += inDomain[i];
        d.window_mean_in_domain = static_cast<double>(sd / (i1 - i0 + 1));
      }
    }
  }
  if (!m.mass.ok && settings.exclude_mass_imbalance)
    throw RealizationRejected(path + ": mass balance violated (max |injected - in_domain - left_top - left_bottom| = " +
                              std::to_string(m.mass.max_discrepancy) + ")");

  auto dims = f.shape(names::kSolidFraction);
  if (dims.size() != 3) throw RealizationRejected(path + ": " + names::kSolidFraction + " is not [time, z, y]");
  auto times = f.readDoubles(names::kFieldTime);
  if (times.size() != dims[0])
    throw RealizationRejected(path + ": " + names::kFieldTime + " has " + std::to_string(times.size()) + " entries, " +
                              names::kSolidFraction + " " + std::to_string(dims[0]) + " frames");
  FieldGrid g;
  g.nz = static_cast<int>(dims[1]);
  g.ny = static_cast<int>(dims[2]);
  if (f.hasAttribute(names::kFields, "width") && f.hasAttribute(names::kFields, "height")) {
    g.width = f.readDoubleAttribute(names::kFields, "width");
    g.height = f.readDoubleAttribute(names::kFields, "height");
  } else {
    throw RealizationRejected(path + ": " + names::kFields + " lacks the width/height attributes");
  }
  if (!(g.width > 0 && g.height > 0 && g.ny > 0 && g.nz > 0))
    throw RealizationRejected(path + ": empty or degenerate field grid");
  m.ny = g.ny;
  m.nz = g.nz;
  m.width = g.width;
  m.height = g.height;
  m.frames_total = static_cast<long long>(dims[0]);
  auto [rb, re] = developedRows(g.nz, g.height, settings.developed);
  if (re <= rb) throw RealizationRejected(path + ": no cell centre inside the developed height range");
  m.row_begin = rb;
  m.row_end = re;

  if (!f.exists(names::kParticleCount) || f.shape(names::kParticleCount) != dims)
    throw RealizationRejected(path + ": no " + names::kParticleCount + " of the shape of " + names::kSolidFraction +
                              " (needed for the sampling floor of the order parameter)");
  std::vector<std::vector<double>> frames, counts;
  std::vector<double> frameTimes;
  std::vector<std::size_t> frameIndex;  // of each developed snapshot in the file
  for (std::size_t t = 0; t < times.size(); ++t) {
    if (times[t] + 1e-12 < settings.developed.t_discard) continue;
    frames.push_back(f.readFrame(names::kSolidFraction, t));
    counts.push_back(f.readFrame(names::kParticleCount, t));
    frameTimes.push_back(times[t]);
    frameIndex.push_back(t);
  }
  if (frames.empty())
    throw RealizationRejected(path + ": no snapshot with t >= t_discard = " +
                              std::to_string(settings.developed.t_discard) + " s");
  m.frames_used = static_cast<long long>(frames.size());
  m.t_first = frameTimes.front();
  m.t_last = frameTimes.back();
  const int ny = g.ny;
  // The order parameter's fields on the filter boxes (Filter.hpp): solid fraction averaged and
  // simulated-particle counts summed over each box's solver cells, the developed rows those of the
  // boxes; on a grid whose cell is the box, the solver's own fields. The RMS, its Poisson floor
  // (kappa per box), the dispersion index, the halves and the particles per cell below are per box.
  const BoxCells box = analysisBox(settings.filter, g.ny, g.nz, g.width, g.height, path);
  const bool boxed = !(box == BoxCells{});
  std::vector<std::vector<double>> boxFrames, boxCounts;
  for (std::size_t t = 0; boxed && t < frames.size(); ++t) {
    boxFrames.push_back(sumOntoBoxes(frames[t], g.ny, g.nz, box, true));
    boxCounts.push_back(sumOntoBoxes(counts[t], g.ny, g.nz, box, false));
  }
  const auto& vf = boxed ? boxFrames : frames;
  const auto& vc = boxed ? boxCounts : counts;
  const int bny = g.ny / box.y;
  const auto [brb, bre] = boxed ? developedRows(g.nz / box.z, g.height, settings.developed) : std::pair<int, int>{rb, re};
  if (bre <= brb) throw RealizationRejected(path + ": no filter box centre inside the developed height range");
  const std::size_t cellsPerFrame = static_cast<std::size_t>(bre - brb) * bny;
  const std::size_t nt = frames.size();

  long double sum = 0, sumAll = 0, sumN = 0;
  std::vector<double> holdup(nt);  // m_t: mean c of the developed cells per snapshot
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& fr = vf[t];
    long double st = 0;
    for (int iz = brb; iz < bre; ++iz)
      for (int iy = 0; iy < bny; ++iy) {
        st += fr[iz * bny + iy];
        sumN += vc[t][iz * bny + iy];
      }
    sum += st;
    holdup[t] = static_cast<double>(st / cellsPerFrame);
    // The whole channel's hold-up and the finiteness test from the solver's cells.
    for (double v : frames[t]) sumAll += v;
    for (double v : frames[t])
      if (!std::isfinite(v)) throw RealizationRejected(path + ": non-finite solid fraction");
  }
  m.mean_c = static_cast<double>(sum / (cellsPerFrame * nt));
  m.holdup_channel = static_cast<double>(sumAll / (static_cast<double>(g.ny) * g.nz * nt));
  // kappa = alpha V_p / V_cell is the same for every cell of the uniform grid; sum c / sum N
  // recovers it from the files (and its average on a non-uniform one).
  m.kappa = sumN > 0 ? static_cast<double>(sum / sumN) : 0.0;
  m.developed.particles_per_cell = static_cast<double>(sumN / (cellsPerFrame * nt));

  // s_t: mean square deviation from mean_c at snapshot t, so var(c) = mean_t s_t; e_t = s_t -
  // kappa m_t has mean var(c) - kappa mean_c, the excess over the Poisson floor.
  std::vector<double> s(nt), e(nt), cellMean(cellsPerFrame, 0.0);
  for (std::size_t t = 0; t < nt; ++t) {
    long double acc = 0;
    std::size_t k = 0;
    for (int iz = brb; iz < bre; ++iz)
      for (int iy = 0; iy < bny; ++iy, ++k) {
        double v = vf[t][iz * bny + iy];
        double d = v - m.mean_c;
        acc += d * d;
        cellMean[k] += v / static_cast<double>(nt);
      }
    s[t] = static_cast<double>(acc / cellsPerFrame);
    e[t] = s[t] - m.kappa * holdup[t];
  }
  double ms = mean(s);
  m.rms_abs = std::sqrt(ms);
  m.rms_rel = m.mean_c > 0 ? m.rms_abs / m.mean_c : 0.0;
  m.variance_series = correlation(s);
  if (m.rms_abs > 0) {
    m.rms_se = m.variance_series.se_mean / (2 * m.rms_abs);
    m.rms_se_batch = m.variance_series.se_batch / (2 * m.rms_abs);
  }
  m.rms_rel_se = m.mean_c > 0 ? m.rms_se / m.mean_c : 0.0;

  const double floorVar = m.kappa * m.mean_c;
  if (floorVar > 0) {
    m.dispersion_index = ms / floorVar;
    m.dispersion_index_se = m.variance_series.se_mean / floorVar;
    Correlation ce = correlation(e);
    double varEx = mean(e);
    m.rms_excess = std::sqrt(std::max(varEx, 0.0));
    // Delta method, kept finite where the excess is near 0 (its SE then tends to sqrt(se)/2).
    m.rms_excess_se = ce.se_mean / (2 * std::max(m.rms_excess, std::sqrt(ce.se_mean)));
    m.rms_excess_rel = m.rms_excess / m.mean_c;
    m.rms_excess_rel_se = m.rms_excess_se / m.mean_c;
    // Split: var(c) = var of the time-mean field (steady profile) + mean temporal variance per cell.
    long double prof = 0;
    for (double cm : cellMean) prof += (cm - m.mean_c) * (cm - m.mean_c);
    double profVar = static_cast<double>(prof / cellsPerFrame);
    m.rms_profile_rel = std::sqrt(profVar) / m.mean_c;
    m.rms_fluct_excess_rel = std::sqrt(std::max(ms - profVar - floorVar, 0.0)) / m.mean_c;
  }

  // The filter spectrum: the same statistics on boxes of 1, 2, 4 and 8 solver cells a side, where
  // the grid is a whole number of them (the headline above is at the declared filter).
  for (int k : {1, 2, 4, 8}) {
    if (g.ny % k || g.nz % k) continue;
    const BoxStatistics st = boxStatistics(frames, counts, g.ny, g.nz, g.height, settings.developed, BoxCells{k, k});
    m.spectrum_cells.push_back(k);
    m.spectrum_excess_rel.push_back(st.excess_relative);
    m.spectrum_dispersion.push_back(st.dispersion_index);
  }

  // Two halves of the window: hold-up and excess variance, each mean's SE from its own effective
  // sample size (slow cluster dynamics make both series strongly correlated).
  if (nt >= 8) {
    const std::size_t h = nt / 2;
    auto half = [](const std::vector<double>& x, std::size_t b, std::size_t en) {
      return std::vector<double>(x.begin() + static_cast<long>(b), x.begin() + static_cast<long>(en));
    };
    auto halvesZ = [&](const std::vector<double>& x, double* m1, double* m2) {
      auto a = half(x, 0, h), b = half(x, nt - h, nt);
      Correlation ca = correlation(a), cb = correlation(b);
      *m1 = mean(a);
      *m2 = mean(b);
      double se = std::sqrt(ca.se_mean * ca.se_mean + cb.se_mean * cb.se_mean);
      return se > 0 ? (*m2 - *m1) / se : 0.0;
    };
    auto& d = m.developed;
    d.holdup_z = halvesZ(holdup, &d.holdup_first, &d.holdup_second);
    double e1 = 0, e2 = 0;
    d.order_z = halvesZ(e, &e1, &e2);
    d.order_first = m.mean_c > 0 ? std::sqrt(std::max(e1, 0.0)) / m.mean_c : 0.0;
    d.order_second = m.mean_c > 0 ? std::sqrt(std::max(e2, 0.0)) / m.mean_c : 0.0;
  }

  // Clusters.
  auto& cs = m.clusters;
  cs.threshold = settings.cluster.threshold >= 0 ? settings.cluster.threshold
                                                 : settings.cluster.threshold_factor * m.mean_c;
  cs.snapshots = m.frames_used;
  double sumCells = 0, sumArea = 0, sumSolids = 0, sumWallSolids = 0, sumCentralSolids = 0, sumY = 0, sumAspect = 0,
         sumV = 0;
  long long nV = 0;
  double solidsTotal = 0, solidsInClusters = 0;
  const double cellArea = g.dy() * g.dz();
  // The velocity frames, where the file has them, for the velocities in and behind clusters.
  auto hasField = [&](const char* name) { return f.exists(name) && f.shape(name) == dims; };
  const bool gasField = hasField(names::kGasVelocityZ), partField = hasField(names::kParticleVelocityZ);
  ClusterDynamicsBuilder dyn(g, rb, re);
  std::vector<int> labels;
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& fr = frames[t];
    auto cl = findClusters(fr, g, rb, re, cs.threshold, settings.cluster, &labels);
    dyn.add(frameTimes[t], cl, labels, gasField ? f.readFrame(names::kGasVelocityZ, frameIndex[t]) : std::vector<double>{},
            partField ? f.readFrame(names::kParticleVelocityZ, frameIndex[t]) : std::vector<double>{}, counts[t]);
    for (int iz = rb; iz < re; ++iz)
      for (int iy = 0; iy < ny; ++iy) solidsTotal += fr[iz * ny + iy] * cellArea;
    for (const auto& c : cl) {
      ++cs.total;
      sumCells += c.cells;
      sumArea += c.area;
      sumSolids += c.solids;
      sumWallSolids += c.wall_share * c.solids;
      if (std::fabs(c.y_over_w - 0.5) <= settings.cluster.central_band) sumCentralSolids += c.solids;
      sumY += c.y_over_w;
      sumAspect += c.aspect;
      if (c.columns >= 3) {
        sumV += c.v_index;
        ++nV;
      }
      solidsInClusters += c.solids;
      cs.largest_area = std::max(cs.largest_area, c.area);
      if (c.kind == ClusterKind::WallStrand) ++cs.wall_strands;
      else if (c.kind == ClusterKind::VShaped) ++cs.v_shaped;
      else ++cs.other;
      ++cs.size_hist[sizeBin(c.cells)];
      int pb = std::min(kPositionBins - 1, std::max(0, static_cast<int>(std::floor(c.y_over_w * kPositionBins))));
      ++cs.position_hist[pb];
    }
  }
  cs.per_snapshot = static_cast<double>(cs.total) / cs.snapshots;
  if (cs.total > 0) {
    cs.mean_cells = sumCells / cs.total;
    cs.mean_area = sumArea / cs.total;
    cs.mean_solids = sumSolids / cs.total;
    cs.wall_share = sumSolids > 0 ? sumWallSolids / sumSolids : 0.0;
    cs.central_share = sumSolids > 0 ? sumCentralSolids / sumSolids : 0.0;
    cs.mean_y_over_w = sumY / cs.total;
    cs.mean_aspect = sumAspect / cs.total;
  }
  cs.mean_v_index = nV > 0 ? sumV / nV : 0.0;
  cs.solids_in_clusters = solidsTotal > 0 ? solidsInClusters / solidsTotal : 0.0;
  m.dynamics = dyn.finish();
  return m;
}

}  // namespace riser::analysis
