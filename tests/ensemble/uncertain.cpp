// Uncertain inputs in a study spec (docs/ENSEMBLE.md, "Uncertain inputs"): the design's samples are
// points with ids from their values, a larger sample count of an extensible design keeps every
// realization that was planned before, the Saltelli runs carry their roles into index.json, and
// bad input is refused with its JSON path (reference: the spec format of docs/ENSEMBLE.md and the
// designs of core/util/SampleDesign.hpp).
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "core/util/Errors.hpp"
#include "core/util/SampleDesign.hpp"
#include "ensemble/Results.hpp"
#include "ensemble/Spec.hpp"

using namespace riser::ensemble;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

json spec(const std::string& design, int samples, int seeds = 2) {
  return {{"name", "unc"},
          {"scene", "paper"},
          {"set", {{"run.t_end", 0.05}}},
          {"grid", {{"gas.superficial_velocity", {5.5, 6.5}}}},
          {"uncertain",
           {{"inputs",
             {{"particles.restitution", {{"distribution", "uniform"}, {"range", {0.9, 0.98}}}},
              {"particles.friction", {{"distribution", "uniform"}, {"range", {0.2, 0.4}}}},
              {"particles.diameter", {{"distribution", "normal"}, {"mean", 1.2e-4}, {"sd", 4e-6}, {"range", {1.1e-4, 1.3e-4}}}}}},
            {"design", design},
            {"samples", samples},
            {"seed", 3}}},
          {"seeds", {{"count", seeds}, {"root", 5}}}};
}

Plan planOf(const json& j) { return expand(parseSpec(ordered_json::parse(j.dump()), "u.json", RISER_SOURCE_DIR "/studies")); }

