// Particle-integrator work-precision (docs/ACCURACY.md §4b): for every integrator selectable by
// numerics.integrator (euler = the paper's explicit step and the default, semi_implicit, rk2,
// exponential, and cvode on a ladder of rtol), the error against a CVODE reference at rtol 1e-12
// vs the CPU time, over a ladder of dt, through the real step loop (riser::Simulation built from
// the built-in "particle" scene with overrides; Simulation::step(), every phase of it).
//
// Cases (uniform upward gas of 5 m/s, the riser's superficial velocity; particle released from rest):
//   drag  drag + gravity, no spin: the acceleration transient; error of v_z at t1 = 0.048 s and
//         t2 = 0.2 s (t1 instead of 0.05 s so that both are whole multiples of every dt of the
//         ladder, 8e-3 ... 1.25e-4). The Morsi-Alexander drag has one coefficient range over this
//         trajectory (100 <= Re < 1000), where the 1-D equation is a Riccati equation with a
//         closed-form solution: the reference is checked against it.
//   spin  the same with an initial spin w_x = 3000 rad/s (the order a wall impact gives a particle
//         of the paper), Magnus and torque on: error of v_y (Magnus lift) and w_x (torque).
//
// Timing: N identical particles (the scene's particle plus N - 1 copies pushed into the store;
// the particle scene has no collisions, so they stay identical, which is checked), CPU time of the
// stepping thread (CLOCK_THREAD_CPUTIME_ID) over the whole step loop and of its move phase, minimum
// over interleaved repeats. Writes DIR/work_precision_integrators.{md,dat} and, with gnuplot,
// DIR/work_precision_integrators_{vz,vy,wx,order}.png.
//
//   riser_bench_work_precision_integrators [--out DIR] [--particles N] [--cvode-particles N]
//                                          [--repeats R] [--quick]
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "core/physics/Drag.hpp"
#include "core/physics/Torque.hpp"
#include "core/run/Simulation.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/CpuTime.hpp"

using namespace riser;

