//! `riser bench reference`: the reference throughput benchmark (docs/PERFORMANCE.md). The paper's
//! U = 5 m/s, W = 80 mm riser in developed flow (from a checkpoint made after the transient; made
//! on first use, by default in the per-user cache under a name keyed by the program version and
//! the scene hash), full physics, timed over N steps on one core: particle-steps per second, ns
//! per particle-step, a breakdown by phase, peak resident memory per particle, and the speed-up of
//! each pruned variant measured in the same run. Last line: `particle-steps/s: <number>`.
#include "app/bench.hpp"
#include "app/cli.hpp"

#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/run/Runner.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/CpuTime.hpp"
#include "core/util/Errors.hpp"
#include "core/util/UserCache.hpp"

namespace riser::app {

namespace {
// Figures are CPU time of the stepping thread (robust on a shared machine); wall time is printed
// beside them.
struct Timing {
  double seconds = 0, wall = 0, particleSteps = 0;
  PhaseTimes phases;
  double meanParticles = 0;
};

// The figure's clock is the stepping thread's CPU time with one thread (robust on a loaded
// machine), wall time with several (the workers' time is not the caller's).
Timing timeSteps(Simulation& sim, int steps) {
  sim.resetPhaseTimes();
  Timing t;
  auto t0 = std::chrono::steady_clock::now();
  double (*const clock)() = sim.threads() > 1 ? &wallSeconds : &threadCpuSeconds;
  double c0 = clock();
  for (int k = 0; k < steps; ++k) {
    t.particleSteps += static_cast<double>(sim.particles().size());
    sim.step();
  }
  t.seconds = clock() - c0;
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.phases = sim.phaseTimes();
  t.meanParticles = t.particleSteps / steps;
  return t;
}

double peakRssBytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) * 1024.0;
}
}  // namespace

