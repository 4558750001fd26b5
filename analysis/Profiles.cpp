// Riser profiles (Profiles.hpp): one realization's fields over its developed window -> axial and
// lateral profiles and the slip velocity; a point's profiles summarised over its seeds.
#include "analysis/Profiles.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "analysis/Study.hpp"
#include "core/io/DatasetNames.hpp"
#include "core/io/H5.hpp"
#include "core/physics/Drag.hpp"
#include "core/scene/Scene.hpp"

namespace riser::analysis {

using nlohmann::json;
namespace names = io::names;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// The means only: report.json stays small (a profile is 20-200 numbers a point); their intervals
// and counts are in profiles.csv.
json summaryValues(const ProfileSummary& p) {
  json mean = json::array();
  for (const auto& s : p.values) mean.push_back(s.n ? numberOrNull(s.mean) : json(nullptr));
  return {{"mean", mean}};
}

json summaryJson(const Summary& s) {
  return {{"n", s.n},
          {"mean", s.n ? numberOrNull(s.mean) : json(nullptr)},
          {"t_ci", s.t_ci ? json::array({s.t_ci->lo, s.t_ci->hi}) : json(nullptr)}};
}

// Per coordinate, the finite values of the runs' profile `get` summarised (a column where a run
// held no particle has no velocity there: it is left out of that column's summary).
template <class Get>
ProfileSummary summarizeEach(const std::vector<const RealizationProfiles*>& runs, std::size_t count, Get get,
                             double confidence) {
  ProfileSummary p;
  Rng rng(0);  // no bootstrap: the Student-t interval only
  for (std::size_t k = 0; k < count; ++k) {
    std::vector<double> x;
    for (const auto* r : runs) {
      const std::vector<double>& v = get(*r);
      if (k < v.size() && std::isfinite(v[k])) x.push_back(v[k]);
    }
    p.values.push_back(summarize(x, confidence, 0, rng));
  }
  return p;
}

}  // namespace