namespace {

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

constexpr double kGas = 5.0;        // [m/s] upward gas (the paper's U)
constexpr double kSpin0 = 3000.0;   // [rad/s] initial w_x of the spin case
constexpr double kT1 = 0.048, kT2 = 0.2;
constexpr double kTol = 0.01;       // the 1 % criterion

struct Method {
  std::string integrator;  // scene value
  double rtol;             // cvode only
  std::string label() const {
    if (integrator != "cvode") return integrator;
    char b[32];
    std::snprintf(b, sizeof b, "cvode rtol %.0e", rtol);
    return b;
  }
};

Scene makeScene(bool spin, const Method& m, double dt) {
  return loadScene("particle", {"gas.model=\"uniform\"", "gas.uniform_velocity=[0," + num(kGas) + "]",
                                "geometry.width=1", "geometry.height=100", "geometry.cells=[1,1]",
                                "particle.position=[0.5,50]", "particle.velocity=[0,0,0]",
                                std::string("particle.spin=[") + (spin ? num(kSpin0) : "0") + ",0,0]",
                                "physics.magnus=true", "physics.torque=true", "numerics.dt=" + num(dt),
                                "numerics.integrator=\"" + m.integrator + "\"", "numerics.rtol=" + num(m.rtol),
                                "run.t_end=" + num(kT2), "output.series_interval=0", "output.field_interval=0"});
}

struct State {
  double vy = 0, vz = 0, wx = 0;
};
struct RunOut {
  State at1, at2;
  double cpuStep = 1e300, cpuMove = 1e300;  // [s] whole step loop, move phase (min over repeats)
  long long steps = 0;
  int particles = 0;
  bool identical = true;
};

// One run of the step loop to t2 with n identical particles; states of particle 0 at t1 and t2.
RunOut runOnce(bool spin, const Method& m, double dt, int n) {
  Scene s = makeScene(spin, m, dt);
  Simulation sim(s, 1);
  {
    ParticleStore& p = sim.mutableParticles();
    const double y = p.y[0], z = p.z[0], vx = p.vx[0], vy = p.vy[0], vz = p.vz[0], wx = p.wx[0], wy = p.wy[0],
                 wz = p.wz[0];
    p.reserve(n);
    for (int i = 1; i < n; ++i) p.push(y, z, vx, vy, vz, wx, wy, wz);
  }
  const long long k1 = std::llround(kT1 / dt), k2 = s.stepCount();
  if (std::fabs(k1 * dt - kT1) > 1e-12 || std::fabs(k2 * dt - kT2) > 1e-12) {
    std::fprintf(stderr, "dt = %g does not divide t1 and t2\n", dt);
    std::exit(2);
  }
  RunOut r;
  r.particles = n;
  // The first kWarm steps grow the sort scratch and per-particle arrays to n (page faults); they are
  // run but not timed, so the figure is the steady cost of a step.
  constexpr long long kWarm = 2;
  r.steps = k2 - kWarm;
  double cpu = 0;
  for (long long k = 1; k <= k2; ++k) {
    if (k == kWarm + 1) sim.resetPhaseTimes();
    double c0 = threadCpuSeconds();
    sim.step();
    if (k > kWarm) cpu += threadCpuSeconds() - c0;
    if (k == k1 || k == k2) {
      const ParticleStore& p = sim.particles();
      State st{p.vy[0], p.vz[0], p.wx[0]};
      if (p.size() != static_cast<std::size_t>(n)) r.identical = false;
      for (std::size_t i = 1; i < p.size(); ++i)
        if (p.vy[i] != st.vy || p.vz[i] != st.vz || p.wx[i] != st.wx) r.identical = false;
      (k == k1 ? r.at1 : r.at2) = st;
    }
  }
  r.cpuStep = cpu;
  r.cpuMove = sim.phaseTimes().move;
  return r;
}

// Merge a repeat into the best so far: minimum CPU, and the same (deterministic) states.
void merge(RunOut& best, const RunOut& r, bool first) {
  if (first) {
    best = r;
    return;
  }
  if (r.at1.vz != best.at1.vz || r.at2.vy != best.at2.vy || r.at2.wx != best.at2.wx || !r.identical)
    best.identical = false;
  best.cpuStep = std::min(best.cpuStep, r.cpuStep);
  best.cpuMove = std::min(best.cpuMove, r.cpuMove);
}

RunOut measure(bool spin, const Method& m, double dt, int n, int repeats) {
  RunOut best;
  for (int k = 0; k < repeats; ++k) merge(best, runOnce(spin, m, dt, n), k == 0);
  return best;
}

double relErr(double x, double ref) { return std::fabs(x - ref) / std::fabs(ref); }

struct Row {
  bool spin;
  Method m;
  double dt;
  double eVz1, eVz2, eVy1, eVy2, eWx1, eWx2;
  double nsStep, nsMove;  // per particle-step
  double usPerParticle;   // CPU per particle to reach t2 (whole step loop, steady cost per step x steps) [us]
  int particles;
};

// Closed form of the drag case while Re stays in one Morsi-Alexander range (1-D, no spin):
// u = U - v_z relaxes by du/dt = g - c (a1 u^2 + a2 (nu/d) u + a3 (nu/d)^2), c = rho_f A / (2 m),
// = -c a1 (u - u*)(u - u2); r = (u - u*)/(u - u2) decays as exp(-c a1 (u* - u2) t).
struct Analytic {
  bool valid = false;
  double uStar = 0, u2 = 0, rate = 0, r0 = 0;
  double vz(double t) const {
    double r = r0 * std::exp(-rate * t);
    return kGas - (uStar - r * u2) / (1 - r);
  }
};
Analytic analytic(const Scene& s) {
  const double d = s.particles.diameter, nu = s.gas.kinematic_viscosity, m = s.particles.mass();
  const double A = std::numbers::pi * d * d / 4, c = 0.5 * s.gas.density * A / m, g = -s.physics.gravity[1];
  const double u0 = kGas;
  const auto& rg = physics::MorsiAlexander::rangeFor(u0 * d / nu);
  const double a = rg.a1, b = rg.a2 * nu / d, q = rg.a3 * (nu / d) * (nu / d) - g / c;
  const double disc = b * b - 4 * a * q;
  Analytic an;
  if (a <= 0 || disc <= 0) return an;
  an.uStar = (-b + std::sqrt(disc)) / (2 * a);
  an.u2 = (-b - std::sqrt(disc)) / (2 * a);
  an.rate = c * a * (an.uStar - an.u2);
  an.r0 = (u0 - an.uStar) / (u0 - an.u2);
  // Valid if the whole path u0 -> u* stays in the range of u0.
  an.valid = &physics::MorsiAlexander::rangeFor(an.uStar * d / nu) == &rg;
  return an;
}

std::string pct(double e) {
  char b[32];
  if (!(e >= 0)) return "-";
  if (e < 1e-3 * 0.01) std::snprintf(b, sizeof b, "%.1e", 100 * e);
  else std::snprintf(b, sizeof b, "%.4f", 100 * e);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::string outDir = "docs";
  int nExplicit = 10000, nCvode = 100, repeats = 5;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) outDir = argv[++i];
    else if (a == "--particles" && i + 1 < argc) nExplicit = std::stoi(argv[++i]);
    else if (a == "--cvode-particles" && i + 1 < argc) nCvode = std::stoi(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc) repeats = std::stoi(argv[++i]);
    else if (a == "--quick") quick = true;
    else {
      std::fprintf(stderr, "usage: %s [--out DIR] [--particles N] [--cvode-particles N] [--repeats R] [--quick]\n",
                   argv[0]);
      return 2;
    }
  }
  std::string command = std::filesystem::path(argv[0]).filename().string();
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<double> dts = {8e-3, 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4};
  if (quick) dts = {4e-3, 1e-3, 5e-4, 2.5e-4}, repeats = 1;
  std::vector<Method> methods = {{"euler", 1e-8}, {"semi_implicit", 1e-8}, {"rk2", 1e-8}, {"exponential", 1e-8},
                                 {"cvode", 1e-2}, {"cvode", 1e-3},        {"cvode", 1e-4}, {"cvode", 1e-6},
                                 {"cvode", 1e-8}};
  if (quick) methods = {{"euler", 1e-8}, {"semi_implicit", 1e-8}, {"rk2", 1e-8}, {"exponential", 1e-8}, {"cvode", 1e-6}};

  // References: CVODE at rtol 1e-12 (one particle) at the largest dt of the ladder: CVODE restarts
  // every step, and each restart adds its own error, so fewer restarts are more accurate. A second
  // one at the smallest dt and (drag case) the closed form bound its error.
  const Method ref{"cvode", 1e-12};
  RunOut refDrag = measure(false, ref, dts.front(), 1, 1), refSpin = measure(true, ref, dts.front(), 1, 1);
  RunOut refDragFine = measure(false, ref, dts.back(), 1, 1), refSpinFine = measure(true, ref, dts.back(), 1, 1);
  const Scene probe = makeScene(false, ref, 5e-4);
  const Analytic an = analytic(probe);
  std::printf("reference drag: vz(%.3f) = %.15g, vz(%.3f) = %.15g\n", kT1, refDrag.at1.vz, kT2, refDrag.at2.vz);
  std::printf("reference spin: vy = %.15g, %.15g; wx = %.15g, %.15g\n", refSpin.at1.vy, refSpin.at2.vy, refSpin.at1.wx,
              refSpin.at2.wx);
  double refVsAnalytic = NAN, fineVsAnalytic = NAN;
  if (an.valid) {
    refVsAnalytic = std::max(relErr(refDrag.at1.vz, an.vz(kT1)), relErr(refDrag.at2.vz, an.vz(kT2)));
    fineVsAnalytic = std::max(relErr(refDragFine.at1.vz, an.vz(kT1)), relErr(refDragFine.at2.vz, an.vz(kT2)));
    std::printf("closed form: vz = %.15g, %.15g; vs CVODE 1e-12 at dt %g: %.2e, at dt %g: %.2e (relative, worst of t1, t2)\n",
                an.vz(kT1), an.vz(kT2), dts.front(), refVsAnalytic, dts.back(), fineVsAnalytic);
  }
  const double refSpread = std::max({relErr(refDragFine.at1.vz, refDrag.at1.vz), relErr(refDragFine.at2.vz, refDrag.at2.vz),
                                     relErr(refSpinFine.at1.vy, refSpin.at1.vy), relErr(refSpinFine.at2.vy, refSpin.at2.vy),
                                     relErr(refSpinFine.at1.wx, refSpin.at1.wx), relErr(refSpinFine.at2.wx, refSpin.at2.wx)});
  std::printf("CVODE 1e-12 at dt %.3g vs %.3g: %.2e (worst relative)\n", dts.front(), dts.back(), refSpread);

  // Relaxation times of the paper's particle (d = 0.5 mm, rho_p = 2620 kg/m^3) in air.
  const double d = probe.particles.diameter, m = probe.particles.mass(), I = probe.particles.inertia();
  const double nu = probe.gas.kinematic_viscosity, mu = probe.gas.mu();
  const physics::DragParams dp{probe.gas.density, nu, d, std::numbers::pi * d * d / 4};
  const physics::TorqueParams tp{probe.gas.density, nu, d};
  const double tauStokes = probe.particles.density * d * d / (18 * mu);
  const double tauRelease = m / physics::dragFactor(dp, kGas);
  const double uT = an.valid ? an.uStar : NAN;
  const double tauTerminal = m / physics::dragFactor(dp, uT);
  const double tauLinear = an.valid ? 1.0 / an.rate : NAN;  // e-folding of (u - u*) near terminal
  // Local linearised relaxation time m / (d(k_d u)/du) at release (the rate forward Euler's error
  // scales with: relative error about dt / (2 tau) early in the transient).
  const double h = 1e-6, tauLinRelease = m / ((physics::dragFactor(dp, kGas + h) * (kGas + h) -
                                                physics::dragFactor(dp, kGas - h) * (kGas - h)) / (2 * h));
  const double tauSpin0 = I / physics::torqueFactor(tp, kSpin0), tauSpinStokes = I / physics::torqueFactor(tp, 1.0);
  std::printf("tau_p: Stokes %.4f s, m/k_d at release (|u_R| = 5) %.4f s, at terminal (%.4f m/s) %.4f s, "
              "linearised at release %.4f s, approach to terminal %.4f s; spin: I/k_t at %.0f rad/s %.4f s, Stokes %.4f s\n",
              tauStokes, tauRelease, uT, tauTerminal, tauLinRelease, tauLinear, kSpin0, tauSpin0, tauSpinStokes);

  // Every setting once per repeat, the repeats interleaved (the settings in the same order each
  // time), so that a slow spell of the shared machine hits all settings alike; CPU = minimum over
  // repeats (cvode: at most 3 repeats, it is 100x the cost and timed on fewer particles).
  struct Setting {
    bool spin;
    Method m;
    double dt;
    int n;
    RunOut best;
  };
  std::vector<Setting> settings;
  for (bool spin : {false, true})
    for (const Method& me : methods)
      for (double dt : dts) settings.push_back({spin, me, dt, me.integrator == "cvode" ? nCvode : nExplicit, {}});
  const int cvodeRepeats = std::min(repeats, 3);
  for (int rep = 0; rep < repeats; ++rep) {
    for (Setting& st : settings)
      if (st.m.integrator != "cvode" || rep < cvodeRepeats) merge(st.best, runOnce(st.spin, st.m, st.dt, st.n), rep == 0);
    std::printf("repeat %d of %d done\n", rep + 1, repeats);
    std::fflush(stdout);
  }
  std::vector<Row> rows;
  for (const Setting& st : settings) {
    const bool spin = st.spin;
    const Method& me = st.m;
    const double dt = st.dt;
    const int n = st.n;
    const RunOut& r = st.best;
    const RunOut& rf = spin ? refSpin : refDrag;
    if (!r.identical) std::fprintf(stderr, "warning: copies or repeats differ (%s, dt %g)\n", me.label().c_str(), dt);
    Row row{spin, me, dt, relErr(r.at1.vz, rf.at1.vz), relErr(r.at2.vz, rf.at2.vz), NAN, NAN, NAN, NAN,
            1e9 * r.cpuStep / (double(r.steps) * n), 1e9 * r.cpuMove / (double(r.steps) * n),
            1e6 * r.cpuStep / (double(r.steps) * n) * double(std::llround(kT2 / dt)), n};
    if (spin) {
      row.eVy1 = relErr(r.at1.vy, rf.at1.vy), row.eVy2 = relErr(r.at2.vy, rf.at2.vy);
      row.eWx1 = relErr(r.at1.wx, rf.at1.wx), row.eWx2 = relErr(r.at2.wx, rf.at2.wx);
    }
    rows.push_back(row);
    std::printf("%-4s %-16s dt %.3e  vz %s/%s %%  vy %s/%s %%  wx %s/%s %%  %.1f ns/particle-step (move %.1f)\n",
                spin ? "spin" : "drag", me.label().c_str(), dt, pct(row.eVz1).c_str(), pct(row.eVz2).c_str(),
                pct(row.eVy1).c_str(), pct(row.eVy2).c_str(), pct(row.eWx1).c_str(), pct(row.eWx2).c_str(),
                row.nsStep, row.nsMove);
  }

  // Quantities: (case, name, error accessor = worst of t1 and t2).
  struct Quantity {
    bool spin;
    std::string key, title;
    double (*err)(const Row&);
  };
  const std::vector<Quantity> quantities = {
      {false, "vz", "drag case: v_z", [](const Row& r) { return std::max(r.eVz1, r.eVz2); }},
      {true, "vy", "spin case: v_y", [](const Row& r) { return std::max(r.eVy1, r.eVy2); }},
      {true, "wx", "spin case: w_x", [](const Row& r) { return std::max(r.eWx1, r.eWx2); }}};

  // Observed order between consecutive dt (log2 of the error ratio), per quantity.
  auto order = [&](const Quantity& q, const Row& r) {
    for (const Row& o : rows)
      if (o.spin == r.spin && o.m.label() == r.m.label() && std::fabs(o.dt - 2 * r.dt) < 1e-15)
        return std::log2(q.err(o) / q.err(r));
    return double(NAN);
  };
  // Cheapest setting meeting 1 %: the largest dt at which this and every smaller dt of the ladder
  // are within 1 % (no credit for a lucky sign change at one large dt).
  auto cheapest = [&](const Quantity& q, const std::string& label) -> const Row* {
    const Row* best = nullptr;
    for (auto it = dts.rbegin(); it != dts.rend(); ++it)
      for (const Row& r : rows)
        if (r.spin == q.spin && r.m.label() == label && r.dt == *it) {
          if (!(q.err(r) <= kTol)) return best;
          best = &r;
        }
    return best;
  };

  std::filesystem::create_directories(outDir);
  const std::string base = outDir + "/work_precision_integrators";
  const std::string tmp = (std::filesystem::temp_directory_path() / ("riser-wpi-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(tmp);
  const double wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  double load[3] = {NAN, NAN, NAN};
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = NAN;
    std::fclose(f);
  }

  // Data for gnuplot: one block per (quantity, method); columns
  // dt, error (worst of t1, t2), CPU per particle to t2 [us], ns per particle-step, move ns.
  {
    std::ofstream dat(base + ".dat");
    dat << "# riser_bench_work_precision_integrators: blocks (index) = quantity x method, in order\n";
    int index = 0;
    for (const Quantity& q : quantities)
      for (const Method& me : methods) {
        dat << "# index " << index++ << ": " << q.key << " " << me.label() << "\n"
            << "# dt error_worst_t1_t2 error_t1 error_t2 cpu_us_per_particle_to_t2 ns_per_particle_step move_ns\n";
        for (const Row& r : rows)
          if (r.spin == q.spin && r.m.label() == me.label()) {
            double e1 = q.key == "vz" ? r.eVz1 : q.key == "vy" ? r.eVy1 : r.eWx1;
            double e2 = q.key == "vz" ? r.eVz2 : q.key == "vy" ? r.eVy2 : r.eWx2;
            dat << num(r.dt) << " " << num(std::max(q.err(r), 1e-17)) << " " << num(e1) << " " << num(e2) << " "
                << num(r.usPerParticle) << " " << num(r.nsStep) << " " << num(r.nsMove) << "\n";
          }
        dat << "\n\n";
      }
  }

  // Markdown.
  {
    std::ofstream md(base + ".md");
    char buf[1024];
    md << "# Particle-integrator work-precision (generated by riser_bench_work_precision_integrators)\n\n";
    std::snprintf(buf, sizeof buf,
                  "Command: `%s`. Particles per timing run: %d (cvode: %d), "
                  "repeats %d interleaved (cvode %d), minimum CPU, thread CPU time. Bench wall "
                  "time %.0f s, load average at the end %.2f. Errors are relative, |x - x_ref| / |x_ref|, at t1 = "
                  "%.3f s and t2 = %.1f s; reference CVODE rtol 1e-12 at dt = %g (the fewest restarts).\n\n",
                  command.c_str(), nExplicit, nCvode, repeats, std::min(repeats, 3), wallSeconds, load[0], kT1, kT2, dts.front());
    md << buf;
    std::snprintf(buf, sizeof buf,
                  "Reference checks (worst relative difference over the reference values): closed form (drag case) "
                  "vs CVODE 1e-12 at dt = %g: %.1e, at dt = %g: %.1e; CVODE 1e-12 at dt = %g vs dt = %g, both "
                  "cases: %.1e.\n\n",
                  dts.front(), refVsAnalytic, dts.back(), fineVsAnalytic, dts.front(), dts.back(), refSpread);
    md << buf;
    std::snprintf(buf, sizeof buf,
                  "Reference values: drag v_z(t1) = %.10g, v_z(t2) = %.10g m/s; spin v_y(t1) = %.6e, v_y(t2) = "
                  "%.6e m/s, w_x(t1) = %.8g, w_x(t2) = %.8g rad/s.\n\n",
                  refDrag.at1.vz, refDrag.at2.vz, refSpin.at1.vy, refSpin.at2.vy, refSpin.at1.wx, refSpin.at2.wx);
    md << buf;
    std::snprintf(buf, sizeof buf,
                  "Relaxation times (d = %.2g m, rho_p = %.0f kg/m^3, air): Stokes rho_p d^2/(18 mu) = %.3f s; "
                  "m/k_d at release (|u_R| = %.0f m/s, Re = %.0f) = %.4f s; at terminal (|u_R| = %.4f m/s, Re = %.0f) "
                  "= %.4f s; linearised, m/(d(k_d u)/du), at release %.4f s and at terminal (the closed form's "
                  "decay time) %.4f s. Spin: I/k_t at w = %.0f rad/s = %.4f s, Stokes torque %.4f s.\n\n",
                  d, probe.particles.density, tauStokes, kGas, kGas * d / nu, tauRelease, uT, uT * d / nu,
                  tauTerminal, tauLinRelease, tauLinear, kSpin0, tauSpin0, tauSpinStokes);
    md << buf;
    md << "## Cheapest setting within 1 % (this dt and every smaller dt of the ladder)\n\n"
          "| integrator | drag: v_z | spin: v_y | spin: w_x |\n|---|---|---|---|\n";
    for (const Method& me : methods) {
      md << "| " << me.label();
      for (const Quantity& q : quantities) {
        const Row* r = cheapest(q, me.label());
        if (!r) md << " | none in the ladder";
        else {
          std::snprintf(buf, sizeof buf, " | dt %g%s: %s %%, %.3g us/particle to t2", r->dt,
                        r->dt == dts.front() ? " (largest tried)" : "", pct(q.err(*r)).c_str(), r->usPerParticle);
          md << buf;
        }
      }
      md << " |\n";
    }
    md << "\nThe default (euler, dt = 5e-4):";
    for (const Quantity& q : quantities)
      for (const Row& r : rows)
        if (r.spin == q.spin && r.m.integrator == "euler" && r.dt == 5e-4) {
          std::snprintf(buf, sizeof buf, " %s %s %% (%s);", q.title.c_str(), pct(q.err(r)).c_str(),
                        q.err(r) <= kTol ? "meets 1 %" : "misses 1 %");
          md << buf;
        }
    md << "\n\n## All settings\n\n"
          "Order: log2 of the worst-time error at 2 dt over that at dt (drag rows: v_z; spin rows: v_y / w_x). "
          "ns per particle-step: thread CPU of the whole step (move phase in brackets), steady steps only; CPU "
          "per particle to t2 = that x steps.\n\n"
          "| case | integrator | dt [s] | v_z err t1 [%] | v_z err t2 [%] | v_y err t1 [%] | v_y err t2 [%] | "
          "w_x err t1 [%] | w_x err t2 [%] | order | ns per particle-step (move) | "
          "CPU us per particle to t2 |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
      std::string ord;
      for (const Quantity& q : quantities)
        if (q.spin == r.spin) {
          double o = order(q, r);
          char b[16];
          std::snprintf(b, sizeof b, "%.2f", o);
          ord += (ord.empty() ? "" : " / ") + std::string(std::isnan(o) ? "-" : b);
        }
      std::snprintf(buf, sizeof buf, "| %s | %s | %g | %s | %s | %s | %s | %s | %s | %s | %.1f (%.1f) | %.3g |\n",
                    r.spin ? "spin" : "drag", r.m.label().c_str(), r.dt, pct(r.eVz1).c_str(), pct(r.eVz2).c_str(),
                    pct(r.eVy1).c_str(), pct(r.eVy2).c_str(), pct(r.eWx1).c_str(), pct(r.eWx2).c_str(), ord.c_str(),
                    r.nsStep, r.nsMove, r.usPerParticle);
      md << buf;
    }
  }

  // Plots: error vs CPU time per particle (to t2) for each quantity, and error vs dt (orders).
  auto plot = [&](const std::string& name, const std::string& title, const std::string& xcol,
                  const std::string& xlabel, int q0) {
    std::string gp = tmp + "/" + name + ".gp";
    std::ofstream g(gp);
    g << "set terminal pngcairo size 860,600 noenhanced\nset output '" << base << "_" << name << ".png'\n"
      << "set logscale xy\nset format y '%g'\nset xlabel '" << xlabel << "'\nset ylabel 'relative error (0.01 = 1 %), worst of t = "
      << kT1 << " and " << kT2 << " s'\nset title '" << title << "'\nset key outside right\nset grid\nplot ";
    const char* pts[] = {"7", "5", "9", "11", "13", "4", "6", "8", "10", "12"};
    const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                            "#17becf", "#bcbd22"};
    for (std::size_t k = 0; k < methods.size(); ++k)
      g << "'" << base << ".dat' index " << q0 + k << " using " << xcol << ":2 with linespoints pt " << pts[k % 10]
        << " lc rgb '" << colors[k % 10] << "' title '" << methods[k].label() << "', ";
    g << "0.01 with lines dt 2 lc rgb 'black' title '1 %'\n";
    g.close();
    if (std::system(("gnuplot " + gp).c_str()) != 0) std::fprintf(stderr, "gnuplot failed for %s\n", name.c_str());
  };
  const int nm = static_cast<int>(methods.size());
  plot("vz", "drag case (release from rest in 5 m/s gas): v_z error vs CPU", "5", "CPU time per particle to t = 0.2 s [us]", 0);
  plot("vy", "spin case (w_x0 = 3000 rad/s): v_y error vs CPU", "5", "CPU time per particle to t = 0.2 s [us]", nm);
  plot("wx", "spin case (w_x0 = 3000 rad/s): w_x error vs CPU", "5", "CPU time per particle to t = 0.2 s [us]", 2 * nm);
  plot("order", "drag case: v_z error vs dt", "1", "dt [s]", 0);
  std::filesystem::remove_all(tmp);
  std::printf("wrote %s.md, %s.dat, %s_{vz,vy,wx,order}.png; wall %.0f s\n", base.c_str(), base.c_str(), base.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  return 0;
}
