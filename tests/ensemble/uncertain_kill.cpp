// Kill, resume and extend of studies whose points are drawn by an `uncertain` block (docs/ENSEMBLE.md,
// "Uncertain inputs"), with the real simulator on a tiny scene: (a) a Sobol'-sequence study whose
// runner is killed partway resumes to files bitwise equal to an uninterrupted study's; (b) raising
// its `samples` runs only the new realizations and leaves every old file as it was (same inode,
// modification time and bytes); (c) the same for a Saltelli design whose rows are raised (the runs
// of N rows are a prefix of those of more rows).
#include <gtest/gtest.h>
#include <sys/stat.h>


#include "Support.hpp"

using namespace ens_test;

namespace {

//! tinySpec at one velocity, with restitution and particle friction drawn by `design`.
json uncertainSpec(const std::string& name, const std::string& design, int samples, double t_end) {
  json s = tinySpec(name, t_end, {5.0}, 2, 5);
  s["uncertain"] = {{"inputs",
                     {{"particles.restitution", {{"distribution", "uniform"}, {"range", {0.9, 0.98}}}},
                      {"particles.friction", {{"distribution", "uniform"}, {"range", {0.2, 0.4}}}}}},
                    {"design", design},
                    {"samples", samples},
                    {"seed", 3}};
  return s;
}

//! What must not change about a file: inode, modification time (ns), size and bytes.
struct FileState {
  ino_t inode = 0;
  long long mtime_ns = 0;
  std::string bytes;
  bool operator==(const FileState&) const = default;
};
FileState stateOf(const std::string& path) {
  FileState f;
  struct stat sb {};
  if (::stat(path.c_str(), &sb) != 0) return f;
  f.inode = sb.st_ino;
  f.mtime_ns = static_cast<long long>(sb.st_mtim.tv_sec) * 1000000000LL + sb.st_mtim.tv_nsec;
  std::ifstream in(path, std::ios::binary);
  f.bytes.assign(std::istreambuf_iterator<char>(in), {});
  return f;
}

//! Every realization file and record of a study (runs/<id>.h5 and runs/<id>.json), by path.
std::map<std::string, FileState> snapshot(const std::string& study, const json& index) {
  std::map<std::string, FileState> out;
  for (const auto& r : index["realizations"]) {
    const std::string h5 = study + "/" + r["path"].get<std::string>();
    out[h5] = stateOf(h5);
    const std::string rec = h5.substr(0, h5.size() - 3) + ".json";
    out[rec] = stateOf(rec);
  }
  return out;
}

//! Raises the study to `spec` and checks that only the new realizations run and the old files stay.
void extend(const std::string& spec, const std::string& results, const std::string& study, std::size_t before,
            std::size_t after) {
  const json old = readJson(study + "/index.json");
  ASSERT_EQ(old["counts"]["done"], before);
  const auto files = snapshot(study, old);
  for (const auto& [path, f] : files) ASSERT_FALSE(f.bytes.empty()) << path;
  auto run = sh(riser() + " study run " + q(spec) + " --results " + q(results) + " --jobs 2");
  ASSERT_EQ(run.rc, 0) << run.out;
  EXPECT_NE(run.out.find("running " + std::to_string(after - before) + " of " + std::to_string(after) + " realizations"),
            std::string::npos)
      << run.out;
  const json now = readJson(study + "/index.json");
  EXPECT_EQ(now["counts"]["done"], after);
  // The old realizations are still planned under the same ids and points, and untouched.
  std::set<std::string> ids;
  for (const auto& r : now["realizations"]) ids.insert(r["id"].get<std::string>());
  for (const auto& r : old["realizations"]) EXPECT_TRUE(ids.count(r["id"].get<std::string>())) << r["id"];
  for (const auto& [path, f] : files) EXPECT_TRUE(stateOf(path) == f) << path << " changed";
}

}  // namespace