std::string errorOf(const json& j) {
  try {
    planOf(j);
  } catch (const riser::SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

std::set<std::string> ids(const Plan& p) {
  std::set<std::string> s;
  for (const auto& r : p.realizations) s.insert(r.id);
  return s;
}

}  // namespace

TEST(Uncertain, SaltelliRunsAreNRowsTimesDPlusTwoPointsPerGridValue) {
  const Plan p = planOf(spec("saltelli", 8));
  const std::size_t d = 3, runs = riser::sampling::saltelliRuns(d, 8);
  EXPECT_EQ(runs, 8u * (d + 2));
  ASSERT_EQ(p.points.size(), 2 * runs);
  EXPECT_EQ(p.realizations.size(), 2 * runs * 2);
  std::map<std::string, int> blocks;
  auto blockName = [](const riser::sampling::SaltelliRole& r) { return r.isA() ? "A" : r.isB() ? "B" : "AB"; };
  for (const auto& pt : p.points) {
    ASSERT_TRUE(pt.sample && pt.sample->saltelli);
    EXPECT_EQ(riser::sampling::saltelliRun(d, *pt.sample->saltelli), pt.sample->run);
    blocks[blockName(*pt.sample->saltelli)]++;
    const double e = pt.values["particles.restitution"], mu = pt.values["particles.friction"],
                 dp = pt.values["particles.diameter"];
    EXPECT_TRUE(e >= 0.9 && e <= 0.98) << e;
    EXPECT_TRUE(mu >= 0.2 && mu <= 0.4) << mu;
    EXPECT_TRUE(dp >= 1.1e-4 && dp <= 1.3e-4) << dp;
    EXPECT_EQ(pt.scene["particles"]["restitution"], pt.values["particles.restitution"]);
  }
  EXPECT_EQ(blocks["A"], 16);
  EXPECT_EQ(blocks["B"], 16);
  EXPECT_EQ(blocks["AB"], 48);
  // A_B^(i) differs from A of its row in input i only.
  ASSERT_EQ(p.spec.uncertain.inputs.size(), d);
  std::map<std::pair<double, std::size_t>, json> a;
  for (const auto& pt : p.points)
    if (pt.sample->saltelli->isA()) a[{pt.values["gas.superficial_velocity"].get<double>(), pt.sample->saltelli->row}] = pt.values;
  for (const auto& pt : p.points) {
    const auto& role = *pt.sample->saltelli;
    if (role.isA() || role.isB()) continue;
    const json& base = a.at({pt.values["gas.superficial_velocity"].get<double>(), role.row});
    for (const auto& key : {"particles.restitution", "particles.friction", "particles.diameter"})
      EXPECT_EQ(pt.values[key] == base[key], p.spec.uncertain.inputs[role.input()].key != key) << key;
  }
  // index.json carries each point's place in the design and the inputs' order, for the analysis,
  // and its reader gives back the plan's roles.
  const json index = indexJson(p, std::vector<RealizationState>(p.realizations.size()));
  EXPECT_EQ(index["points"][0]["sample"]["block"], "A");
  EXPECT_EQ(index["points"][0]["sample"]["run"], 0);
  EXPECT_EQ(index["uncertain_inputs"], json({"particles.diameter", "particles.friction", "particles.restitution"}));
  const riser::layout::StudyIndex back = riser::layout::parseStudyIndex(index, "index.json");
  ASSERT_EQ(back.points.size(), p.points.size());
  for (std::size_t i = 0; i < p.points.size(); ++i) EXPECT_EQ(back.points[i].sample, p.points[i].sample) << i;
}

TEST(Uncertain, MoreSamplesOfAnExtensibleDesignKeepEveryRealizationPlannedBefore) {
  for (const char* design : {"saltelli", "sobol", "monte_carlo"}) {
    SCOPED_TRACE(design);
    const auto small = ids(planOf(spec(design, 8))), large = ids(planOf(spec(design, 16)));
    EXPECT_GT(large.size(), small.size());
    for (const auto& id : small) EXPECT_TRUE(large.count(id)) << id;
  }
  // The Latin hypercube is a design of its size: another size is another design.
  const auto small = ids(planOf(spec("latin_hypercube", 8))), large = ids(planOf(spec("latin_hypercube", 16)));
  std::size_t common = 0;
  for (const auto& id : small) common += large.count(id);
  EXPECT_EQ(common, 0u);
}

TEST(Uncertain, BadInputNamesItsPath) {
  json j = spec("saltelli", 8);
  j["uncertain"]["inputs"]["particles.restitutoin"] = {{"distribution", "uniform"}, {"range", {0.9, 0.98}}};
  EXPECT_NE(errorOf(j).find("/uncertain/inputs/particles.restitutoin"), std::string::npos) << errorOf(j);
  j = spec("saltelli", 8);
  j["uncertain"]["inputs"]["particles.restitution"]["range"] = {0.9, 1.2};
  EXPECT_NE(errorOf(j).find("u.json: /uncertain/inputs/particles.restitution/range: expected a range inside the key's valid "
                            "values (a number in [0, 1])"),
            std::string::npos)
      << errorOf(j);
  j = spec("saltelli", 4);
  EXPECT_NE(errorOf(j).find("/uncertain/samples: the saltelli design needs at least 8 rows"), std::string::npos) << errorOf(j);
  j = spec("saltelli", 8, 1);
  EXPECT_NE(errorOf(j).find("/seeds/count: the saltelli design needs at least 2 seeds"), std::string::npos) << errorOf(j);
  j = spec("halton", 8);
  EXPECT_NE(errorOf(j).find("/uncertain/design: expected one of"), std::string::npos) << errorOf(j);
  j = spec("sobol", 8);
  j["uncertain"]["inputs"]["inlet.particles_per_step"] = {{"distribution", "uniform"}, {"range", {20, 30}}};
  EXPECT_NE(errorOf(j).find("/uncertain/inputs/inlet.particles_per_step/distribution: 'inlet.particles_per_step' takes "
                            "integers"),
            std::string::npos)
      << errorOf(j);
  j = spec("sobol", 8);
  j["uncertain"]["inputs"]["gas.superficial_velocity"] = {{"distribution", "uniform"}, {"range", {5, 6}}};
  EXPECT_NE(errorOf(j).find("is also a grid key"), std::string::npos) << errorOf(j);
  j = spec("sobol", 8);
  j["uncertain"]["inputs"]["particles.friction"] = {{"distribution", "normal"}, {"mean", 0.3}, {"sd", 0.0}};
  EXPECT_NE(errorOf(j).find("/uncertain/inputs/particles.friction/sd: expected a positive number"), std::string::npos)
      << errorOf(j);
  j = spec("sobol", 8);
  j["points"] = {{{"particles.density", 2000}}};
  EXPECT_NE(errorOf(j).find("/uncertain: a study draws its points from /uncertain or lists them in /points"),
            std::string::npos)
      << errorOf(j);
}

TEST(Uncertain, ChoiceInputsTakeOnlyTheirValues) {
  json j = spec("monte_carlo", 64);
  j["uncertain"]["inputs"]["inlet.particles_per_step"] = {{"distribution", "choice"}, {"values", {25, 50}},
                                                          {"weights", {3, 1}}};
  const Plan p = planOf(j);
  int n25 = 0, n50 = 0;
  for (const auto& pt : p.points) {
    const auto n = pt.values["inlet.particles_per_step"];
    ASSERT_TRUE(n.is_number_integer());
    (n == 25 ? n25 : n50)++;
    EXPECT_TRUE(n == 25 || n == 50);
  }
  // 64 samples x 2 velocities at weights 3:1: the share of 25 is 0.75 within Monte Carlo error.
  EXPECT_NEAR(n25 / 128.0, 0.75, 0.15);
}