std::optional<RealizationProfiles> readProfiles(const std::string& path, const RealizationMetrics& m) {
  h5::File f = h5::File::openRead(path);
  // A file without the gas fields (a box or single-particle scene, or a synthetic one) has none.
  for (const char* name : {names::kSolidFraction, names::kPressure, names::kGasVelocityZ})
    if (!f.exists(name)) return std::nullopt;
  const Scene scene = parseScene(parseJsonText(f.readStringAttribute("/", "scene"), path + "@scene"));
  if (scene.kind != SceneKind::Riser) return std::nullopt;
  RealizationProfiles p;
  p.ny = m.ny;
  p.nz = m.nz;
  p.width = m.width;
  p.height = m.height;
  p.rho_p = scene.particles.density;
  p.g = std::abs(scene.physics.gravity[1]);
  const double d = scene.particles.diameter;
  p.d_p = d;
  p.v_t = physics::terminalVelocity({scene.gas.density, scene.gas.kinematic_viscosity, d, std::numbers::pi * d * d / 4},
                                    p.rho_p * std::numbers::pi * d * d * d / 6, p.g);
  const bool particles = f.exists(names::kParticleVelocityZ) && f.exists(names::kParticleCount);
  const auto times = f.readDoubles(names::kFieldTime);
  const int ny = p.ny, nz = p.nz;
  const double dz = p.height / nz;

  // The developed rows in three bands of (nearly) equal height.
  const int rb = m.row_begin, re = m.row_end, rows = re - rb;
  for (int b = 0; b < kProfileBands; ++b) p.band_rows.push_back({rb + rows * b / kProfileBands, rb + rows * (b + 1) / kProfileBands});

  std::vector<long double> cz(nz, 0), dpdz(nz, 0);
  std::vector<std::vector<long double>> cy(kProfileBands, std::vector<long double>(ny, 0)), cvy = cy, nvy = cy, ny_ = cy;
  long double slipNum = 0, slipDen = 0;
  std::size_t frames = 0;
  for (std::size_t t = 0; t < times.size(); ++t) {
    if (times[t] + 1e-12 < m.t_first) continue;
    ++frames;
    const auto c = f.readFrame(names::kSolidFraction, t);
    const auto pr = f.readFrame(names::kPressure, t);
    const auto ug = f.readFrame(names::kGasVelocityZ, t);
    std::vector<double> vz, n;
    if (particles) {
      vz = f.readFrame(names::kParticleVelocityZ, t);
      n = f.readFrame(names::kParticleCount, t);
    }
    std::vector<double> pz(nz, 0);  // the cross-section mean pressure per row
    for (int iz = 0; iz < nz; ++iz) {
      long double sc = 0, sp = 0;
      for (int iy = 0; iy < ny; ++iy) {
        sc += c[iz * ny + iy];
        sp += pr[iz * ny + iy];
      }
      cz[iz] += sc / ny;
      pz[iz] = static_cast<double>(sp / ny);
    }
    for (int iz = 0; iz < nz; ++iz) {
      const int a = iz > 0 ? iz - 1 : iz, b = iz + 1 < nz ? iz + 1 : iz;
      if (b > a) dpdz[iz] += -(pz[b] - pz[a]) / ((b - a) * dz);
    }
    for (int band = 0; band < kProfileBands; ++band)
      for (int iz = p.band_rows[band].first; iz < p.band_rows[band].second; ++iz)
        for (int iy = 0; iy < ny; ++iy) {
          const std::size_t i = static_cast<std::size_t>(iz) * ny + iy;
          cy[band][iy] += c[i];
          if (particles) {
            cvy[band][iy] += c[i] * vz[i];   // the flux: c v_p,z of the cell (0 where empty)
            nvy[band][iy] += n[i] * vz[i];   // the particles' mean velocity: count-weighted
            ny_[band][iy] += n[i];
          }
        }
    if (particles)
      for (int iz = rb; iz < re; ++iz)
        for (int iy = 0; iy < ny; ++iy) {
          const std::size_t i = static_cast<std::size_t>(iz) * ny + iy;
          if (n[i] > 0) {
            slipNum += c[i] * (ug[i] - vz[i]);
            slipDen += c[i];
          }
        }
  }
  if (frames == 0) throw RealizationRejected(path + ": no snapshot with t >= " + std::to_string(m.t_first) + " s");
  for (int iz = 0; iz < nz; ++iz) {
    p.c_z.push_back(static_cast<double>(cz[iz] / frames));
    p.dpdz_z.push_back(static_cast<double>(dpdz[iz] / frames));
  }
  for (int band = 0; band < kProfileBands; ++band) {
    const int bandRows = p.band_rows[band].second - p.band_rows[band].first;
    const long double cells = static_cast<long double>(frames) * std::max(bandRows, 1);
    std::vector<double> c(ny), v(ny, kNaN), g(ny, kNaN);
    for (int iy = 0; iy < ny; ++iy) {
      c[iy] = static_cast<double>(cy[band][iy] / cells);
      if (particles) {
        g[iy] = static_cast<double>(p.rho_p * cvy[band][iy] / cells);
        if (ny_[band][iy] > 0) v[iy] = static_cast<double>(nvy[band][iy] / ny_[band][iy]);
      }
    }
    p.c_y.push_back(c);
    p.vz_y.push_back(v);
    p.flux_y.push_back(g);
  }
  p.slip = slipDen > 0 ? static_cast<double>(slipNum / slipDen) : kNaN;
  return p;
}

