// `design.adaptive` in a study spec (ensemble/Spec.cpp, schema/study.schema.json, docs/ADAPTIVE.md):
// every key checked at load with the JSON path named; a design's realizations are a grid point's
// (same ids and seeds at the same velocity); bad input exits 2 and writes nothing.
#include <gtest/gtest.h>

#include "core/util/Errors.hpp"
#include "ensemble/Spec.hpp"
#include "tests/ensemble/Support.hpp"

using namespace riser::ensemble;
using nlohmann::ordered_json;

namespace {

ordered_json base() {
  return ordered_json::parse(R"({"name": "a", "scene": "paper", "set": {"run.t_end": 1.0},
    "seeds": {"count": 2, "root": 5},
    "design": {"adaptive": {"u_range": [4.5, 9.0], "interval_width": 0.2, "budget_core_hours": 1.0}}})");
}

std::string errorOf(const ordered_json& doc) {
  try {
    expand(parseSpec(doc, "s.json", "."));
  } catch (const riser::SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(AdaptiveSpec, DefaultsAndParsedValues) {
  StudySpec s = parseSpec(base(), "s.json", ".");
  ASSERT_TRUE(s.design.enabled);
  EXPECT_EQ(s.design.estimator, Estimator::Level);
  EXPECT_EQ(s.design.batch, 4);
  EXPECT_EQ(s.design.initial_velocities, 4);
  EXPECT_DOUBLE_EQ(s.design.step(), 0.1);
  EXPECT_EQ(s.design.velocity_key, "gas.superficial_velocity");
}

TEST(AdaptiveSpec, EveryKeyIsCheckedWithItsPath) {
  auto with = [](const char* key, ordered_json v) {
    auto d = base();
    d["design"]["adaptive"][key] = v;
    return errorOf(d);
  };
  EXPECT_NE(with("u_range", {9.0, 4.5}).find("s.json: /design/adaptive/u_range: expected [U_lo, U_hi] with 0 < U_lo < U_hi"),
            std::string::npos);
  EXPECT_NE(with("u_range", "5").find("/design/adaptive/u_range"), std::string::npos);
  EXPECT_NE(with("interval_width", -1).find("/design/adaptive/interval_width: expected a number > 0"), std::string::npos);
  EXPECT_NE(with("interval_width", 5.0).find("expected less than the width of /design/adaptive/u_range"),
            std::string::npos);
  EXPECT_NE(with("budget_core_hours", 0).find("/design/adaptive/budget_core_hours: expected a number > 0"),
            std::string::npos);
  EXPECT_NE(with("batch", 0).find("/design/adaptive/batch: expected an integer in [1, 10000]"), std::string::npos);
  EXPECT_NE(with("initial_velocities", 2).find("/design/adaptive/initial_velocities"), std::string::npos);
  EXPECT_NE(with("resolution", 0.15).find("/design/adaptive/resolution: expected at most half"), std::string::npos);
  EXPECT_NE(with("estimator", "probit").find("/design/adaptive/estimator: expected \"level\" (U_L) or \"logistic\" (U_50)"),
            std::string::npos);
  EXPECT_NE(with("target", "cluster_size").find("/design/adaptive/target: expected \"critical_velocity\""),
            std::string::npos);
  EXPECT_NE(with("budget_core_hour", 1).find("/design/adaptive/budget_core_hour: unknown key (did you mean 'budget_core_hours'?)"),
            std::string::npos);
  auto d = base();
  d["design"]["adaptive"].erase("interval_width");
  EXPECT_NE(errorOf(d).find("/design/adaptive/interval_width: missing"), std::string::npos);
  d = base();
  d["grid"] = {{"gas.superficial_velocity", {5.0, 6.0}}};
  EXPECT_NE(errorOf(d).find("/grid: not allowed with /design/adaptive"), std::string::npos);
  d = base();
  d["set"]["gas.superficial_velocity"] = 5.0;
  EXPECT_NE(errorOf(d).find("/set/gas.superficial_velocity: the adaptive design chooses"), std::string::npos);
  d = base();
  d["design"] = {{"sequential", 1}};
  EXPECT_NE(errorOf(d).find("/design/sequential: unknown key"), std::string::npos);
  // A velocity the scene refuses (u_range reaches 0.001 m/s below the minimum?) is named by the range.
  d = base();
  d["design"]["adaptive"]["u_range"] = {4.5, 1e6};
  std::string e = errorOf(d);
  EXPECT_NE(e.find("/design/adaptive/u_range"), std::string::npos) << e;
}

TEST(AdaptiveSpec, DesignRealizationsAreThoseOfTheGridPointAtTheSameVelocity) {
  StudySpec a = parseSpec(base(), "s.json", ".");
  Plan p = expandAt(a, {{5.25, 3}, {7.0, 1}});
  ASSERT_EQ(p.realizations.size(), 4u);
  auto g = base();
  g.erase("design");
  g["grid"] = {{"gas.superficial_velocity", {5.25, 7.0}}};
  g["seeds"]["count"] = 3;
  Plan grid = expand(parseSpec(g, "g.json", "."));
  for (const auto& r : p.realizations) {
    const Realization* same = grid.find(r.id);
    ASSERT_NE(same, nullptr) << r.id;
    EXPECT_EQ(same->seed, r.seed);
    EXPECT_EQ(same->seed_index, r.seed_index);
  }
}

TEST(AdaptiveSpec, BadDesignExitsTwoAndWritesNothing) {
  ens_test::Scratch s("adaptive-bad");
  auto d = base();
  d["design"]["adaptive"]["batch"] = "four";
  std::string spec = s.path("bad.json");
  std::ofstream(spec) << d.dump();
  auto r = ens_test::sh(ens_test::riser() + " study run " + ens_test::q(spec) + " --results " + ens_test::q(s.path("r")));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("/design/adaptive/batch"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(s.path("r")));
}
