// The Ishigami function through the real pipeline: spec -> `riser study makefile` (plan, index.json)
// -> synthetic realization files recorded as done -> `riser analyze` -> report.json's
// input_sensitivity (the set-up and the analytic indices: uncertain_pipeline_common.hpp). Default
// suite: N = 32, 128, 512 rows of one study grown in place; the larger N are in
// test_uncertain_pipeline_full.cpp (`slow`). Also the `sensitivity_outputs` setting itself.
#include "uncertain_pipeline_common.hpp"

#include "analysis/InputSensitivity.hpp"
#include "analysis/Settings.hpp"
#include "core/util/Errors.hpp"

using namespace pipeline;

TEST(UncertainPipeline, IshigamiIndicesThroughPlanFilesAndAnalyze) { convergence({32, 128, 512}); }

TEST(UncertainPipeline, SensitivityOutputsSettingIsCheckedAndDefaults) {
  using riser::analysis::parseSettings;
  using riser::analysis::sensitivityOutputs;
  // Unset: today's list (the order parameter first, "unstable" last).
  const auto def = sensitivityOutputs(parseSettings(nullptr, nullptr, "s.json"));
  EXPECT_EQ(def, (std::vector<std::string>{"rms_excess_relative", "dispersion_index", "clusters_per_snapshot",
                                           "cluster_wall_share", "cluster_mean_area", "unstable"}));
  EXPECT_FALSE(parseSettings(nullptr, nullptr, "s.json").toJson().contains("sensitivity_outputs"));
  const json given = {{"sensitivity_outputs", {"unstable", "mean_c", "gas_uz_wake"}}};
  EXPECT_EQ(sensitivityOutputs(parseSettings(given, nullptr, "s.json")),
            (std::vector<std::string>{"unstable", "mean_c", "gas_uz_wake"}));
  EXPECT_EQ(parseSettings(given, nullptr, "s.json").toJson()["sensitivity_outputs"], given["sensitivity_outputs"]);
  auto error = [](const json& v) {
    try {
      parseSettings({{"sensitivity_outputs", v}}, nullptr, "s.json");
    } catch (const riser::SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error({"mean_c", "mean_cc"}).find("s.json: /analysis/sensitivity_outputs/1: unknown output 'mean_cc' (valid: "
                                              "rms_excess_relative, "),
            std::string::npos)
      << error({"mean_c", "mean_cc"});
  // The settings spelling of an order parameter is not a per-point name.
  EXPECT_NE(error({"rms_absolute"}).find("/analysis/sensitivity_outputs/0: unknown output"), std::string::npos);
  EXPECT_NE(error({"mean_c", "mean_c"}).find("/analysis/sensitivity_outputs/1: 'mean_c' is listed twice"), std::string::npos);
  EXPECT_NE(error({"mean_c", 3}).find("/analysis/sensitivity_outputs/1: expected a string"), std::string::npos);
  EXPECT_NE(error(json::array()).find("/analysis/sensitivity_outputs: expected a non-empty array"), std::string::npos);
  EXPECT_NE(error("mean_c").find("/analysis/sensitivity_outputs: expected a non-empty array"), std::string::npos);
}

TEST(UncertainPipeline, BadSensitivityOutputIsBadInputForAnalyze) {
  synth::TempDir tmp;
  const std::string bin = RISER_BIN;
  const fs::path specPath = tmp.path / "ishigami.json", results = tmp.path / "results";
  std::ofstream(specPath) << spec(8, {"mean_c", "holdup"}).dump(1);
  const std::string args = " " + q(specPath.string()) + " --results " + q(results.string());
  // `riser study` checks the analysis block with the analysis's parser before anything runs.
  auto planned = sh(q(bin) + " study makefile" + args);
  EXPECT_EQ(planned.rc, 2) << planned.out;
  EXPECT_NE(planned.out.find("ishigami.json: /analysis/sensitivity_outputs/1: unknown output 'holdup'"), std::string::npos)
      << planned.out;
  EXPECT_FALSE(fs::exists(results / "ishigami")) << "bad input writes nothing";
  // A study planned with a good block and analysed under a spec edited afterwards: analyze refuses too.
  std::ofstream(specPath) << spec(8, {"mean_c"}).dump(1);
  ASSERT_EQ(sh(q(bin) + " study makefile" + args).rc, 0);
  std::ofstream(specPath) << spec(8, {"mean_c", "holdup"}).dump(1);
  auto analyzed = sh("RISER_GNUPLOT=/nonexistent " + q(bin) + " analyze" + args + " --quiet");
  EXPECT_EQ(analyzed.rc, 2) << analyzed.out;
  EXPECT_NE(analyzed.out.find("ishigami.json: /analysis/sensitivity_outputs/1: unknown output 'holdup'"), std::string::npos)
      << analyzed.out;
  EXPECT_FALSE(fs::exists(results / "ishigami" / "report")) << "bad input writes nothing";
}
