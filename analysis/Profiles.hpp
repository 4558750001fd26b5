#pragma once
//! Riser profiles (docs/ANALYSIS.md, "Riser profiles"): what riser papers and MFiX / OpenFOAM riser
//! tutorials compare first. Per realization, time-averaged over its developed window (the frames
//! its metrics used, t >= t_first):
//!  - axial, per cell row over the whole height: the cross-section mean solid fraction c(z) and the
//!    gas pressure gradient -dp/dz(z) of the cross-section mean pressure (central differences,
//!    one-sided at the ends). In the model's gas momentum (Eq. 19, no gravity on the gas) a fully
//!    developed, steady cross-section has -dp/dz = F_p,z / eps: the pressure carries the suspended
//!    solids' weight, about rho_p c |g|, the hold-up measurement of riser experiments;
//!  - lateral, in three bands of rows that split the developed region (bottom, middle, top third):
//!    per column, the solid fraction c(y), the particles' axial velocity v_p,z(y) (the mean over
//!    the simulated particles in the band's cells) and the solids mass flux G_s(y) = rho_p c v_p,z
//!    [kg/(m^2 s)]: a dense, slow or falling annulus at the walls and a dilute rising core show here;
//!  - the mean slip velocity over the developed region, solids-weighted:
//!    sum c (u_g,z - v_p,z) / sum c [m/s], beside the single particle's terminal velocity.
//! Per grid point, each profile value is summarised over the developed realizations (mean, sd and
//! Student-t interval at the analysis's confidence).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Metrics.hpp"
#include "analysis/Stats.hpp"

namespace riser::analysis {

inline constexpr int kProfileBands = 3;  //!< lateral profiles: bottom, middle, top third of the developed rows

struct RealizationProfiles {
  int ny = 0, nz = 0;
  double width = 0, height = 0;  //!< [m]
  std::vector<double> c_z, dpdz_z;  //!< per row: c and -dp/dz [Pa/m]
  //! Per band, per column: c, v_p,z [m/s] (NaN where the band's cells held no particle) and G_s.
  std::vector<std::vector<double>> c_y, vz_y, flux_y;
  std::vector<std::pair<int, int>> band_rows;  //!< each band's rows [begin, end)
  double slip = 0;  //!< [m/s] NaN when the region held no solids
  double rho_p = 0, g = 0;  //!< from the file's scene: particle density [kg/m^3], |g_z| [m/s^2]
  //! From the file's scene: particle diameter [m] and the single particle's terminal velocity in
  //! still gas [m/s] (physics::terminalVelocity): the units of the filter box in the report.
  double d_p = 0, v_t = 0;
};

//! The profiles of one realization file over its metrics' developed window and rows; none when its
//! scene is not a riser or it has no pressure and gas velocity fields. Files without
//! particle_velocity_z have no lateral velocity, flux or slip: those are NaN.
std::optional<RealizationProfiles> readProfiles(const std::string& path, const RealizationMetrics& m);

//! One profile value summarised over the developed realizations of a point.
struct ProfileSummary {
  std::vector<Summary> values;  //!< per coordinate
};

struct PointProfiles {
  int ny = 0, nz = 0;
  double width = 0, height = 0;
  std::size_t realizations = 0;  //!< developed realizations summarised
  ProfileSummary c_z, dpdz_z;
  std::vector<ProfileSummary> c_y, vz_y, flux_y;  //!< per band
  std::vector<std::pair<int, int>> band_rows;
  Summary slip;
  //! The developed region's mean -dp/dz against rho_p mean(c) |g| (the suspended weight): their
  //! ratio, the pressure's share of carrying the solids (1 for fully developed, steady flow).
  Summary dpdz_region, weight_region;
  double rho_p = 0, g = 0;
  double d_p = 0, v_t = 0;  //!< [m], [m/s] of the first realization (one scene per point)
  int row_begin = 0, row_end = 0;  //!< the developed rows
  //! Axial coordinate of row iz and lateral coordinate y/W of column iy (cell centres).
  double z(int iz) const { return (iz + 0.5) * height / nz; }
  double yOverW(int iy) const { return (iy + 0.5) / ny; }
  nlohmann::json toJson() const;
};

struct StudyResult;
//! Every point's profiles from its developed realizations' files (under `studyDir`), into
//! PointResult::profiles; a file whose profiles cannot be read is named in the study's warnings.
void addProfiles(StudyResult& r, const std::string& studyDir, double confidence);

//! The point's profiles from its developed realizations' profiles (all of one grid); none when
//! there are none or their grids differ.
std::optional<PointProfiles> summarizeProfiles(const std::vector<const RealizationProfiles*>& runs, int row_begin,
                                               int row_end, double confidence);

}  // namespace riser::analysis
