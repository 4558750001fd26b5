#pragma once
// The Ishigami function through the real study pipeline (tests/analysis/test_uncertain_pipeline*.cpp):
// a spec file with a Saltelli design over three scene keys, planned by the real `riser` binary
// (`riser study makefile` writes index.json), a synthetic realization file per planned realization
// whose hold-up `mean_c` is an affine image of Ishigami(x) plus seed noise, recorded as done the
// way the runner records a success, then the real `riser analyze` and its report.json.
//
// Truth. x = the three sampled key values mapped linearly from their ranges to [-pi, pi]^3 (each
// uniform there, as the keys are uniform on their ranges), f = Ishigami(x) with a = 7, b = 0.1, and
// a realization's output Y = f(x) + sigma z, z ~ N(0, 1) from a counter-based hash of its seed.
// The file's solid fraction is uniform, c = kC0 + kC1 Y in every cell and snapshot, so its
// `mean_c` is c (up to rounding) and every index of c is that of Y (an affine map changes no
// variance ratio). The classical decomposition of f (Saltelli et al. 2008, The Primer, §1.2.10):
//   V_1 = b pi^4 / 5 + b^2 pi^8 / 50 + 1/2 = 4.3459,  V_2 = a^2 / 8 = 6.1250,  V_3 = 0,
//   V_13 = 8 b^2 pi^8 / 225 = 3.3737 (the only interaction),  V_f = V_1 + V_2 + V_13 = 13.8446.
// The noise is independent of x and has E[Var(Y | X)] = sigma^2, so Var(Y) = V_f + sigma^2 and the
// indices `riser analyze` reports (relative to Var(Y), docs/SENSITIVITY.md) are
//   S_i = V_i / (V_f + sigma^2),  S_Ti = V_Ti / (V_f + sigma^2) with V_T1 = V_1 + V_13,
//   V_T2 = V_2, V_T3 = V_13,  seed share = sigma^2 / (V_f + sigma^2).
// sigma^2 = V_f / 4 gives a seed share of 0.2, and every index is 0.8 times its classical value:
//   S = (0.2511, 0.3539, 0), S_T = (0.4461, 0.3539, 0.1950), seed share 0.2.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/common/Shell.hpp"
#include "core/util/Hash.hpp"
#include "sobol_common.hpp"
#include "support_synthetic.hpp"

