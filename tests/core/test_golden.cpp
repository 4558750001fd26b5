// Golden fingerprints: short runs of the paper's riser (Nanbu and NTC, CIC weighting, each of the
// five integrators, one-way coupling), the box and the single particle through `riser run`, every HDF5
// dataset hashed (FNV-1a over its stored bytes) and compared with tests/core/golden/fingerprints.json.
// A change that alters any result bit shows up here by dataset name: a refactoring (docs/ARCHITECTURE.md,
// "one paper step per file") must leave them all unchanged; a change meant to alter results updates
// the file (RISER_GOLDEN_WRITE=1 ./riser_test_core_test_golden) and says why in its commit.
// The fingerprints are per platform (compiler, C library, CPU architecture, AVX2 or not): libm and
// the compiler may round differently elsewhere, where the test skips and prints what to record;
// with RISER_GOLDEN_REQUIRED=1 (set by .ci/run) it fails instead, with the same message, so CI
// never passes without having compared anything.
// A second test resumes the paper case from a checkpoint written half-way and expects the same
// fingerprints as the uninterrupted run. Without the AVX2 clones (-DRISER_NO_CLONES, the
// `noclones` preset) the same platform key must give the same fingerprints (docs/DETERMINISM.md).
#include <gtest/gtest.h>

#include <gnu/libc-version.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>
#include <map>
#include <string>

#include "core/util/Hash.hpp"
#include "core/util/Isa.hpp"
#include "tests/core/support_compare.hpp"
#include "tests/core/support_run.hpp"

namespace {

using nlohmann::json;

struct Case {
  const char* name;
  const char* scene;
  const char* sets;  // riser run --set arguments
};

const Case kCases[] = {
    {"paper", "paper", "--set run.t_end=0.1 --set output.field_interval=0.02"},
    {"paper_ntc_cic", "paper",
     "--set run.t_end=0.1 --set output.field_interval=0.02 --set numerics.collision_scheme=\"ntc\" "
     "--set gas.weighting=\"cic\""},
    {"paper_cvode_one_way", "paper",
     "--set run.t_end=0.05 --set output.field_interval=0.025 --set numerics.integrator=\"cvode\" "
     "--set gas.coupling=\"one_way\""},
    {"paper_semi_implicit", "paper",
     "--set run.t_end=0.05 --set output.field_interval=0.025 --set numerics.integrator=\"semi_implicit\""},
    {"paper_rk2", "paper", "--set run.t_end=0.05 --set output.field_interval=0.025 --set numerics.integrator=\"rk2\""},
    {"paper_exponential", "paper",
     "--set run.t_end=0.05 --set output.field_interval=0.025 --set numerics.integrator=\"exponential\""},
    {"box", "box", "--set run.t_end=0.05"},
    {"particle", "particle", ""},
};

std::string platform() {
  std::string p = std::string("gcc-") + __VERSION__ + "/glibc-" + gnu_get_libc_version();
#if defined(__x86_64__)
  p += "/x86_64";
  __builtin_cpu_init();
  p += __builtin_cpu_supports("avx2") ? "+avx2" : "";
#elif defined(__aarch64__)
  p += "/aarch64";
#endif
  return p;
}

json fingerprint(const std::string& file) {
  json out = json::object();
  for (const auto& [name, bytes] : riser::test::datasetBytes(file)) out[name] = riser::hex16(riser::fnv1a64(bytes));
  return out;
}

//! The recorded fingerprints; RISER_GOLDEN_STORE names another file (the test of the refusal below).
const std::string kStore = std::getenv("RISER_GOLDEN_STORE")
                               ? std::string(std::getenv("RISER_GOLDEN_STORE"))
                               : std::string(RISER_SOURCE_DIR) + "/tests/core/golden/fingerprints.json";

json readStore() {
  std::ifstream in(kStore);
  if (!in) return json::object();
  try {
    json j = json::parse(in);
    return j.is_object() ? j : json::object();
  } catch (const json::exception&) {
    return json::object();
  }
}

//! Why there is nothing to compare with on this platform, and how to record it.
std::string notRecorded(const std::string& key) {
  return "no golden fingerprints recorded for platform " + key + " in " + kStore +
         " (record them with RISER_GOLDEN_WRITE=1 build/bin/riser_test_core_test_golden "
         "--gtest_filter=Golden.EveryDatasetOfTheReferenceRunsIsUnchanged, check the run is the "
         "intended one, and commit the file)";
}

bool required() {
  const char* r = std::getenv("RISER_GOLDEN_REQUIRED");
  return r && std::string(r) == "1";
}

//! Why the comparisons cannot run here ("" when they can): fingerprints being written, or none
//! recorded for this platform.
std::string unavailable(const json& store, const std::string& key) {
  if (std::getenv("RISER_GOLDEN_WRITE")) return "writing fingerprints: nothing to compare";
  if (!store.contains(key)) return notRecorded(key);
  return "";
}

}  // namespace

