// End to end through the real program: `riser study run` on the tiny study (a few seeds), then
// `riser analyze`; the report files exist and the numbers in report.json are recomputed from the
// realization files. Skipped (with the reason) while `riser study` is not available.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "analysis/Stats.hpp"
#include "core/io/H5.hpp"
#include "support_synthetic.hpp"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {
int sh(const std::string& cmd) {
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(EndToEnd, TinyStudyPlanRunAnalyze) {
  const std::string bin = RISER_BIN;
  synth::TempDir tmp;
  // The program is built with the tests: a missing sub-command or a failing plan is a failure.
  ASSERT_EQ(sh(bin + " study --help > /dev/null 2>&1"), 0) << bin << " study --help";
  ASSERT_EQ(sh(bin + " analyze --help > /dev/null 2>&1"), 0) << bin << " analyze --help";
  fs::path spec = fs::path(RISER_SOURCE_DIR) / "studies" / "tiny.json";
  ASSERT_TRUE(fs::exists(spec)) << spec;
  std::string res = (tmp.path / "results").string();
  std::string log = (tmp.path / "log.txt").string();
  if (sh(bin + " study plan " + spec.string() + " --results " + res + " > " + log + " 2>&1") != 0) {
    std::ifstream in(log);
    FAIL() << "`riser study plan` failed: " << std::string(std::istreambuf_iterator<char>(in), {});
  }
  int runRc = sh(bin + " study run " + spec.string() + " --results " + res + " -j 1 -q >> " + log + " 2>&1");
  ASSERT_EQ(sh(bin + " analyze " + spec.string() + " --results " + res + " --quiet >> " + log + " 2>&1"), 0)
      << "see " << log << " (study run exit " << runRc << ")";
  fs::path study = fs::path(res) / "tiny", rep = study / "report";
  for (const char* f : {"report.md", "report.html", "report.json"}) EXPECT_TRUE(fs::exists(rep / f)) << f;
  std::ifstream jin(rep / "report.json");
  json j = json::parse(jin);
  std::ifstream iin(study / "index.json");
  json index = json::parse(iin);
  const auto& c = j["counts"];
  EXPECT_EQ(c["planned"].get<std::size_t>(), index["realizations"].size());
  EXPECT_EQ(c["included"].get<int>() + c["excluded"].get<int>() + c["failed"].get<int>() + c["missing"].get<int>() +
                c["running"].get<int>(),
            c["planned"].get<int>());
  if (runRc == 0) {
    EXPECT_EQ(c["failed"], 0);
  }
  ASSERT_GT(c["included"].get<int>(), 0) << "no realization could be analysed: " << j["excluded"].dump(1);

  // Every per-realization RMS from the raw file and the developed region the report states.
  const auto& d = j["settings"]["developed"];
  double t0 = d["t_discard"], z0 = d["z_min"], z1 = d["z_max"].is_null() ? 1e300 : d["z_max"].get<double>();
  std::map<std::string, double> rmsById;
  for (const auto& r : j["realizations"]) {
    fs::path file = study / r["path"].get<std::string>();
    auto frames = synth::readField(file.string());
    auto f = riser::h5::File::openRead(file.string());
    auto times = f.readDoubles("/fields/time");
    double height = f.readDoubleAttribute("/fields", "height");
    auto dims = f.shape("/fields/solid_fraction");
    int nz = static_cast<int>(dims[1]), ny = static_cast<int>(dims[2]);
    // A continued realization is checked on the study's window length ending at its own end.
    const double from = r.value("t_discard", t0);
    double sum = 0, n = 0, ss = 0;
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t t = 0; t < frames.size(); ++t) {
        if (times[t] + 1e-12 < from) continue;
        for (int iz = 0; iz < nz; ++iz) {
          double z = (iz + 0.5) * height / nz;
          if (z < z0 || z > z1) continue;
          for (int iy = 0; iy < ny; ++iy) {
            double v = frames[t][iz * ny + iy];
            if (pass == 0) { sum += v; n += 1; }
            else ss += (v - sum / n) * (v - sum / n);
          }
        }
      }
    double rms = std::sqrt(ss / n);
    EXPECT_NEAR(r["metrics"]["rms_abs"].get<double>(), rms, 1e-12 + 1e-10 * rms) << file;
    EXPECT_NEAR(r["metrics"]["mean_c"].get<double>(), sum / n, 1e-12) << file;
    rmsById[r["id"]] = r["metrics"]["rms_abs"];
  }
  for (const auto& p : j["points"]) {
    std::vector<double> x;
    for (const auto& id : p["realizations"]) x.push_back(rmsById.at(id));
    if (x.empty()) continue;
    EXPECT_NEAR(p["metrics"]["rms_abs"]["mean"].get<double>(), riser::analysis::mean(x), 1e-14);
    EXPECT_NEAR(p["metrics"]["rms_abs"]["sd"].get<double>(), riser::analysis::sampleSd(x), 1e-14);
  }
  // Two velocities only: U_c cannot be assessed, and no number is printed for it.
  for (const auto& g : j["groups"])
    for (const auto& u : g["critical_velocity"])
      if (!u["supported"].get<bool>()) {
        EXPECT_TRUE(u["estimate"].is_null());
      }
  std::ifstream hin(rep / "report.html");
  std::string html((std::istreambuf_iterator<char>(hin)), {});
  std::size_t pos = 0;
  while ((pos = html.find("<img src=\"", pos)) != std::string::npos) {
    pos += 10;
    std::string file = html.substr(pos, html.find('"', pos) - pos);
    EXPECT_TRUE(fs::exists(rep / file)) << file;
  }
}
