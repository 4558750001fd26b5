// design.json through its one reader and writer (adaptive/DesignState.hpp) and the design's report
// section (adaptive/DesignReport.hpp). Reference: the committed adaptive study
// (docs/results/adaptive_threshold: its design.json and the report.json written from it before the
// state was typed), which the typed state must reproduce byte for byte.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "adaptive/DesignReport.hpp"
#include "adaptive/DesignState.hpp"
#include "analysis/ReportDoc.hpp"
#include "core/util/Errors.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace riser::adaptive;

namespace {

const fs::path kStudy = fs::path(RISER_SOURCE_DIR) / "docs/results/adaptive_threshold";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("riser_design_state_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

}  // namespace

TEST(DesignState, TheCommittedStateIsReadAndWrittenBackByteForByte) {
  const DesignState s = readDesignState((kStudy / "design.json").string());
  EXPECT_EQ(s.study, "adaptive_threshold");
  ASSERT_EQ(s.batches.size(), 6u);
  EXPECT_EQ(s.batches[0].phase, Phase::Initial);
  EXPECT_EQ(s.batches[1].phase, Phase::Refine);
  ASSERT_TRUE(s.stopped);
  EXPECT_EQ(s.stopped->reason, StopReason::IntervalWidth);
  ASSERT_TRUE(s.batches[1].after && s.batches[1].after->uc);
  EXPECT_EQ(s.batches[1].after->uc->kind, riser::analysis::RangeKind::Set);
  ASSERT_TRUE(s.batches[1].after->uc->lo);  // 6 dense runs at 4.5 m/s close the lower side at once
  EXPECT_EQ(s.batches[1].after->uc->text(), "U_L 5.26 set [4.5, 5.65] m/s");
  const fs::path out = scratch("design.json");
  writeDesignState(out.string(), s);
  EXPECT_EQ(slurp(out), slurp(kStudy / "design.json"));
  fs::remove_all(out.parent_path());
}

TEST(DesignState, TheReportSectionIsTheOneTheCommittedReportShows) {
  const auto x = designReport(readDesignState((kStudy / "design.json").string()));
  const json report = json::parse(slurp(kStudy / "report.json"));
  EXPECT_EQ(x.json_key, "design");
  EXPECT_EQ(x.json, report["design"]);
  const std::string md = riser::analysis::toMarkdown({"", x.blocks});
  EXPECT_NE(slurp(kStudy / "report.md").find(md), std::string::npos) << md;
  ASSERT_EQ(x.charts.size(), 1u);
  EXPECT_EQ(x.charts[0].rows.size(), 6u);
}

TEST(DesignState, ADecidedBatchWithoutResultsAndNoStopRoundTrips) {
  DesignState s{"t", "abc", DesignSettings{}, {}, std::nullopt};
  s.settings->design.estimator = riser::layout::Estimator::Logistic;
  s.settings->design.u_lo = 4.5, s.settings->design.u_hi = 9, s.settings->design.interval_width = 0.25;
  Batch b;
  b.index = 0, b.phase = Phase::Straddle, b.why = "between the classes", b.add = {{5.25, 2}, {5.5, 1}};
  b.realizations = {"a", "b", "c"};
  s.batches.push_back(b);
  const fs::path out = scratch("decided.json");
  writeDesignState(out.string(), s);
  const DesignState back = readDesignState(out.string());
  EXPECT_EQ(designStateJson(back), designStateJson(s));
  EXPECT_FALSE(back.batches[0].after);
  EXPECT_FALSE(back.stopped);
  ASSERT_EQ(back.points().size(), 2u);
  EXPECT_EQ(back.points()[0].seeds, 2);
  fs::remove_all(out.parent_path());
}

TEST(DesignState, ABadFileIsRefusedWithItsJsonPath) {
  json j = json::parse(slurp(kStudy / "design.json"));
  j["batches"][2]["phase"] = "sideways";
  const fs::path out = scratch("bad.json");
  std::ofstream(out) << j.dump();
  try {
    readDesignState(out.string());
    FAIL() << "a phase that does not exist was accepted";
  } catch (const riser::SceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(out.string()), std::string::npos) << m;
    EXPECT_NE(m.find("/batches/2/phase"), std::string::npos) << m;
    EXPECT_NE(m.find("sideways"), std::string::npos) << m;
  }
  j = json::parse(slurp(kStudy / "design.json"));
  j["stopped"]["core_hours"] = "many";
  std::ofstream(out) << j.dump();
  EXPECT_THROW(readDesignState(out.string()), riser::SceneError);
  fs::remove_all(out.parent_path());
}