std::optional<PointProfiles> summarizeProfiles(const std::vector<const RealizationProfiles*>& runs, int row_begin,
                                               int row_end, double confidence) {
  if (runs.empty()) return std::nullopt;
  const auto& first = *runs.front();
  for (const auto* r : runs)
    if (r->ny != first.ny || r->nz != first.nz || r->band_rows != first.band_rows) return std::nullopt;
  PointProfiles p;
  p.ny = first.ny;
  p.nz = first.nz;
  p.width = first.width;
  p.height = first.height;
  p.band_rows = first.band_rows;
  p.rho_p = first.rho_p;
  p.g = first.g;
  p.d_p = first.d_p;
  p.v_t = first.v_t;
  p.row_begin = row_begin;
  p.row_end = row_end;
  p.realizations = runs.size();
  const auto nz = static_cast<std::size_t>(p.nz), ny = static_cast<std::size_t>(p.ny);
  p.c_z = summarizeEach(runs, nz, [](const RealizationProfiles& r) -> const std::vector<double>& { return r.c_z; }, confidence);
  p.dpdz_z = summarizeEach(runs, nz, [](const RealizationProfiles& r) -> const std::vector<double>& { return r.dpdz_z; },
                           confidence);
  for (int b = 0; b < kProfileBands; ++b) {
    p.c_y.push_back(summarizeEach(runs, ny, [b](const RealizationProfiles& r) -> const std::vector<double>& { return r.c_y[b]; },
                                  confidence));
    p.vz_y.push_back(summarizeEach(
        runs, ny, [b](const RealizationProfiles& r) -> const std::vector<double>& { return r.vz_y[b]; }, confidence));
    p.flux_y.push_back(summarizeEach(
        runs, ny, [b](const RealizationProfiles& r) -> const std::vector<double>& { return r.flux_y[b]; }, confidence));
  }
  Rng rng(0);
  std::vector<double> slip, dp, w;
  for (const auto* r : runs) {
    if (std::isfinite(r->slip)) slip.push_back(r->slip);
    long double sd = 0, sc = 0;
    for (int iz = row_begin; iz < row_end; ++iz) {
      sd += r->dpdz_z[iz];
      sc += r->c_z[iz];
    }
    const int rows = std::max(row_end - row_begin, 1);
    dp.push_back(static_cast<double>(sd / rows));
    w.push_back(static_cast<double>(r->rho_p * r->g * sc / rows));
  }
  p.slip = summarize(slip, confidence, 0, rng);
  p.dpdz_region = summarize(dp, confidence, 0, rng);
  p.weight_region = summarize(w, confidence, 0, rng);
  return p;
}

void addProfiles(StudyResult& r, const std::string& studyDir, double confidence) {
  std::size_t unreadable = 0;
  std::string first;
  for (auto& pt : r.points) {
    std::vector<RealizationProfiles> runs;
    int rb = 0, re = 0;
    for (std::size_t i : pt.members) {
      const auto& inc = r.included[i];
      try {
        auto p = readProfiles((std::filesystem::path(studyDir) / inc.entry.path).string(), inc.metrics);
        if (!p) continue;
        runs.push_back(std::move(*p));
        rb = inc.metrics.row_begin;
        re = inc.metrics.row_end;
      } catch (const std::exception& e) {
        if (!unreadable++) first = e.what();
      }
    }
    std::vector<const RealizationProfiles*> ptrs;
    for (const auto& p : runs) ptrs.push_back(&p);
    pt.profiles = summarizeProfiles(ptrs, rb, re, confidence);
  }
  if (unreadable)
    r.warnings.push_back("the riser profiles leave out " + std::to_string(unreadable) + " realization" +
                         (unreadable == 1 ? "" : "s") + " whose fields could not be read (the first: " + first + ")");
}

json PointProfiles::toJson() const {
  json z = json::array(), y = json::array(), bands = json::array();
  for (int iz = 0; iz < nz; ++iz) z.push_back(this->z(iz));
  for (int iy = 0; iy < ny; ++iy) y.push_back(yOverW(iy));
  for (int b = 0; b < static_cast<int>(band_rows.size()); ++b)
    bands.push_back({{"z_lo", band_rows[b].first * height / nz},
                     {"z_hi", band_rows[b].second * height / nz},
                     {"solid_fraction", summaryValues(c_y[b])},
                     {"particle_velocity_z", summaryValues(vz_y[b])},
                     {"solids_flux", summaryValues(flux_y[b])}});
  return {{"realizations", realizations},
          {"axial", {{"z", z}, {"solid_fraction", summaryValues(c_z)}, {"pressure_gradient", summaryValues(dpdz_z)}}},
          {"lateral", {{"y_over_w", y}, {"bands", bands}}},
          {"slip_velocity", summaryJson(slip)},
          {"developed_region",
           {{"z_lo", row_begin * height / nz},
            {"z_hi", row_end * height / nz},
            {"pressure_gradient", summaryJson(dpdz_region)},
            {"suspended_weight", summaryJson(weight_region)}}},
          {"particle_density", rho_p},
          {"gravity", g}};
}

}  // namespace riser::analysis