// The one guard of the comparisons: skip when they cannot run, but fail instead when CI requires
// the fingerprints (RISER_GOLDEN_REQUIRED=1) and they are missing. A macro because GTEST_SKIP and
// FAIL return from the test body.
#define RISER_GOLDEN_GUARD(store, key)                                                          \
  if (const std::string why_ = unavailable(store, key); !why_.empty()) {                        \
    if (required() && !std::getenv("RISER_GOLDEN_WRITE"))                                       \
      FAIL() << why_ << "; RISER_GOLDEN_REQUIRED=1 makes this a failure";                       \
    GTEST_SKIP() << why_;                                                                       \
  }

TEST(Golden, EveryDatasetOfTheReferenceRunsIsUnchanged) {
  riser::test::TempDir dir;
  json now = json::object();
  for (const Case& c : kCases) {
    std::string out = dir.file(std::string(c.name) + ".h5"), err;
    int rc = riser::test::runCli(std::string("run ") + c.scene + " " + c.sets + " --seed 20261215 --quiet --out " + out, &err);
    ASSERT_EQ(rc, 0) << c.name << ": " << err;
    now[c.name] = fingerprint(out);
    ASSERT_FALSE(now[c.name].empty()) << c.name << ": no datasets in " << out;
  }
  json store = readStore();
  const std::string key = platform();
  if (std::getenv("RISER_GOLDEN_WRITE")) {
    store[key] = now;
    std::ofstream(kStore) << store.dump(1) << "\n";
    GTEST_SKIP() << "wrote the fingerprints of " << key << " to " << kStore;
  }
  RISER_GOLDEN_GUARD(store, key)
  const json& want = store[key];
  for (const Case& c : kCases) {
    ASSERT_TRUE(want.contains(c.name)) << c.name << " not recorded for " << key;
    for (auto it = want[c.name].begin(); it != want[c.name].end(); ++it) {
      ASSERT_TRUE(now[c.name].contains(it.key())) << c.name << ": dataset " << it.key() << " is gone";
      EXPECT_EQ(now[c.name][it.key()], it.value()) << c.name << ": dataset " << it.key() << " changed";
    }
    for (auto it = now[c.name].begin(); it != now[c.name].end(); ++it)
      EXPECT_TRUE(want[c.name].contains(it.key())) << c.name << ": new dataset " << it.key() << " (not recorded)";
  }
}

// The paper case stopped half-way with a checkpoint, then resumed through `riser run --resume`:
// every dataset as in the uninterrupted run's recorded fingerprints.
TEST(Golden, ResumedFromACheckpointGivesTheUninterruptedFingerprints) {
  const json store = readStore();
  const std::string key = platform();
  RISER_GOLDEN_GUARD(store, key)
  riser::test::TempDir dir;
  const std::string half = dir.file("half.h5"), ckpt = dir.file("half.ckpt"), out = dir.file("resumed.h5");
  std::string err;
  ASSERT_EQ(riser::test::runCli("run paper --set run.t_end=0.05 --set output.field_interval=0.02 --seed 20261215 "
                                "--quiet --out " + half + " --checkpoint " + ckpt, &err),
            0)
      << err;
  ASSERT_EQ(riser::test::runCli("run --resume " + ckpt + " --set run.t_end=0.1 --quiet --out " + out, &err), 0) << err;
  const json now = fingerprint(out);
  const json& want = store[key]["paper"];
  for (auto it = want.begin(); it != want.end(); ++it) {
    ASSERT_TRUE(now.contains(it.key())) << "dataset " << it.key() << " is missing after the resume";
    EXPECT_EQ(now[it.key()], it.value()) << "dataset " << it.key() << " differs after the resume";
  }
  EXPECT_EQ(now.size(), want.size());
}

// Threads inside one realization change no bit: every reference case at 2, 3 and 4 threads has
// the fingerprints recorded for the serial run (docs/DETERMINISM.md), and a run checkpointed with
// 3 threads and resumed with 2 has the uninterrupted serial run's.
TEST(Golden, EveryThreadCountGivesTheSerialFingerprints) {
  const json store = readStore();
  const std::string key = platform();
  RISER_GOLDEN_GUARD(store, key)
  const json& want = store[key];
  riser::test::TempDir dir;
  for (int threads : {2, 3, 4})
    for (const Case& c : kCases) {
      SCOPED_TRACE(std::string(c.name) + " with " + std::to_string(threads) + " threads");
      std::string out = dir.file(std::string(c.name) + "_t" + std::to_string(threads) + ".h5"), err;
      ASSERT_EQ(riser::test::runCli(std::string("run ") + c.scene + " " + c.sets + " --seed 20261215 --quiet --threads " +
                                        std::to_string(threads) + " --out " + out,
                                    &err),
                0)
          << err;
      EXPECT_EQ(fingerprint(out), want[c.name]);
    }
  const std::string half = dir.file("half.h5"), ckpt = dir.file("half.ckpt"), out = dir.file("resumed.h5");
  std::string err;
  ASSERT_EQ(riser::test::runCli("run paper --set run.t_end=0.05 --set output.field_interval=0.02 --seed 20261215 "
                                "--quiet --threads 3 --out " + half + " --checkpoint " + ckpt, &err),
            0)
      << err;
  ASSERT_EQ(riser::test::runCli("run --resume " + ckpt + " --set run.t_end=0.1 --quiet --threads 2 --out " + out, &err), 0)
      << err;
  EXPECT_EQ(fingerprint(out), want["paper"]);
}

