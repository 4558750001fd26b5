// A synthetic study in the layout of docs/STUDY_LAYOUT.md through analyzeMain: report files,
// images referenced by the HTML, corrupt/foreign/failed realizations listed and never averaged,
// every per-point number recomputed from the realizations, bad input exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "analysis/Analyze.hpp"
#include "analysis/Stats.hpp"
#include "core/util/Hash.hpp"
#include "support_synthetic.hpp"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::vector<double> kVelocities = {4.0, 5.0, 6.0, 7.0, 8.0, 9.0};
const int kSeeds = 4;

double amplitude(double u) { return u < 6.0 ? 0.3 + 0.25 * (6.0 - u) : 0.3 - 0.01 * (u - 6.0); }

struct Study {
  fs::path root, dir, spec;
  std::set<std::string> corrupt;  // ids that must be excluded
};

// `riser analyze ARGS` through the program (the command line is app/analyze.cpp): its exit
// status, and what it wrote to stderr in *err.
int runAnalyze(const std::vector<std::string>& args, std::string* err = nullptr) {
  const fs::path errFile = fs::temp_directory_path() / ("riser_report_stderr_" + std::to_string(::getpid()));
  std::string cmd = std::string(RISER_BIN) + " analyze";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >/dev/null 2>'" + errFile.string() + "'";
  const int rc = std::system(cmd.c_str());
  if (err) {
    std::ifstream in(errFile);
    *err = std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::remove(errFile);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

Study makeStudy(const fs::path& root) {
  Study s;
  s.root = root;
  s.dir = root / "demo";
  fs::create_directories(s.dir / "runs");
  s.spec = root / "demo.json";
  json spec = {{"name", "demo"}};
  std::ofstream(s.spec) << spec.dump();
  json index = {{"name", "demo"},
                {"program_version", "test"},
                {"developed", {{"t_discard", 0.2}, {"z_min", 0.4}, {"z_max", 1.8}}},
                {"analysis",
                 {{"unstable", {{"metric", "rms_relative"}, {"threshold", 0.5}}},
                  {"cluster", {{"threshold_factor", 1.3}}},
                  {"bootstrap", {{"resamples", 400}, {"seed", 5}}}}},
                {"grid_keys", {"gas.superficial_velocity"}},
                {"points", json::array()},
                {"realizations", json::array()}};
  riser::analysis::Rng rng(99);
  for (std::size_t k = 0; k < kVelocities.size(); ++k) {
    double u = kVelocities[k];
    std::string pid = riser::hex16(riser::fnv1a64("p" + std::to_string(k)));
    std::string sh = riser::hex16(riser::fnv1a64("scene" + std::to_string(k)));
    index["points"].push_back({{"point_id", pid}, {"values", {{"gas.superficial_velocity", u}}}, {"scene_hash", sh}});
    for (int si = 0; si < kSeeds + 1; ++si) {
      std::string id = riser::hex16(riser::fnv1a64(pid + std::to_string(si)));
      long long seed = 1000 + 10 * static_cast<long long>(k) + si;
      json e = {{"id", id}, {"point_id", pid}, {"seed_index", si}, {"seed", seed},
                {"values", {{"gas.superficial_velocity", u}}}, {"scene_hash", sh},
                {"path", "runs/" + id + ".h5"}, {"status", "done"}};
      synth::Run r;
      r.ny = 10;
      r.nz = 40;
      r.scene_hash = sh;
      r.seed = seed;
      for (int t = 0; t <= 12; ++t) r.times.push_back(0.05 * t);
      double a = std::max(0.05, amplitude(u) + rng.gaussian(0.03));
      // Per-cell noise of relative amplitude a plus a dense wall strand that drifts down.
      std::vector<double> noise(13 * 40 * 10);
      for (auto& v : noise) v = rng.uniform() * 2 - 1;
      r.field = [a, noise](int t, int iz, int iy) {
        double c = 0.02 * (1 + a * 1.7 * noise[(t * 40 + iz) * 10 + iy]);
        if (iy < 2 && iz >= 20 - t && iz < 28 - t) c += 0.02 * a;
        return c;
      };
      // Seed index kSeeds of some points is broken in a different way each.
      if (si == kSeeds) {
        if (k == 0) { r.scene_hash = "ffffffffffffffff"; s.corrupt.insert(id); }   // foreign file
        else if (k == 1) { r.status = "failed"; s.corrupt.insert(id); }          // not complete
        else if (k == 2) { r.with_fields = false; s.corrupt.insert(id); }        // missing dataset
        else if (k == 3) { s.corrupt.insert(id); }                               // truncated below
        else if (k == 4) { e["status"] = "failed"; e["error"] = "SolverError: boom"; }
        else { e["status"] = "missing"; }
      }
      if (e["status"] == "done") {
        synth::writeRealization((s.dir / e["path"].get<std::string>()).string(), r);
        if (k == 3 && si == kSeeds) {
          fs::path p = s.dir / e["path"].get<std::string>();
          fs::resize_file(p, fs::file_size(p) / 3);
        }
      }
      index["realizations"].push_back(e);
    }
  }
  std::ofstream(s.dir / "index.json") << index.dump(1);
  return s;
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

double recomputeRms(const fs::path& file, bool relative) {
  // Independent of the library: straight from the HDF5 frames and the developed region.
  auto frames = synth::readField(file.string());
  std::vector<double> times;
  for (int t = 0; t <= 12; ++t) times.push_back(0.05 * t);
  double sum = 0, n = 0;
  std::vector<const std::vector<double>*> used;
  for (std::size_t t = 0; t < frames.size(); ++t)
    if (times[t] >= 0.2 - 1e-12) used.push_back(&frames[t]);
  auto inside = [](int iz) { double z = (iz + 0.5) * 0.05; return z >= 0.4 && z <= 1.8; };
  for (auto* f : used)
    for (int iz = 0; iz < 40; ++iz)
      if (inside(iz))
        for (int iy = 0; iy < 10; ++iy) { sum += (*f)[iz * 10 + iy]; n += 1; }
  double m = sum / n, ss = 0;
  for (auto* f : used)
    for (int iz = 0; iz < 40; ++iz)
      if (inside(iz))
        for (int iy = 0; iy < 10; ++iy) ss += ((*f)[iz * 10 + iy] - m) * ((*f)[iz * 10 + iy] - m);
  double rms = std::sqrt(ss / n);
  return relative ? rms / m : rms;
}

}  // namespace

TEST(Report, SyntheticStudyEndToEnd) {
  synth::TempDir tmp;
  Study s = makeStudy(tmp.path);
  ASSERT_EQ(runAnalyze({s.spec.string(), "--results", s.root.string(), "--quiet"}), 0);
  fs::path rep = s.dir / "report";
  for (const char* f : {"report.md", "report.html", "report.json"}) EXPECT_TRUE(fs::exists(rep / f)) << f;

  // The HTML opens with its images: every <img src> exists beside it and is a PNG.
  std::ifstream hin(rep / "report.html");
  std::string html((std::istreambuf_iterator<char>(hin)), {});
  std::regex img("<img src=\"([^\"]+)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator(); ++it) {
    fs::path p = rep / (*it)[1].str();
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream png(p, std::ios::binary);
    char sig[4] = {};
    png.read(sig, 4);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG") << p;
    ++images;
  }
  // Inline code is rendered, never shown as literal backticks (report.md has them: `rms_excess_relative`).
  EXPECT_EQ(html.find('`'), std::string::npos) << html.substr(html.find('`') == std::string::npos ? 0 : html.find('`') - 80, 160);
  EXPECT_NE(html.find("<code>"), std::string::npos);
  json j = readJson(rep / "report.json");
  if (j["gnuplot"]["available"].get<bool>()) {
    EXPECT_GE(images, 7);  // order_vs_u, rms_vs_u, unstable_fraction, 2 histograms, snapshots, sequence
    for (const char* f : {"order_vs_u.png", "rms_vs_u.png", "cluster_sizes.png", "snapshots.png", "sequence.png"})
      EXPECT_TRUE(fs::exists(rep / f)) << f;
    // Every script gnuplot ran: both axes labelled, and every log axis with labelled ticks between
    // the decades (gnuplot's own label only the powers of ten, which a plot may not span).
    int scripts = 0;
    for (const auto& e : fs::directory_iterator(rep / "plot-data")) {
      if (e.path().extension() != ".gp") continue;
      ++scripts;
      std::ifstream gin(e.path());
      std::string gp((std::istreambuf_iterator<char>(gin)), {});
      EXPECT_NE(gp.find("set xlabel '"), std::string::npos) << e.path() << ": no x label";
      EXPECT_NE(gp.find("set ylabel '"), std::string::npos) << e.path() << ": no y label";
      for (const char* axis : {"x", "y"})
        if (gp.find(std::string("set logscale ") + axis) != std::string::npos) {
          const auto at = gp.find(std::string("set ") + axis + "tics (\"");
          EXPECT_NE(at, std::string::npos) << e.path() << ": log " << axis << " axis without labelled ticks";
        }
    }
    EXPECT_GE(scripts, 7);
    std::ifstream oin(rep / "plot-data" / "order_vs_u.gp");
    std::string order((std::istreambuf_iterator<char>(oin)), {});
    EXPECT_NE(order.find("set label 'L = "), std::string::npos) << "the level is not labelled with its value";
  } else {
    EXPECT_NE(html.find("No plots: gnuplot"), std::string::npos);
  }

  // Counts: 6 x 5 planned; one foreign, one failed-status file, one without fields, one truncated
  // (excluded); one failed run, one missing.
  EXPECT_EQ(j["counts"]["planned"], 30);
  EXPECT_EQ(j["counts"]["excluded"], 4);
  EXPECT_EQ(j["counts"]["failed"], 1);
  EXPECT_EQ(j["counts"]["missing"], 1);
  EXPECT_EQ(j["counts"]["included"], 24);
  std::set<std::string> excluded;
  for (const auto& e : j["excluded"]) {
    excluded.insert(e["id"].get<std::string>());
    EXPECT_FALSE(e["reason"].get<std::string>().empty());
  }
  EXPECT_EQ(excluded, s.corrupt);
  bool sawHash = false;
  for (const auto& e : j["excluded"])
    if (e["reason"].get<std::string>().find("scene_hash") != std::string::npos) sawHash = true;
  EXPECT_TRUE(sawHash);
  std::ifstream min(rep / "report.md");
  std::string md((std::istreambuf_iterator<char>(min)), {});
  EXPECT_NE(md.find("4 excluded"), std::string::npos);
  EXPECT_NE(md.find("1 failed"), std::string::npos);
  EXPECT_NE(md.find("1 missing"), std::string::npos);
  for (const auto& id : s.corrupt) EXPECT_NE(md.find(id), std::string::npos) << id;

  // Traceability: each realization's RMS from the raw file, each point's mean/sd/t-interval from
  // the realizations listed for it, and no excluded id among them.
  std::map<std::string, json> byId;
  for (const auto& r : j["realizations"]) {
    std::string id = r["id"];
    byId[id] = r;
    EXPECT_FALSE(excluded.count(id));
    double rms = recomputeRms(s.dir / r["path"].get<std::string>(), false);
    EXPECT_NEAR(r["metrics"]["rms_abs"].get<double>(), rms, 1e-12 * std::max(1.0, rms));
    EXPECT_NEAR(r["metrics"]["rms_rel"].get<double>(), recomputeRms(s.dir / r["path"].get<std::string>(), true), 1e-10);
  }
  ASSERT_EQ(j["points"].size(), kVelocities.size());
  for (const auto& p : j["points"]) {
    std::vector<double> x;
    for (const auto& id : p["realizations"]) {
      ASSERT_TRUE(byId.count(id.get<std::string>()));
      x.push_back(byId[id]["metrics"]["rms_abs"].get<double>());
    }
    EXPECT_EQ(x.size(), 4u);
    const auto& m = p["metrics"]["rms_abs"];
    EXPECT_EQ(m["n"], x.size());
    EXPECT_NEAR(m["mean"].get<double>(), riser::analysis::mean(x), 1e-14);
    EXPECT_NEAR(m["sd"].get<double>(), riser::analysis::sampleSd(x), 1e-14);
    auto t = riser::analysis::studentInterval(x, 0.95);
    EXPECT_NEAR(m["t_ci"][0].get<double>(), t->lo, 1e-14);
    EXPECT_NEAR(m["t_ci"][1].get<double>(), t->hi, 1e-14);
    EXPECT_TRUE(m["bootstrap_ci"].is_null()) << "4 seeds: no percentile bootstrap interval";
    // Pooled histogram: totals are the sums of the realizations' bins.
    for (int b = 0; b < 12; ++b) {
      long long tot = 0;
      for (const auto& id : p["realizations"]) tot += byId[id]["metrics"]["clusters"]["size_hist"][b].get<long long>();
      EXPECT_EQ(p["cluster_size_histogram"]["total"][b].get<long long>(), tot);
    }
    int unstable = 0;
    for (const auto& id : p["realizations"]) unstable += byId[id]["unstable"].get<bool>() ? 1 : 0;
    EXPECT_NEAR(p["unstable_fraction"].get<double>(), unstable / 4.0, 1e-15);
  }
  // The synthetic transition sits at U = 6 with rel. RMS ~ amplitude, the threshold 0.5 crossed
  // between 5 and 6. With 4 seeds a velocity the headline's sign tests decide nothing (they need 6),
  // so U_L is not located and the report says so; the magnitude set (log-symmetric seeds) holds the
  // crossing, and the point is interpolated from the medians.
  ASSERT_EQ(j["groups"].size(), 1u);
  const auto& level = j["groups"][0]["critical_velocity"][0];
  EXPECT_EQ(level["method"], "level");
  EXPECT_FALSE(level["supported"].get<bool>()) << level["decision"];
  EXPECT_NE(level["decision"].get<std::string>().find("no crossing located"), std::string::npos) << level["decision"];
  const auto& mag = level["fit"]["magnitude_set"];
  ASSERT_TRUE(mag[0].is_number() && mag[1].is_number()) << level;
  // A velocity beside the crossing may be ambiguous at 4 seeds, so the set may run one gap further,
  // never past the sampled velocities.
  EXPECT_LE(mag[0].get<double>(), 5.0) << level["decision"];
  EXPECT_GE(mag[1].get<double>(), 6.0) << level["decision"];
  EXPECT_GE(mag[0].get<double>(), 4.0) << level["decision"];
  EXPECT_LE(mag[1].get<double>(), 7.0) << level["decision"];
  ASSERT_TRUE(level["fit"]["interpolated"].is_number()) << level;
  EXPECT_GE(level["fit"]["interpolated"].get<double>(), 5.0);
  EXPECT_LE(level["fit"]["interpolated"].get<double>(), 6.0);
  // Every realization carries its outcome and simulated end.
  for (const auto& r : j["realizations"]) {
    ASSERT_TRUE(r.contains("outcome")) << r["id"];
    EXPECT_EQ(r["outcome"] == "developed", r["developed"].get<bool>()) << r["id"];
    EXPECT_GT(r["t_end"].get<double>(), 0.0) << r["id"];
  }
  // The onset is descriptive: a breakpoint, no interval, no claim.
  const auto& onset = j["groups"][0]["critical_velocity"][2];
  EXPECT_EQ(onset["method"], "onset");
  EXPECT_FALSE(onset["supported"].get<bool>());
  EXPECT_TRUE(onset["ci"].is_null());
  // Complete separation between 5 and 6: the logistic gives the bracket, no number.
  const auto& logistic = j["groups"][0]["critical_velocity"][1];
  EXPECT_TRUE(logistic["estimate"].is_null());
  EXPECT_EQ(logistic["bracket"], json::array({5.0, 6.0}));
  for (const auto& r : j["realizations"]) EXPECT_TRUE(r["developed"].get<bool>()) << r["developed_reason"];

  // Second run: metrics come from the cache and the numbers are identical.
  ASSERT_EQ(runAnalyze({s.spec.string(), "--results", s.root.string(), "--quiet"}), 0);
  json j2 = readJson(rep / "report.json");
  EXPECT_EQ(j2["counts"]["metrics_from_cache"], 24);
  EXPECT_EQ(j2["points"], j["points"]);
  EXPECT_EQ(j2["groups"], j["groups"]);
}

TEST(Report, NoGnuplotIsReportedNotFatal) {
  synth::TempDir tmp;
  Study s = makeStudy(tmp.path);
  setenv("RISER_GNUPLOT", "/nonexistent/gnuplot", 1);
  int rc = runAnalyze({s.spec.string(), "--results", s.root.string(), "--quiet"});
  unsetenv("RISER_GNUPLOT");
  ASSERT_EQ(rc, 0);
  std::ifstream hin(s.dir / "report" / "report.html");
  std::string html((std::istreambuf_iterator<char>(hin)), {});
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_NE(html.find("No plots: gnuplot not found"), std::string::npos);
}

TEST(Report, NoTransitionIsSaidNotNumbered) {
  synth::TempDir tmp;
  Study s = makeStudy(tmp.path);
  // Threshold above every realization: all stable; logistic must say so and give no number.
  json idx = readJson(s.dir / "index.json");
  idx["analysis"]["unstable"]["threshold"] = 100.0;
  std::ofstream(s.dir / "index.json") << idx.dump();
  ASSERT_EQ(runAnalyze({s.spec.string(), "--results", s.root.string(), "--quiet"}), 0);
  json j = readJson(s.dir / "report" / "report.json");
  const auto& lg = j["groups"][0]["critical_velocity"][1];
  EXPECT_EQ(lg["method"], "logistic");
  EXPECT_FALSE(lg["supported"].get<bool>());
  EXPECT_TRUE(lg["estimate"].is_null());
  EXPECT_NE(lg["decision"].get<std::string>().find("are stable"), std::string::npos);
}

TEST(Report, BadInputExitsTwo) {
  synth::TempDir tmp;
  Study s = makeStudy(tmp.path);
  EXPECT_EQ(runAnalyze({(tmp.path / "nope.json").string()}), 2);
  std::ofstream(tmp.path / "noname.json") << "{}";
  EXPECT_EQ(runAnalyze({(tmp.path / "noname.json").string(), "--results", s.root.string()}), 2);
  std::ofstream(tmp.path / "other.json") << R"({"name": "other"})";
  EXPECT_EQ(runAnalyze({(tmp.path / "other.json").string(), "--results", s.root.string()}), 2);  // no index
  json idx = readJson(s.dir / "index.json");
  idx["analysis"]["cluster"]["conectivity"] = 4;
  std::ofstream(s.dir / "index.json") << idx.dump();
  std::string err;
  EXPECT_EQ(runAnalyze({s.spec.string(), "--results", s.root.string()}, &err), 2);
  EXPECT_NE(err.find("/analysis/cluster/conectivity"), std::string::npos) << err;
  EXPECT_NE(err.find("index.json"), std::string::npos) << err;
  idx["analysis"]["cluster"].erase("conectivity");
  idx["realizations"][0].erase("path");
  std::ofstream(s.dir / "index.json") << idx.dump();
  EXPECT_EQ(runAnalyze({s.spec.string(), "--results", s.root.string()}, &err), 2);
  EXPECT_NE(err.find("/realizations/0/path"), std::string::npos) << err;
  EXPECT_EQ(runAnalyze({"--bogus"}), 2);
}
