// DSMC work-precision (docs/VERIFICATION.md "Work-precision"): for Nanbu and NTC, the error of
//   (1) the Haff cooling (e = 0.9): T(5 t0) / T0 against Haff's 1 / (1 + t/t0)^2, and the
//       time-step-free form T = T0 exp(-(1 - e^2) tau / 3) at the collisions per particle tau reached;
//   (2) the elastic equilibrium collision rate against omega_c (N - 1) / N,
// vs simulated particles per collision cell and dt, vs CPU time, through the real run driver.
// Writes DIR/work_precision_dsmc.csv and .md and, with gnuplot, DIR/work_precision_dsmc_*.png.
//
//   riser_bench_work_precision_dsmc [--out DIR] [--seeds S] [--total N] [--quick]
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "core/io/H5.hpp"
#include "core/run/Runner.hpp"
#include "core/scene/Scene.hpp"

using namespace riser;

namespace {

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

constexpr double kTheta = 0.01, kPhi = 0.01;

struct Result {
  double value = 0, cpu = 0;  // measured ratio (T/T_ref or events/expected), CPU seconds
  double tau = 0, tauRef = 0; // Haff: collisions per particle, and the exp form's T/T0 at that tau
};

Result runOne(const std::string& scheme, bool haff, int total, int side, double dtOmega, std::uint64_t seed,
              const std::string& tmp) {
  Scene probe = loadScene("box", {});
  const double m = probe.particles.mass(), d = probe.particles.diameter;
  const double n = kPhi / probe.particles.volume();
  const double w0 = 4 * n * d * d * std::sqrt(std::numbers::pi * kTheta);
  const double e = haff ? 0.9 : 1.0;
  const double tEndW = haff ? 5 * 6.0 / (1 - e * e) : 20.0;
  const double dt = dtOmega / w0, tEnd = std::max(1.0, std::round(tEndW / dtOmega)) * dt;
  const std::string cells = "[" + std::to_string(side) + "," + std::to_string(side) + "]";
  Scene s = loadScene("box", {"numerics.collision_scheme=\"" + scheme + "\"", "particles.restitution=" + num(e),
                              "particles.friction=0", "box.particles=" + std::to_string(total),
                              "box.solid_fraction=" + num(kPhi), "box.temperature=" + num(m * kTheta),
                              "numerics.dt=" + num(dt), "run.t_end=" + num(tEnd), "output.series_interval=0",
                              "output.final_particles=false", "geometry.cells=" + cells});
  RunOptions opt;
  opt.out = tmp + "/wp.h5";
  opt.progress = false;
  opt.handleSignals = false;
  std::clock_t c0 = std::clock();
  RunResult rr = runScene(s, seed, opt);
  Result r;
  r.cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  if (rr.status != RunResult::Status::Complete) {
    std::fprintf(stderr, "run failed: %s\n", rr.message.c_str());
    r.value = NAN;
    return r;
  }
  h5::File f = h5::File::openRead(opt.out);
  auto t = f.readDoubles("/series/time");
  auto T = f.readDoubles("/series/temperature_translational");
  auto c = f.readInts("/series/collisions");
  const double T0 = T.front(), wc0 = 4 * n * d * d * std::sqrt(std::numbers::pi * T0 / m);
  if (haff) {
    const double t0 = 6.0 / ((1 - e * e) * wc0), x = 1 + t.back() / t0;
    r.value = (T.back() / T0) * x * x;
    r.tau = static_cast<double>(c.back()) / total;
    r.tauRef = (T.back() / T0) / std::exp(-(1 - e * e) * r.tau / 3);
  } else {
    // Positions are independent and uniform, so the mean of sum_c N_c (N_c - 1) over the cells is
    // N (N - 1) / cells: the expected rate is omega_c (N - 1) whatever the number of cells.
    double ev = 0;
    for (std::size_t k = 0; k + 1 < t.size(); ++k)
      ev += (total - 1.0) * 4 * n * d * d * std::sqrt(std::numbers::pi * T[k] / m) * (t[k + 1] - t[k]);
    r.value = static_cast<double>(c.back()) / ev;
    r.tau = static_cast<double>(c.back());  // events, for the Poisson SE
  }
  return r;
}

struct Row {
  std::string scheme, reference;
  int perCell;
  double dtOmega, err, se, errExp, seExp, cpu;
};

}  // namespace

