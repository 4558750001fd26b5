// Riser profiles (analysis/Profiles.hpp) from fields of known form: a linear pressure gives
// -dp/dz = its slope at every row (central and one-sided differences are exact for it), the lateral
// profiles are the fields' own columns averaged over the band and time, the flux is rho_p c v_z,
// the slip the solids-weighted u_g - v_p; and through riser analyze, the report's section, its table
// and profiles.csv. Reference: the definitions in docs/ANALYSIS.md, "Riser profiles".
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "analysis/Metrics.hpp"
#include "analysis/Profiles.hpp"
#include "core/scene/Scene.hpp"
#include "support_synthetic.hpp"

using namespace riser::analysis;

namespace {

constexpr double kSlope = 480.0;  // [Pa/m]: p = 900 - kSlope z

// The lateral shape: dense at the walls, dilute in the core; particles falling at the walls.
double cOf(int iy, int ny) { return 0.01 + 0.04 * std::abs((iy + 0.5) / ny - 0.5); }
double vOf(int iy, int ny) { return 2.0 - 6.0 * std::abs((iy + 0.5) / ny - 0.5); }

synth::Run knownRun(double amplitude) {
  synth::Run r;
  r.ny = 10;
  r.nz = 40;
  r.times = {0.5, 1.0, 1.5, 2.0};
  const double dz = r.height / r.nz;
  // A time-varying part that averages out over the four frames (+a, -a, +a, -a).
  r.field = [=](int t, int, int iy) { return cOf(iy, 10) * (1 + amplitude * ((t % 2) ? -1 : 1)); };
  r.count = [](int, int, int iy) { return 20.0 + iy; };
  r.pressure = [=](int t, int iz, int iy) { return 900 - kSlope * (iz + 0.5) * dz + 3.0 * iy + 0 * t; };
  r.gas_vz = [](int, int, int) { return 6.0; };
  r.particle_vz = [](int, int, int iy) { return vOf(iy, 10); };
  r.scene = riser::loadScene("paper").resolved.dump();
  return r;
}

RealizationMetrics developedWindow(int rb, int re, double tFirst) {
  RealizationMetrics m;
  m.ny = 10;
  m.nz = 40;
  m.width = 0.08;
  m.height = 2.0;
  m.row_begin = rb;
  m.row_end = re;
  m.t_first = tFirst;
  return m;
}

}  // namespace

TEST(Profiles, KnownFieldsGiveTheirProfiles) {
  synth::TempDir tmp;
  const std::string path = (tmp.path / "r.h5").string();
  synth::writeRealization(path, knownRun(0.0));
  const auto p = readProfiles(path, developedWindow(10, 40, 0.0));
  ASSERT_TRUE(p);
  const double rhoP = riser::loadScene("paper").particles.density;
  EXPECT_EQ(p->rho_p, rhoP);
  EXPECT_NEAR(p->g, 9.81, 1e-12);
  ASSERT_EQ(p->dpdz_z.size(), 40u);
  for (int iz = 0; iz < 40; ++iz) {
    EXPECT_NEAR(p->dpdz_z[iz], kSlope, 1e-9) << iz;  // -dp/dz, the lateral 3 y Pa cancelling in the mean
    double c = 0;
    for (int iy = 0; iy < 10; ++iy) c += cOf(iy, 10) / 10;
    EXPECT_NEAR(p->c_z[iz], c, 1e-15) << iz;
  }
  // Bands: rows 10-20, 20-30, 30-40 of the developed rows [10, 40).
  ASSERT_EQ(p->band_rows.size(), 3u);
  EXPECT_EQ(p->band_rows[0], std::make_pair(10, 20));
  EXPECT_EQ(p->band_rows[2], std::make_pair(30, 40));
  double num = 0, den = 0;
  for (int iy = 0; iy < 10; ++iy) {
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(p->c_y[b][iy], cOf(iy, 10), 1e-15);
      EXPECT_NEAR(p->vz_y[b][iy], vOf(iy, 10), 1e-13);
      EXPECT_NEAR(p->flux_y[b][iy], rhoP * cOf(iy, 10) * vOf(iy, 10), 1e-10);
    }
    num += cOf(iy, 10) * (6.0 - vOf(iy, 10));
    den += cOf(iy, 10);
  }
  EXPECT_NEAR(p->slip, num / den, 1e-12);
  // The walls fall (v < 0 in the outer columns), the core rises: the annulus shows.
  EXPECT_LT(p->vz_y[1][0], 0);
  EXPECT_GT(p->vz_y[1][5], 0);
}