// Every instruction-set path gives the recorded bits (docs/DETERMINISM.md, "Instruction-set paths"):
// each reference case run with RISER_ISA = baseline, avx2 and avx512 (each path this processor can
// run; the others are named in the output), the paper case also with 3 threads, has the
// fingerprints recorded for the platform, and each file names the path that ran.
TEST(Golden, EveryInstructionSetPathGivesTheRecordedFingerprints) {
  const json store = readStore();
  const std::string key = platform();
  RISER_GOLDEN_GUARD(store, key)
  const json& want = store[key];
  riser::test::TempDir dir;
  int compared = 0;
  for (riser::Isa isa : {riser::Isa::Baseline, riser::Isa::Avx2, riser::Isa::Avx512}) {
    const std::string name = riser::isaName(isa);
    if (!riser::isaSupported(isa)) {
      std::printf("[ note     ] this processor cannot run the %s path: not compared here\n", name.c_str());
      continue;
    }
    ::setenv("RISER_ISA", name.c_str(), 1);
    for (const Case& c : kCases)
      for (int threads : {1, 3}) {
        if (threads == 3 && std::string(c.name) != "paper") continue;
        SCOPED_TRACE(std::string(c.name) + " on the " + name + " path with " + std::to_string(threads) + " threads");
        std::string out = dir.file(std::string(c.name) + "_" + name + "_t" + std::to_string(threads) + ".h5"), err;
        ASSERT_EQ(riser::test::runCli(std::string("run ") + c.scene + " " + c.sets + " --seed 20261215 --quiet --threads " +
                                          std::to_string(threads) + " --out " + out,
                                      &err),
                  0)
            << err;
        EXPECT_EQ(fingerprint(out), want[c.name]);
        // A build with one path (RISER_NO_CLONES) runs the baseline whatever RISER_ISA names.
        EXPECT_EQ(riser::h5::File::openRead(out).readStringAttribute("/", "isa"), RISER_ONE_ISA ? "baseline" : name);
        ++compared;
      }
    ::unsetenv("RISER_ISA");
  }
  EXPECT_GE(compared, 1 + static_cast<int>(std::size(kCases)));  // at least the baseline path, every case
}

// A path that does not exist is refused before anything runs: exit 2, the variable named with
// what was expected, no output file.
TEST(IsaPath, AnUnknownPathIsRefusedNamingRiserIsa) {
  riser::test::TempDir dir;
  const std::string out = dir.file("never.h5");
  ::setenv("RISER_ISA", "avx1024", 1);
  std::string err;
  const int rc = riser::test::runCli("run particle --seed 1 --quiet --out " + out, &err);
  ::unsetenv("RISER_ISA");
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("RISER_ISA = 'avx1024': expected baseline, avx2 or avx512"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Without fingerprints for the platform the comparisons skip, unless RISER_GOLDEN_REQUIRED=1 (CI):
// then they fail, naming the platform key and how to record one. Run on this executable itself
// with an empty store.
TEST(Golden, AMissingPlatformFailsWhenRequired) {
  riser::test::TempDir dir;
  const std::string store = dir.file("empty.json"), log = dir.file("log.txt");
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::ofstream(store) << "{}\n";
  auto run = [&](const std::string& required) {
    const std::string cmd = "RISER_GOLDEN_STORE='" + store + "' RISER_GOLDEN_REQUIRED=" + required +
                            " '" + self + "' --gtest_filter=Golden.ResumedFromACheckpointGivesTheUninterruptedFingerprints"
                            " >'" + log + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::make_pair(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text);
  };
  const auto [rcRequired, textRequired] = run("1");
  EXPECT_NE(rcRequired, 0) << textRequired;
  EXPECT_NE(textRequired.find("no golden fingerprints recorded for platform " + platform()), std::string::npos)
      << textRequired;
  EXPECT_NE(textRequired.find("RISER_GOLDEN_WRITE=1"), std::string::npos) << textRequired;
  const auto [rcOptional, textOptional] = run("0");
  EXPECT_EQ(rcOptional, 0) << textOptional;
  EXPECT_NE(textOptional.find("SKIPPED"), std::string::npos) << textOptional;
}