TEST(UncertainKill, SobolStudyKilledResumesBitwiseAndMoreSamplesRunOnlyTheNewOnes) {
  Scratch s("unc-kill");
  // 4 Sobol' samples x 2 seeds = 8 realizations of ~0.3 s each.
  const std::string spec = writeSpec(s, "u.json", uncertainSpec("u", "sobol", 4, 0.15));
  const std::string killed = s.path("killed"), clean = s.path("clean");

  pid_t pid = spawn({RISER_BIN, "study", "run", spec, "--results", killed, "--jobs", "2"}, s.path("killed.log"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(killRunnerAfter(pid, killed + "/u/runs", 3));  // some, not all, realizations done

  json idx = json::parse(sh(riser() + " study status " + q(spec) + " --results " + q(killed) + " --json").out);
  const int n_done = idx["counts"]["done"], n_missing = idx["counts"]["missing"];
  EXPECT_GE(n_done, 1);
  EXPECT_LT(n_done, 8) << "the kill came too late to test anything";
  EXPECT_EQ(n_done + n_missing, 8);  // a killed realization is missing, not running or failed
  std::printf("killed with %d of 8 realizations done\n", n_done);
  for (const auto& p : idx["points"]) EXPECT_TRUE(p["sample"].contains("run")) << p.dump();

  auto resume = sh(riser() + " study run " + q(spec) + " --results " + q(killed) + " --jobs 2");
  ASSERT_EQ(resume.rc, 0) << resume.out;
  EXPECT_NE(resume.out.find("running " + std::to_string(8 - n_done) + " of 8"), std::string::npos) << resume.out;
  EXPECT_EQ(countFiles(killed + "/u/runs", ".part"), 0u);

  auto ref = sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 2");
  ASSERT_EQ(ref.rc, 0) << ref.out;
  const json done = readJson(killed + "/u/index.json");
  ASSERT_EQ(done["counts"]["done"], 8);
  EXPECT_EQ(compareStudies(killed + "/u", clean + "/u", done), "");
  // Not vacuous: the files hold datasets, and different input samples differ.
  const auto& rz = done["realizations"];
  EXPECT_GT(datasetBytes(killed + "/u/" + rz[0]["path"].get<std::string>()).size(), 10u);
  EXPECT_NE(rz[0]["point_id"], rz[2]["point_id"]);
  EXPECT_NE(compareDatasets(killed + "/u/" + rz[0]["path"].get<std::string>(), killed + "/u/" + rz[2]["path"].get<std::string>()),
            "");

  // (b) 8 samples: the first 4 are the same points (the sequence's prefix); only 8 new realizations run.
  writeSpec(s, "u.json", uncertainSpec("u", "sobol", 8, 0.15));
  extend(spec, killed, killed + "/u", 8, 16);
  // The uninterrupted study grown the same way holds the same 16 files.
  auto ref8 = sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 2");
  ASSERT_EQ(ref8.rc, 0) << ref8.out;
  EXPECT_EQ(compareStudies(killed + "/u", clean + "/u", readJson(killed + "/u/index.json")), "");
}

TEST(UncertainKill, MoreSaltelliRowsRunOnlyTheNewRows) {
  Scratch s("unc-salt");
  // 8 rows x (2 inputs + 2) runs x 2 seeds = 64 short realizations; 10 rows add 16.
  const std::string spec = writeSpec(s, "s.json", uncertainSpec("s", "saltelli", 8, 0.02));
  const std::string results = s.path("res");
  auto first = sh(riser() + " study run " + q(spec) + " --results " + q(results) + " --jobs 2");
  ASSERT_EQ(first.rc, 0) << first.out;
  const json old = readJson(results + "/s/index.json");
  writeSpec(s, "s.json", uncertainSpec("s", "saltelli", 10, 0.02));
  extend(spec, results, results + "/s", 64, 80);
  // The runs of 8 rows are the first 32 of 10 rows', with the same roles and points.
  const json now = readJson(results + "/s/index.json");
  std::map<long long, json> byRun;
  for (const auto& p : now["points"]) byRun[p["sample"]["run"].get<long long>()] = p;
  ASSERT_EQ(byRun.size(), 40u);
  for (const auto& p : old["points"]) {
    const json& n = byRun.at(p["sample"]["run"].get<long long>());
    EXPECT_EQ(n["point_id"], p["point_id"]);
    EXPECT_EQ(n["sample"], p["sample"]);
  }
}
