// index.json as one type (layout/StudyIndex.hpp): its writer and reader agree field for field, the
// reader names the file and the JSON path of what is wrong, checks each design sample's place
// against the Saltelli numbering of core/util/SampleDesign.hpp, and reads indexes of the size the
// ensemble plans (`riser analyze` of one over 16 MiB, through the built executable).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/util/Errors.hpp"
#include "core/util/SampleDesign.hpp"
#include "layout/StudyIndex.hpp"

using namespace riser::layout;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "riser-layout-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

json sampleIndex() {
  return {{"name", "demo"},
          {"program_version", "1.2.3"},
          {"grid_keys", {"gas.superficial_velocity"}},
          {"developed", {{"t_discard", 0.5}}},
          {"points", {{{"point_id", "p0"}, {"scene_hash", "abc"}, {"values", {{"gas.superficial_velocity", 5.0}}}}}},
          {"realizations",
           {{{"id", "r0"}, {"point_id", "p0"}, {"path", "runs/r0.h5"}, {"status", "done"}, {"scene_hash", "abc"},
             {"seed_index", 1}, {"seed", 42}, {"values", {{"gas.superficial_velocity", 5.0}}}},
            {{"id", "r1"}, {"point_id", "p0"}, {"path", "runs/r1.h5"}, {"status", "failed"}, {"scene_hash", "abc"},
             {"error", "diverged"}}}}};
}

std::string errorOf(const json& index) {
  try {
    parseStudyIndex(index, "results/demo/index.json");
  } catch (const riser::SceneError& e) {
    return e.what();
  }
  return "";
}

// "p" + n, appended: GCC 12's -Wrestrict misfires on a literal + std::string&&.
std::string named(const char* prefix, std::size_t n) {
  std::string s = prefix;
  s += std::to_string(n);
  return s;
}

// A Saltelli design of two inputs and two rows at one velocity, every field the writer knows set.
StudyIndex saltelliIndex() {
  StudyIndex s;
  s.name = "uq";
  s.program_version = "9.9";
  s.updated = "2026-12-22T00:00:00Z";
  s.analysis = {{"velocity_key", "gas.superficial_velocity"}};
  s.developed = {{"t_discard", 4.0}, {"z_min", 0.5}, {"z_max", 2.0}};
  s.warnings = {"a truncation"};
  s.grid_keys = {"gas.superficial_velocity", "particles.friction", "particles.restitution"};
  s.seed_count = 2;
  s.seed_root = 2026;
  s.uncertain_inputs = {"particles.restitution", "particles.friction"};
  for (std::size_t run = 0; run < riser::sampling::saltelliRuns(2, 2); ++run) {
    IndexPoint p;
    p.point_id = named("p", run);
    p.scene_hash = named("h", run);
    p.values = {{"gas.superficial_velocity", 5.5}, {"particles.restitution", 0.9 + 0.01 * run},
                {"particles.friction", 0.3 - 0.01 * run}};
    p.derived = {{"inlet.particles_per_step", 25}};
    p.sample = DesignSample{.run = run, .saltelli = riser::sampling::saltelliRole(2, run)};
    s.points.push_back(p);
    IndexRealization r;
    r.id = named("r", run);
    r.point_id = p.point_id;
    r.scene_hash = p.scene_hash;
    r.path = "runs/" + r.id + ".h5";
    r.seed_index = 1;
    r.seed = (std::uint64_t{1} << 62) + run;
    r.values = p.values;
    r.status = static_cast<RunStatus>(run % 4);
    if (r.status == RunStatus::Failed) r.error = "diverged";
    if (r.status == RunStatus::Done) {
      r.wall_time = 12.5;
      r.t_end = 20.0;
      r.t_discard = 14.0;
      r.result_hash = "continued";
    }
    if (run == 1) r.rejected = "runs/r1.h5: truncated";
    s.realizations.push_back(r);
  }
  return s;
}

}  // namespace