int main(int argc, char** argv) {
  std::string outDir = "docs";
  int seeds = 4, total = 20000;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) outDir = argv[++i];
    else if (a == "--seeds" && i + 1 < argc) seeds = std::stoi(argv[++i]);
    else if (a == "--total" && i + 1 < argc) total = std::stoi(argv[++i]);
    else if (a == "--quick") quick = true;
    else {
      std::fprintf(stderr, "usage: %s [--out DIR] [--seeds S] [--total N] [--quick]\n", argv[0]);
      return 2;
    }
  }
  const std::string tmp = (std::filesystem::temp_directory_path() / ("riser-wp-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(tmp);
  std::vector<int> sides = quick ? std::vector<int>{1, 10} : std::vector<int>{1, 3, 10, 32};
  std::vector<double> dts = quick ? std::vector<double>{0.4, 0.1} : std::vector<double>{0.4, 0.1, 0.025};
  std::vector<Row> rows;
  for (const std::string scheme : {"nanbu", "ntc"})
    for (bool haff : {true, false})
      for (int side : sides)
        for (double dto : dts) {
          double s1 = 0, s2 = 0, e1 = 0, e2 = 0, cpu = 0, events = 0;
          for (int k = 0; k < seeds; ++k) {
            Result r = runOne(scheme, haff, total, side, dto, 1000 + k, tmp);
            s1 += r.value - 1, s2 += (r.value - 1) * (r.value - 1), cpu += r.cpu;
            e1 += r.tauRef - 1, e2 += (r.tauRef - 1) * (r.tauRef - 1);
            events += r.tau;
          }
          Row row{scheme, haff ? "haff" : "rate", total / (side * side), dto, s1 / seeds, 0, e1 / seeds, 0, cpu / seeds};
          auto se = [&](double a, double b) { return seeds > 1 ? std::sqrt(std::max(0.0, b / seeds - (a / seeds) * (a / seeds)) / (seeds - 1)) : NAN; };
          row.se = se(s1, s2);
          row.seExp = se(e1, e2);
          if (!haff) row.se = std::max(row.se, 1.0 / std::sqrt(events)), row.errExp = NAN, row.seExp = NAN;
          rows.push_back(row);
          std::printf("%-5s %-4s per cell %6d  omega dt %.3f  error %+.4f %% (SE %.4f %%)  exp-form %+.4f %%  cpu %.2f s\n",
                      scheme.c_str(), row.reference.c_str(), row.perCell, dto, 100 * row.err, 100 * row.se,
                      100 * row.errExp, row.cpu);
          std::fflush(stdout);
        }
  std::filesystem::create_directories(outDir);
  const std::string base = outDir + "/work_precision_dsmc";
  {
    std::ofstream csv(base + ".csv");
    csv << "scheme,reference,particles_per_cell,omega_dt,error,error_se,error_tau_form,error_tau_form_se,cpu_seconds\n";
    for (auto& r : rows)
      csv << r.scheme << "," << r.reference << "," << r.perCell << "," << r.dtOmega << "," << r.err << "," << r.se << ","
          << r.errExp << "," << r.seExp << "," << r.cpu << "\n";
  }
  {
    std::ofstream md(base + ".md");
    md << "| scheme | reference | particles/cell | omega_c0 dt | error [%] | SE [%] | error, tau form [%] | CPU [s] per run |\n"
          "|---|---|---|---|---|---|---|---|\n";
    char buf[256];
    for (auto& r : rows) {
      std::snprintf(buf, sizeof buf, "| %s | %s | %d | %.3f | %+.3f | %.3f | %s | %.2f |\n", r.scheme.c_str(),
                    r.reference == "haff" ? "Haff T(5 t0)" : "collision rate", r.perCell, r.dtOmega, 100 * r.err,
                    100 * r.se, std::isnan(r.errExp) ? "-" : (std::to_string(100 * r.errExp).substr(0, 6)).c_str(), r.cpu);
      md << buf;
    }
  }
  // Plots: |error| vs CPU time, one series per scheme and reference.
  for (const std::string ref : {"haff", "rate"}) {
    std::string dat = tmp + "/" + ref + ".dat";
    std::ofstream d(dat);
    for (const std::string scheme : {"nanbu", "ntc"}) {
      d << "# " << scheme << "\n";
      for (auto& r : rows)
        if (r.scheme == scheme && r.reference == ref)
          d << r.cpu << " " << std::fabs(100 * r.err) << " " << 100 * r.se << " " << r.perCell << " " << r.dtOmega << "\n";
      d << "\n\n";
    }
    d.close();
    std::string gp = tmp + "/" + ref + ".gp";
    std::ofstream g(gp);
    g << "set terminal pngcairo size 800,560 noenhanced\nset output '" << base << "_" << ref << ".png'\n"
      << "set logscale xy\nset xlabel 'CPU time per run [s]'\nset ylabel '|error| [%]'\n"
      << "set title 'DSMC work-precision: " << (ref == "haff" ? "Haff cooling T(5 t0), e = 0.9" : "equilibrium collision rate")
      << " (" << total << " particles)'\nset key top right\nset grid\n"
      << "plot '" << dat << "' index 0 using 1:2:3 with yerrorbars title 'Nanbu' pt 7, '' index 1 using 1:2:3 with "
      << "yerrorbars title 'NTC' pt 5, 1 with lines dt 2 title '1 %'\n";
    g.close();
    if (std::system(("gnuplot " + gp).c_str()) != 0) std::fprintf(stderr, "gnuplot failed for %s\n", ref.c_str());
  }
  std::filesystem::remove_all(tmp);
  std::printf("wrote %s.csv, %s.md, %s_haff.png, %s_rate.png\n", base.c_str(), base.c_str(), base.c_str(), base.c_str());
  return 0;
}
