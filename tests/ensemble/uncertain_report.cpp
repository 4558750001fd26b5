// A study over uncertain inputs crossed with a velocity grid through the real simulator and
// `riser analyze`: report.json carries the critical velocity under the inputs (one U_L set per
// input sample, the nested form) and the CSV tables beside it; an uncertain study without a
// Saltelli design has no Sobol' indices. Reference: docs/ANALYSIS.md, "Uncertain inputs".
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "Support.hpp"

using namespace ens_test;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(UncertainReport, ANestedDesignGivesUlPerInputSampleAndItsTable) {
  Scratch s("unc_report");
  json spec = tinySpec("ur", 0.12, {5.0, 8.0}, 2, 9);
  spec["uncertain"] = {{"inputs", {{"particles.restitution", {{"distribution", "uniform"}, {"range", {0.9, 0.98}}}}}},
                       {"design", "sobol"},
                       {"samples", 4},
                       {"seed", 5}};
  // A 0.12 s run of a tiny channel is never a developed riser; this test is about the wiring, so
  // every realization is let through the developed-state check.
  spec["analysis"] = {{"developed_check",
                       {{"min_particles_per_cell", 0.0}, {"stationarity_z", 1e9}, {"max_relative_drift", 1e9},
                        {"max_accumulation", 1.0}, {"max_bottom_outflow", 1.0}}}};
  const std::string path = writeSpec(s, "ur.json", spec), results = s.path("results");
  auto run = sh(riser() + " study run " + q(path) + " --results " + q(results) + " --jobs 2 --quiet");
  ASSERT_EQ(run.rc, 0) << run.out;
  auto an = sh(riser() + " analyze " + q(path) + " --results " + q(results) + " --quiet");
  ASSERT_EQ(an.rc, 0) << an.out;
  const std::string dir = results + "/ur/report";
  json report = readJson(dir + "/report.json");
  ASSERT_TRUE(report.is_object());
  EXPECT_FALSE(report.contains("input_sensitivity"));  // a Sobol' sequence, not a Saltelli design
  ASSERT_TRUE(report.contains("ul_under_inputs")) << report.dump().substr(0, 400);
  const json& q0 = report["ul_under_inputs"][0];
  EXPECT_EQ(q0["form"], "nested");
  EXPECT_EQ(q0["inputs"], json::array({"particles.restitution"}));
  EXPECT_EQ(q0["samples"].size(), 4u);
  EXPECT_NEAR(q0["each_confidence"].get<double>(), 1 - 0.05 / 4, 1e-12);
  for (const auto& smp : q0["samples"]) {
    EXPECT_EQ(smp["velocities"], 2);
    EXPECT_EQ(smp["velocities_planned"], 2);
  }
  // One CSV row per input sample, its restitution a column.
  const std::string csv = slurp(dir + "/ul_samples.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5) << csv;
  EXPECT_NE(csv.find("particles.restitution"), std::string::npos) << csv;
  // The groups are the input samples: no U plots per sample, a note saying so.
  EXPECT_FALSE(fs::exists(dir + "/order_vs_u_g0.png"));
  bool noted = false;
  for (const auto& n : report["plot_notes"]) noted = noted || n.get<std::string>().find("input samples") != std::string::npos;
  EXPECT_TRUE(noted) << report["plot_notes"].dump();
  const std::string md = slurp(dir + "/report.md");
  EXPECT_NE(md.find("Uncertain inputs: the critical velocity"), std::string::npos);
  EXPECT_NE(md.find("Form: nested"), std::string::npos);
}