TEST(StudyIndex, ParsesWhatTheAnalysisReads) {
  const StudyIndex s = parseStudyIndex(sampleIndex(), "results/demo/index.json");
  ASSERT_TRUE(s.name);
  EXPECT_EQ(*s.name, "demo");
  EXPECT_EQ(s.program_version, "1.2.3");
  EXPECT_EQ(s.grid_keys, std::vector<std::string>{"gas.superficial_velocity"});
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_EQ(s.points[0].point_id, "p0");
  EXPECT_EQ(s.points[0].scene_hash, "abc");
  EXPECT_FALSE(s.points[0].sample);
  ASSERT_EQ(s.realizations.size(), 2u);
  EXPECT_EQ(s.realizations[0].seed, 42u);
  EXPECT_EQ(s.realizations[0].seed_index, 1);
  EXPECT_EQ(s.realizations[0].status, RunStatus::Done);
  EXPECT_EQ(s.realizations[1].status, RunStatus::Failed);
  EXPECT_EQ(s.realizations[1].error, "diverged");
  EXPECT_EQ(s.realizations[0].error, "");
  EXPECT_EQ(s.developed["t_discard"], 0.5);
  EXPECT_TRUE(s.analysis.is_null());
  EXPECT_TRUE(s.uncertain_inputs.empty());

  json bare = sampleIndex();
  bare.erase("name");
  bare.erase("program_version");
  EXPECT_FALSE(parseStudyIndex(bare, "x").name);
  EXPECT_EQ(parseStudyIndex(bare, "x").program_version, "");
}

TEST(StudyIndex, TheWriterAndTheReaderAgreeOnEveryField) {
  const StudyIndex s = saltelliIndex();
  const json j = toJson(s);
  EXPECT_EQ(j["counts"], json({{"missing", 2}, {"running", 2}, {"done", 2}, {"failed", 2}}));
  EXPECT_EQ(j["points"][2]["sample"], json({{"run", 2}, {"row", 0}, {"block", "AB"}, {"input", "particles.restitution"}}));
  EXPECT_EQ(j["points"][7]["sample"], json({{"run", 7}, {"row", 1}, {"block", "AB"}, {"input", "particles.friction"}}));
  const StudyIndex back = parseStudyIndex(j, "index.json");
  // Written again, the parsed index is the same document: no field is lost or respelt.
  EXPECT_EQ(toJson(back), j);
  ASSERT_EQ(back.points.size(), s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) EXPECT_EQ(back.points[i].sample, s.points[i].sample) << i;
  EXPECT_EQ(back.realizations[2].fileHash(), "continued");
  EXPECT_EQ(back.realizations[0].fileHash(), "h0");
  // A plan has no statuses, counts or time stamp.
  const json plan = planJson(s);
  EXPECT_FALSE(plan.contains("counts") || plan.contains("updated") || plan["realizations"][0].contains("status"));
}

TEST(StudyIndex, AnOldIndexGetsItsSaltelliInputsFromTheBlocks) {
  json j = toJson(saltelliIndex());
  j.erase("uncertain_inputs");
  EXPECT_EQ(parseStudyIndex(j, "index.json").uncertain_inputs,
            (std::vector<std::string>{"particles.restitution", "particles.friction"}));
}