TEST(Profiles, TheWindowIsTheMetricsOwnAndTimeAverages) {
  synth::TempDir tmp;
  const std::string path = (tmp.path / "r.h5").string();
  synth::writeRealization(path, knownRun(0.3));
  // All four frames: the +-30 % cancel; from t = 1.0 s three frames (-, +, -): the mean is 0.9 c.
  const auto all = readProfiles(path, developedWindow(10, 40, 0.5));
  const auto late = readProfiles(path, developedWindow(10, 40, 1.0));
  ASSERT_TRUE(all && late);
  EXPECT_NEAR(all->c_y[0][3], cOf(3, 10), 1e-15);
  EXPECT_NEAR(late->c_y[0][3], cOf(3, 10) * (1 - 0.3 / 3), 1e-15);
}

TEST(Profiles, AFileWithoutGasFieldsHasNone) {
  synth::TempDir tmp;
  const std::string path = (tmp.path / "r.h5").string();
  synth::Run r = knownRun(0.0);
  r.pressure = nullptr;
  synth::writeRealization(path, r);
  EXPECT_FALSE(readProfiles(path, developedWindow(10, 40, 0.0)));
}

TEST(Profiles, SeedsAreSummarisedPerCoordinate) {
  synth::TempDir tmp;
  std::vector<RealizationProfiles> runs;
  for (double a : {0.0, 0.0}) {
    std::string name = "r";  // appended: GCC 12's -Wrestrict misfires on "r" + std::string&&
    name += std::to_string(runs.size());
    name += ".h5";
    const std::string path = (tmp.path / name).string();
    synth::writeRealization(path, knownRun(a));
    runs.push_back(*readProfiles(path, developedWindow(10, 40, 0.0)));
  }
  runs[1].dpdz_z[15] = kSlope + 20;  // a second seed that differs at one developed row
  const auto q = summarizeProfiles({&runs[0], &runs[1]}, 10, 40, 0.95);
  ASSERT_TRUE(q);
  EXPECT_EQ(q->realizations, 2u);
  EXPECT_NEAR(q->dpdz_z.values[15].mean, kSlope + 10, 1e-9);
  ASSERT_TRUE(q->dpdz_z.values[15].t_ci);
  EXPECT_LT(q->dpdz_z.values[15].t_ci->lo, kSlope + 10);
  EXPECT_NEAR(q->dpdz_z.values[16].mean, kSlope, 1e-9);
  // The region's pressure gradient beside the suspended weight rho_p mean(c) |g|.
  double c = 0;
  for (int iy = 0; iy < 10; ++iy) c += cOf(iy, 10) / 10;
  EXPECT_NEAR(q->weight_region.mean, runs[0].rho_p * c * runs[0].g, 1e-9);
  EXPECT_NEAR(q->dpdz_region.mean, kSlope + 10.0 / 30, 1e-9);  // one row of 30 differs by 20 in one of two runs
  const nlohmann::json j = q->toJson();
  EXPECT_EQ(j["axial"]["z"].size(), 40u);
  EXPECT_EQ(j["lateral"]["bands"].size(), 3u);
  EXPECT_EQ(j["lateral"]["bands"][0]["solids_flux"]["mean"].size(), 10u);
}
