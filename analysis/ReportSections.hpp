#pragma once
//! The sections of a study report, each a function from the study's results to blocks
//! (analysis/ReportDoc.hpp), in the order analysis/Report.cpp puts them.
#include <string>
#include <vector>

#include "analysis/Gnuplot.hpp"
#include "analysis/ReportDoc.hpp"
#include "analysis/Study.hpp"

namespace riser::analysis {

//! The title, the counts, the program version and the warnings.
std::vector<Block> reportHeader(const StudyResult& r);
//! U_L, U_50 and the onset per group, the level classes, group differences and sensitivity.
std::vector<Block> criticalVelocitySection(const StudyResult& r);
std::vector<Block> developedSection(const StudyResult& r);
//! The per grid point table, points by increasing U.
std::vector<Block> pointsSection(const StudyResult& r);
std::vector<Block> clusterDynamicsSection(const StudyResult& r);
//! Riser profiles (ReportProfiles.cpp): hold-up, -dp/dz against the suspended weight, slip, core and
//! annulus per point; nothing when no point has profiles.
std::vector<Block> riserProfilesSection(const StudyResult& r);
//! The order parameter against the filter box per point (ReportFilter.cpp); nothing for a nested design.
std::vector<Block> filterSpectrumSection(const StudyResult& r);
//! The Sobol' indices of the uncertain inputs and the seed's share; nothing for other studies.
std::vector<Block> inputSensitivitySection(const StudyResult& r);
//! U_L under the uncertain inputs (a nested design), per group: form, interval, effects.
std::vector<Block> ulUnderInputsSection(const StudyResult& r);
//! The plots made (and the ones that could not be, when gnuplot is there) and the plot notes.
std::vector<Block> plotsSection(const Gnuplot& gp, const std::vector<Figure>& figures,
                                const std::vector<std::string>& notes);
std::vector<Block> exclusionsSection(const StudyResult& r);
std::vector<Block> methodsSection(const StudyResult& r);

}  // namespace riser::analysis