namespace pipeline {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kSeedShare = 0.2;
constexpr double kC0 = 0.05, kC1 = 0.001;  // c = kC0 + kC1 Y: in [0.02, 0.09] for |z| < 8.7 (all doubles)
constexpr int kSeeds = 2;

//! The three uncertain scene keys, their ranges, and the Ishigami coordinate each one is.
struct Key {
  const char* name;
  double lo, hi;
};
inline const std::array<Key, 3> kKeys = {{{"particles.restitution", 0.9, 0.98},
                                          {"particles.friction", 0.2, 0.4},
                                          {"walls.friction", 0.1, 0.5}}};

using test_support::Result;
using test_support::sh;
using test_support::q;

inline json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

//! The study spec: a Saltelli design with a Sobol' base over the three keys, N rows, 2 seeds, no
//! grid (one group), the chosen output only. Few per-point bootstrap resamples: the per-point
//! summaries of 2 seeds are not what is tested, and 2000 of them for thousands of points cost time.
inline json spec(std::size_t rows, const json& outputs = json::array({"mean_c"})) {
  json inputs = json::object();
  for (const auto& k : kKeys) inputs[k.name] = {{"distribution", "uniform"}, {"range", {k.lo, k.hi}}};
  return {{"name", "ishigami"},
          {"scene", "paper"},
          {"uncertain", {{"inputs", inputs}, {"design", "saltelli"}, {"base", "sobol"}, {"samples", rows}, {"seed", 7}}},
          {"seeds", {{"count", kSeeds}, {"root", 2024}}},
          // extend_to = the paper scene's run.t_end (10 s): the synthetic files are final as written.
          {"developed", {{"t_discard", 0.0}, {"z_min", 0.0}, {"z_max", 2.0}, {"extend_to", 10.0}}},
          {"analysis", {{"sensitivity_outputs", outputs}, {"bootstrap", {{"resamples", 50}}}}}};
}

//! Standard normal from two counter-based 53-bit uniforms of the seed (Box-Muller).
inline double gaussianOf(std::uint64_t seed) {
  const double u1 = ((riser::hashCombine(seed, 1) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = ((riser::hashCombine(seed, 2) >> 11) + 0.5) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

//! Y of a realization from its point's values and its seed.
inline double outputOf(const sobtest::Problem& p, const json& values, std::uint64_t seed) {
  double x[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const double v = values.at(kKeys[i].name).get<double>();
    x[i] = -std::numbers::pi + 2 * std::numbers::pi * (v - kKeys[i].lo) / (kKeys[i].hi - kKeys[i].lo);
  }
  return p.f(x) + std::sqrt(p.var_seed) * gaussianOf(seed);
}

//! Writes the synthetic result of every realization of the index that is not done yet, and its
//! record of success as the runner writes it (docs/STUDY_LAYOUT.md: status done, exit status 0, the
//! planned scene hash and seed, the file's size). Returns how many it wrote.
inline std::size_t writeMissing(const sobtest::Problem& p, const fs::path& study, const json& index) {
  std::size_t n = 0;
  for (const auto& r : index["realizations"]) {
    if (r["status"] == "done") continue;
    const std::uint64_t seed = r["seed"].get<std::uint64_t>();
    const double c = kC0 + kC1 * outputOf(p, r["values"], seed);
    synth::Run run;
    run.ny = 2;
    run.nz = 4;
    run.times = {0.1, 0.2, 0.3, 0.4};
    run.field = [c](int, int, int) { return c; };
    run.kappa = 1e-5;  // ~5000 simulated particles per cell
    run.scene_hash = r["scene_hash"].get<std::string>();
    run.seed = static_cast<long long>(seed);
    const fs::path h5 = study / r["path"].get<std::string>();
    synth::writeRealization(h5.string(), run);
    const json rec = {{"id", r["id"]},
                      {"study", index["name"]},
                      {"point_id", r["point_id"]},
                      {"seed_index", r["seed_index"]},
                      {"seed", seed},
                      {"values", r["values"]},
                      {"scene_hash", r["scene_hash"]},
                      {"program_version", "synthetic (tests/analysis/uncertain_pipeline_common.hpp)"},
                      {"attempt", 1},
                      {"status", "done"},
                      {"wall_time", 0.0},
                      {"exit_status", 0},
                      {"h5_size", static_cast<std::int64_t>(fs::file_size(h5))}};
    fs::path record = h5;
    record.replace_extension(".json");
    std::ofstream(record) << rec.dump();
    ++n;
  }
  return n;
}

//! One input_sensitivity entry of report.json, read back.
struct Estimates {
  std::size_t rows_used = 0;
  std::array<double, 7> value{}, lo{}, hi{}, truth{};  // S_1..3, S_T1..3, seed share
  double mae() const {
    double s = 0;
    for (std::size_t k = 0; k < 7; ++k) s += std::fabs(value[k] - truth[k]);
    return s / 7;
  }
};
inline const char* statName(std::size_t k) {
  static const char* names[] = {"S_1", "S_2", "S_3", "S_T1", "S_T2", "S_T3", "seed"};
  return names[k];
}

//! The study at N rows in `results` (grown from a smaller N there, if any: the runs of N rows are a
//! prefix of those of more rows, so only the new rows' files are written), analysed; the mean_c entry.
inline Estimates runAt(const sobtest::Problem& p, const fs::path& work, std::size_t rows, std::string* log) {
  const std::string bin = RISER_BIN;
  const fs::path specPath = work / "ishigami.json", results = work / "results", study = results / "ishigami";
  std::ofstream(specPath) << spec(rows).dump(1);
  const std::string args = " " + q(specPath.string()) + " --results " + q(results.string());
  Estimates e;
  // The real program plans the study and writes index.json (and Makefile.generated); it runs nothing.
  auto planned = sh(q(bin) + " study makefile" + args);
  EXPECT_EQ(planned.rc, 0) << planned.out;
  if (planned.rc != 0) return e;
  json index = readJson(study / "index.json");
  const std::size_t total = index["realizations"].size();
  EXPECT_EQ(total, rows * 5 * kSeeds);
  const std::size_t written = writeMissing(p, study, index);
  // Its rescan believes the records (and checks each file) as for a real run's.
  auto rescanned = sh(q(bin) + " study makefile" + args);
  EXPECT_EQ(rescanned.rc, 0) << rescanned.out;
  index = readJson(study / "index.json");
  EXPECT_EQ(index["counts"]["done"].get<std::size_t>(), total) << index["counts"].dump();
  // No plots: their time is not what is tested.
  const auto t0 = std::chrono::steady_clock::now();
  auto analyzed = sh("RISER_GNUPLOT=/nonexistent " + q(bin) + " analyze" + args + " --quiet");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(analyzed.rc, 0) << analyzed.out;
  if (log) {
    char b[160];
    std::snprintf(b, sizeof b, "N = %zu: %zu realizations (%zu written now), analyze %.1f s\n", rows, total, written, secs);
    *log += b;
  }
  const json report = readJson(study / "report" / "report.json");
  EXPECT_EQ(report["counts"]["included"].get<std::size_t>(), total);
  EXPECT_EQ(report["counts"]["not_developed"], 0);
  const json& all = report["input_sensitivity"];
  EXPECT_EQ(all.size(), 1u) << "only the chosen output: " << all.dump().substr(0, 400);
  if (all.empty()) return e;
  const json& s = all[0];
  EXPECT_EQ(s["output"], "mean_c");
  EXPECT_EQ(s["rows_planned"], rows);
  e.rows_used = s["rows_used"];
  if (!s.contains("indices")) {
    ADD_FAILURE() << "no indices: " << s["why_not"];
    return e;
  }
  const json& x = s["indices"];
  const double varY = p.varTotal();
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string key = kKeys[i].name;
    const json* est[2] = {&x["first"][key], &x["total"][key]};
    for (int t = 0; t < 2; ++t) {
      const std::size_t k = 3 * t + i;
      e.value[k] = (*est[t])["value"];
      e.lo[k] = (*est[t])["ci"][0];
      e.hi[k] = (*est[t])["ci"][1];
      e.truth[k] = (t == 0 ? p.v_first[i] : p.v_total[i]) / varY;
    }
  }
  e.value[6] = x["seed_share"]["value"];
  e.lo[6] = x["seed_share"]["ci"][0];
  e.hi[6] = x["seed_share"]["ci"][1];
  e.truth[6] = p.var_seed / varY;
  return e;
}

inline std::string describe(std::size_t rows, const Estimates& e) {
  std::string out;
  char b[200];
  std::snprintf(b, sizeof b, "N = %zu (rows used %zu): mean absolute error %.4f\n", rows, e.rows_used, e.mae());
  out += b;
  for (std::size_t k = 0; k < 7; ++k) {
    std::snprintf(b, sizeof b, "  %-5s %8.4f [%8.4f, %8.4f]  truth %.4f  error %+.4f\n", statName(k), e.value[k], e.lo[k],
                  e.hi[k], e.truth[k], e.value[k] - e.truth[k]);
    out += b;
  }
  return out;
}

//! Grows one study through `rows`, analysing at each; asserts the intervals at every N hold the
//! truth and the mean absolute error falls from each N to the next. Prints the numbers.
inline void convergence(const std::vector<std::size_t>& rows) {
  const sobtest::Problem p = sobtest::ishigami(kSeedShare);
  ASSERT_NEAR(p.var_seed / p.varTotal(), kSeedShare, 1e-12);
  synth::TempDir tmp;
  std::string log;
  std::vector<Estimates> all;
  for (std::size_t n : rows) {
    SCOPED_TRACE("N = " + std::to_string(n));
    const Estimates e = runAt(p, tmp.path, n, &log);
    if (::testing::Test::HasFailure()) {
      std::printf("%s", log.c_str());
      return;
    }
    EXPECT_EQ(e.rows_used, n);
    for (std::size_t k = 0; k < 7; ++k)
      EXPECT_TRUE(e.lo[k] <= e.truth[k] && e.truth[k] <= e.hi[k])
          << statName(k) << ": truth " << e.truth[k] << " outside [" << e.lo[k] << ", " << e.hi[k] << "] (estimate "
          << e.value[k] << ")";
    log += describe(n, e);
    all.push_back(e);
  }
  for (std::size_t j = 1; j < all.size(); ++j)
    EXPECT_LT(all[j].mae(), all[j - 1].mae()) << "N = " << rows[j - 1] << " -> " << rows[j];
  std::printf("%s", log.c_str());
}

}  // namespace pipeline