int benchMain(int argc, char** argv) {
  CLI::App app{"Reference throughput benchmark; see docs/PERFORMANCE.md", "riser bench"};
  std::string which = "reference", checkpoint;
  int steps = 1000;
  int threads = 1;
  double develop = 6.0;
  bool variants = true;
  double baseline = 0;
  app.add_option("which", which, "benchmark name (reference)");
  app.add_option("--steps", steps, "steps to time (>= 1000 for the recorded figure)")->check(CLI::PositiveNumber);
  app.add_option("--checkpoint", checkpoint,
                 "developed-flow checkpoint (made if missing); default: bench-reference-VERSION-SCENEHASH.ckpt in "
                 "$XDG_CACHE_HOME/riser, else ~/.cache/riser");
  app.add_option("--develop", develop, "simulated seconds of transient before the checkpoint")
      ->check(CLI::PositiveNumber);
  app.add_option("--variants", variants, "also time the pruned variants (true|false)");
  app.add_option("--baseline", baseline, "particle-steps/s of the baseline build, for the ratio");
  std::vector<std::string> sets;
  app.add_option("--set", sets, "override a key of the checkpoint's scene for the timed run (repeatable)");
  app.add_option("--threads", threads, "threads of the step (figures then in wall time)")->check(CLI::Range(1, 1024));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  if (which != "reference") throw SceneError("riser bench: unknown benchmark '" + which + "'; valid: reference");
  // The developing run's scene; its hash names the default checkpoint, so a changed default (or
  // --develop) never reuses a state developed under other settings.
  Scene develScene = loadScene("paper", {"run.t_end=" + std::to_string(develop), "output.field_interval=0"});
  if (checkpoint.empty())
    checkpoint =
        (ensureUserCacheDir() / benchCheckpointName(programVersion(), kCheckpointFormat, sceneHash(develScene.resolved))).string();
  if (!std::filesystem::exists(checkpoint)) {
    const std::filesystem::path parent = std::filesystem::path(checkpoint).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      throw SceneError("--checkpoint " + checkpoint + ": no such file, and its directory " + parent.string() +
                       " does not exist to make it in");
    std::printf("making the developed-flow checkpoint: paper scene, %g s, seed 1 -> %s\n", develop, checkpoint.c_str());
    std::fflush(stdout);
    // Developed under a temporary name, renamed when complete: an interrupted or failed run (which
    // writes its checkpoint too) never leaves a state that a later bench would take as developed.
    RunOptions opt;
    opt.out = checkpoint + ".develop.h5";
    opt.checkpoint = checkpoint + ".develop.ckpt";
    opt.checkpointAtEnd = true;
    RunResult r = runScene(develScene, 1, opt);
    auto cleanUp = [&] {
      std::error_code ec;
      for (const std::string& f :
           {opt.out, opt.out + ".part", opt.out + ".failed", opt.checkpoint, opt.checkpoint + ".tmp"})
        std::filesystem::remove(f, ec);
    };
    if (r.status != RunResult::Status::Complete) {
      cleanUp();
      if (r.status == RunResult::Status::Interrupted) {
        std::fprintf(stderr, "riser bench: interrupted while making the checkpoint; nothing kept\n");
        return 128 + r.signal;
      }
      throw SolverError("riser bench: developing run failed: " + r.message);
    }
    std::error_code ec;
    std::filesystem::rename(opt.checkpoint, checkpoint, ec);
    if (ec) throw IoError(checkpoint + ": cannot rename the developed checkpoint into place: " + ec.message());
    cleanUp();  // the developing run's series: not needed once the checkpoint exists
    std::printf("developed in %.1f s wall (%.3g particle-steps/s)\n", r.wallSeconds, r.particleSteps / r.wallSeconds);
  }
  std::printf("checkpoint: %s\n", checkpoint.c_str());
  std::vector<std::string> refSets = {"run.t_end=1000", "output.field_interval=0"};
  refSets.insert(refSets.end(), sets.begin(), sets.end());
  auto sim = simulationFromCheckpoint(checkpoint, refSets);
  sim->setThreads(threads);
  std::printf("reference: paper riser U = 5 m/s, W = 80 mm, t = %.3f s, %zu particles, %d steps, %d thread%s\n",
              sim->time(), sim->particles().size(), steps, threads, threads == 1 ? " (one core)" : "s");
  Timing t = timeSteps(*sim, steps);
  const double ps = t.particleSteps / t.seconds;
  const double ns = 1e9 * t.seconds / t.particleSteps;
  auto share = [&](double x) { return 100.0 * x / t.seconds; };
  const PhaseTimes& p = t.phases;
  if (threads == 1)
    std::printf("particles (mean): %.0f; CPU %.2f s, wall %.2f s (load: the wall figure includes other processes)\n",
                t.meanParticles, t.seconds, t.wall);
  else
    std::printf("particles (mean): %.0f; wall %.2f s on %d threads (every figure below in wall time: an idle machine "
                "is needed)\n", t.meanParticles, t.seconds, threads);
  std::printf("ns per particle-step: %.2f\n", ns);
  std::printf("breakdown [ns/particle-step, %% of step]: inject %.2f (%.1f %%), move %.2f (%.1f %%), sort %.2f (%.1f %%), "
              "collide %.2f (%.1f %%), deposit %.2f (%.1f %%), gas solve %.2f (%.1f %%), output 0 (0 %%: none requested)\n",
              1e9 * p.inject / t.particleSteps, share(p.inject), 1e9 * p.move / t.particleSteps, share(p.move),
              1e9 * p.sort / t.particleSteps, share(p.sort), 1e9 * p.collide / t.particleSteps, share(p.collide),
              1e9 * p.deposit / t.particleSteps, share(p.deposit), 1e9 * p.gas / t.particleSteps, share(p.gas));
  std::printf("gas solve per step: %.3f ms (%.1f %% of the step); SIMPLE iterations at the last step: %lld\n",
              1e3 * p.gas / steps, share(p.gas), static_cast<long long>(sim->counters().last_simple_iterations));
  std::printf("peak resident memory: %.1f MiB, %.0f bytes per particle (whole process, libraries included)\n",
              peakRssBytes() / 1048576.0, peakRssBytes() / sim->particles().size());
  std::printf("particle arrays (state, sort buffers, cell indices, by capacity): %.0f bytes per particle\n",
              static_cast<double>(sim->particleMemoryBytes()) / sim->particles().size());
  if (variants) {
    struct Variant {
      const char* name;
      std::vector<std::string> sets;
    } vs[] = {{"no spin (e_p = 1, mu_p = mu_w = 0, uniform gas)",
               {"gas.model=\"uniform\"", "gas.uniform_velocity=[0,5]", "particles.restitution=1", "particles.friction=0",
                "walls.friction=0"}},
              {"uniform gas (no field lookup, no gas solve)", {"gas.model=\"uniform\"", "gas.uniform_velocity=[0,5]"}},
              {"one-way coupling (gas solved once)", {"gas.coupling=\"one_way\""}},
              {"no collisions", {"physics.collisions=false"}},
              {"setting: SIMPLE relaxation 0.7 / 0.3 (Patankar)", {"gas.relax_velocity=0.7", "gas.relax_pressure=0.3"}}};
    for (auto& v : vs) {
      std::vector<std::string> sets = v.sets;
      sets.push_back("run.t_end=1000");
      sets.push_back("output.field_interval=0");
      auto vsim = simulationFromCheckpoint(checkpoint, sets);
      vsim->setThreads(threads);
      Timing vt = timeSteps(*vsim, std::max(100, steps / 4));
      double vps = vt.particleSteps / vt.seconds;
      std::printf("variant %-52s %.3g particle-steps/s, speed-up %.2fx, gas %.2f ms/step, %lld SIMPLE iterations (skips: ",
                  v.name, vps, vps / ps, 1e3 * vt.phases.gas / std::max(100, steps / 4),
                  static_cast<long long>(vsim->counters().last_simple_iterations));
      auto sk = vsim->activeTerms().skipped();
      for (std::size_t i = 0; i < sk.size(); ++i) std::printf("%s%s", i ? "; " : "", sk[i].c_str());
      std::printf(")\n");
    }
  }
  if (baseline > 0) std::printf("ratio to baseline (%.4g particle-steps/s): %.3f\n", baseline, ps / baseline);
  std::printf("particle-steps/s: %.6g\n", ps);
  return 0;
}

}  // namespace riser::app