TEST(StudyIndex, ErrorsNameTheFileAndPath) {
  json i = sampleIndex();
  i["grid_keys"] = "gas.superficial_velocity";
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /grid_keys: expected an array of strings");
  i = sampleIndex();
  i.erase("realizations");
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /realizations: missing or not an array");
  i = sampleIndex();
  i["realizations"][1]["status"] = "lost";
  EXPECT_EQ(errorOf(i),
            "results/demo/index.json: /realizations/1/status: unknown status 'lost' (valid: done, failed, missing, running)");
  i = sampleIndex();
  i["realizations"][0]["seed"] = "42";
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /realizations/0/seed: expected an integer in [0, 9223372036854775807]");
  i = sampleIndex();
  i["realizations"][0]["seed"] = -1;
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /realizations/0/seed: expected an integer in [0, 9223372036854775807]");
  i = sampleIndex();
  i["realizations"][0]["t_end"] = -1;
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /realizations/0/t_end: expected a number >= 0 [s]");
  i = sampleIndex();
  i["points"][0].erase("point_id");
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /points/0/point_id: missing");
  i = sampleIndex();
  i["name"] = 3;
  EXPECT_EQ(errorOf(i), "results/demo/index.json: /name: expected a string");

  // A sample whose run is not its row and block in the Saltelli numbering, or names no input.
  json s = toJson(saltelliIndex());
  s["points"][3]["sample"]["run"] = 4;
  EXPECT_EQ(errorOf(s), "results/demo/index.json: /points/3/sample: run 4 is not row 0, block AB of a Saltelli design "
                        "of 2 inputs");
  s = toJson(saltelliIndex());
  s["points"][3]["sample"]["input"] = "walls.friction";
  EXPECT_EQ(errorOf(s), "results/demo/index.json: /points/3/sample/input: 'walls.friction' is not one of "
                        "/uncertain_inputs");
  s = toJson(saltelliIndex());
  s["points"][3]["sample"]["block"] = "C";
  EXPECT_EQ(errorOf(s), "results/demo/index.json: /points/3/sample/block: expected \"A\", \"B\" or \"AB\", got \"C\"");
}

TEST(StudyIndex, ReadsAFile) {
  TempDir tmp;
  const auto path = (tmp.path / "index.json").string();
  std::ofstream(path) << sampleIndex().dump();
  EXPECT_EQ(readStudyIndex(path).realizations.size(), 2u);
  std::ofstream(path) << "{not json";
  try {
    readStudyIndex(path);
    FAIL();
  } catch (const riser::SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": not valid JSON: ", 0), 0u) << e.what();
  }
  std::ofstream(path) << "[]";
  EXPECT_THROW(readStudyIndex(path), riser::SceneError);
}

// docs/STUDY_LAYOUT.md promises indexes up to 1 GiB (10^6 realizations); a spec's 16 MiB cap held
// only about 28000. `riser analyze` of a planned, not yet run study whose index is over 16 MiB
// reads it and reports every realization as missing.
TEST(StudyIndex, RiserAnalyzeReadsAnIndexOver16MiB) {
  TempDir tmp;
  const fs::path study = tmp.path / "results" / "big";
  fs::create_directories(study / "runs");
  std::ofstream(tmp.path / "big.json") << R"({"name": "big", "scene": "paper", "grid": {"gas.superficial_velocity": [5.0]}})";
  StudyIndex s;
  s.name = "big";
  s.grid_keys = {"gas.superficial_velocity"};
  s.developed = {{"t_discard", 1.0}, {"z_min", 0.5}, {"z_max", 2.0}};
  IndexPoint p;
  p.point_id = "p0";
  p.scene_hash = "h0";
  p.values = {{"gas.superficial_velocity", 5.0}};
  s.points.push_back(p);
  const std::size_t n = 40000;
  for (std::size_t i = 0; i < n; ++i) {
    IndexRealization r;
    r.id = named("r", i);
    r.point_id = "p0";
    r.scene_hash = "h0";
    r.path = "runs/" + r.id + ".h5";
    r.seed_index = static_cast<int>(i);
    r.seed = (std::uint64_t{1} << 62) + i;
    r.values = {{"gas.superficial_velocity", 5.0}, {"padding", std::string(300, 'x')}};
    s.realizations.push_back(r);
  }
  {
    std::ofstream out(study / "index.json");
    out << toJson(s).dump(1);
  }
  ASSERT_GT(fs::file_size(study / "index.json"), std::uintmax_t{16} << 20);
  const std::string cmd = "cd '" + tmp.path.string() + "' && '" RISER_BIN "' analyze big.json --results results --quiet"
                          " >out.txt 2>err.txt";
  const int rc = std::system(cmd.c_str());
  std::ifstream err(tmp.path / "err.txt");
  const std::string errText((std::istreambuf_iterator<char>(err)), {});
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 0) << errText;
  std::ifstream report(study / "report" / "report.json");
  ASSERT_TRUE(report.good()) << errText;
  const json r = json::parse(report);
  EXPECT_EQ(r["not_done"].size(), n);
}
