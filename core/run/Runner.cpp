#include "core/run/Runner.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/io/DatasetNames.hpp"
#include "core/io/H5.hpp"
#include "core/io/Output.hpp"
#include "core/util/Errors.hpp"

namespace riser {

namespace {

std::atomic<int> gSignal{0};
extern "C" void onSignal(int sig) { gSignal.store(sig); }

struct SignalGuard {
  struct sigaction oldInt {}, oldTerm {};
  bool active;
  explicit SignalGuard(bool on) : active(on) {
    if (!active) return;
    gSignal.store(0);
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &oldInt);
    sigaction(SIGTERM, &sa, &oldTerm);
  }
  ~SignalGuard() {
    if (!active) return;
    sigaction(SIGINT, &oldInt, nullptr);
    sigaction(SIGTERM, &oldTerm, nullptr);
  }
};

std::int64_t everySteps(double interval, double dt) {
  if (interval <= 0) return 0;
  return std::max<std::int64_t>(1, std::llround(interval / dt));
}

std::string checkpointPath(const RunOptions& opt) { return opt.checkpoint.empty() ? opt.out + ".ckpt" : opt.checkpoint; }

RunResult drive(Simulation& sim, const RunOptions& opt, Series series, FieldWriter fields, const h5::File* resumeFrom) {
  sim.setThreads(opt.threads);
  using clock = std::chrono::steady_clock;
  const Scene& sc = sim.scene();
  if (opt.out.size() < 4 || opt.out.substr(opt.out.size() - 3) != ".h5")
    throw SceneError("--out " + opt.out + ": expected a file name ending in .h5");
  const std::string part = opt.out + ".part";
  std::error_code ec;
  auto parent = std::filesystem::path(opt.out).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw IoError(opt.out + ": output directory " + parent.string() + " does not exist");
  std::filesystem::remove(opt.out + ".failed", ec);
  // A checkpoint half-written by a killed process (SIGKILL, e.g. scancel -s KILL): never read,
  // and the next checkpoint would overwrite it, but a run that never writes one would leave it.
  const std::string staleCheckpoint = checkpointTempPath(checkpointPath(opt));
  std::filesystem::remove(staleCheckpoint, ec);
  h5::File f = h5::File::create(part);
  writeRootAttributes(f, sc, sim.seed(), sim.activeTerms().skipped());
  const std::int64_t steps = sc.stepCount();
  const std::int64_t seriesEvery = std::max<std::int64_t>(1, everySteps(sc.output.series_interval, sc.numerics.dt));
  const std::int64_t fieldEvery = everySteps(sc.output.field_interval, sc.numerics.dt);
  const std::int64_t ckptEvery = everySteps(sc.output.checkpoint_interval, sc.numerics.dt);
  if (fieldEvery > 0) {
    if (resumeFrom && resumeFrom->exists(io::names::kFields)) {
      f.copyFrom(*resumeFrom, io::names::kFields);
      fields.times = resumeFrom->readDoubles("/state/field_times");
    } else {
      fields.create(f, sc);
    }
  }
  if (opt.beforeStart) opt.beforeStart(sim);
  SignalGuard guard(opt.handleSignals);
  RunResult res;
  auto t0 = clock::now();
  auto lastProgress = t0;
  const bool tty = opt.progress && isatty(STDERR_FILENO);
  std::int64_t particleSteps = 0;
  // The progress line's cost model (elapsed = a steps + b particle-steps): its normal equations' sums.
  struct { double ss = 0, sp = 0, pp = 0, st = 0, pt = 0; } eta;
  const std::int64_t firstStep = sim.stepIndex();
  auto regularOutput = [&]() {
    const std::int64_t k = sim.stepIndex();
    if (k % seriesEvery == 0) series.sample(sim.seriesSample());
    if (fieldEvery > 0 && k % fieldEvery == 0) {
      FieldFrame frame;
      sim.fieldFrame(frame);
      fields.append(f, frame, sim.time());
    }
  };
  auto checkpoint = [&] {
    writeCheckpoint(checkpointPath(opt), sc, sim.seed(), sim.activeTerms().skipped(), sim.checkpointView(), series, &f,
                    fields);
  };
  auto finishFailed = [&](const std::string& msg) {
    res.status = RunResult::Status::Failed;
    res.message = msg;
    try {
      series.write(f);
      if (fieldEvery > 0) f.write(io::names::kFieldTime, fields.times);
      f.writeAttribute("/", "status", std::string("failed"));
      f.writeAttribute("/", "error", msg);
      f.writeAttribute("/", "steps", static_cast<std::int64_t>(sim.stepIndex()));
      f.close();
      std::filesystem::rename(part, opt.out + ".failed");
    } catch (const std::exception&) {
    }
    return res;
  };
  try {
    if (!resumeFrom) {
      sim.checkFinite();
      regularOutput();
    }
    while (sim.stepIndex() < steps) {
      particleSteps += static_cast<std::int64_t>(sim.particles().size());
      sim.step();
      if (opt.afterStep) opt.afterStep(sim);
      // Every step: a non-finite value is caught at the step it appears, not at the next sample.
      if (!sim.allFinite()) sim.checkFinite();
      regularOutput();
      if (ckptEvery > 0 && sim.stepIndex() % ckptEvery == 0 && sim.stepIndex() < steps)
        checkpoint();
      if (int sig = gSignal.load()) {
        checkpoint();
        res.status = RunResult::Status::Interrupted;
        res.signal = sig;
        res.steps = sim.stepIndex();
        res.message = "interrupted by signal " + std::to_string(sig) + " at step " + std::to_string(sim.stepIndex()) +
                      " (t = " + std::to_string(sim.time()) + " s); checkpoint written to " + checkpointPath(opt) +
                      "; continue with: riser run --resume " + checkpointPath(opt) + " --out " + opt.out;
        f.writeAttribute("/", "status", std::string("interrupted"));
        f.close();  // FILE.h5.part stays: it never counts as finished
        return res;
      }
      if (tty) {
        auto now = clock::now();
        if (now - lastProgress > std::chrono::seconds(1)) {
          lastProgress = now;
          double el = std::chrono::duration<double>(now - t0).count();
          // A step costs a fixed part (the gas) plus a part per particle, and a filling riser's
          // particles grow: fit elapsed = a steps + b particle-steps (least squares over the
          // progress samples, through the origin) and charge the steps left at today's count. The
          // step fraction alone said "8 s left" while the particles still tripled.
          const double st = static_cast<double>(sim.stepIndex() - firstStep), ps = static_cast<double>(particleSteps);
          eta.ss += st * st, eta.sp += st * ps, eta.pp += ps * ps, eta.st += st * el, eta.pt += ps * el;
          const double det = eta.ss * eta.pp - eta.sp * eta.sp;
          double a = (eta.st * eta.pp - eta.pt * eta.sp) / det, b = (eta.pt * eta.ss - eta.st * eta.sp) / det;
          if (!(det > 1e-12 * eta.ss * eta.pp) || !(a >= 0) || !(b >= 0)) a = st > 0 ? el / st : 0, b = 0;
          const double stepsLeft = static_cast<double>(steps - sim.stepIndex());
          const double left = stepsLeft * (a + b * static_cast<double>(sim.particles().size()));
          std::fprintf(stderr, "\rt = %.3f / %.3f s  particles %zu  %.0f s left   ", sim.time(), sc.run.t_end,
                       sim.particles().size(), left);
        }
      }
    }
    if (opt.checkpointAtEnd) checkpoint();
    // The end is always sampled, after the checkpoint so that a resumed run's series equals an
    // uninterrupted one.
    if (sim.stepIndex() % seriesEvery != 0) series.sample(sim.seriesSample());
    if (tty) std::fprintf(stderr, "\n");
  } catch (const SolverError& e) {
    return finishFailed(e.what());
  } catch (const IoError& e) {
    return finishFailed(e.what());
  }
  res.wallSeconds = std::chrono::duration<double>(clock::now() - t0).count();
  res.steps = sim.stepIndex();
  res.particleSteps = particleSteps;
  series.write(f);
  if (fieldEvery > 0) f.write(io::names::kFieldTime, fields.times);
  if (sc.output.final_particles) writeParticles(f, "/particles/final", sim.particles());
  f.writeAttribute("/", "steps", static_cast<std::int64_t>(sim.stepIndex()));
  f.writeAttribute("/", "wall_time", res.wallSeconds);
  f.writeAttribute("/", "status", std::string("complete"));
  f.flush();  // a write error (disk full) surfaces here as IoError: FILE.h5.part is never renamed
  f.close();
  if (fieldEvery > 0) writeXdmf(opt.out, sc, fields.times);
  std::filesystem::rename(part, opt.out);
  std::filesystem::remove(staleCheckpoint, ec);  // the realization is complete: no temporary name stays
  return res;
}

}  // namespace

RunResult runScene(const Scene& scene, std::uint64_t seed, const RunOptions& opt) {
  Simulation sim(scene, seed);
  return drive(sim, opt, Series{}, FieldWriter{}, nullptr);
}

namespace {
std::unique_ptr<Simulation> restore(const h5::File& ck, const std::string& checkpoint,
                                    const std::vector<std::string>& overrides) {
  if (!ck.hasAttribute("/", "kind") || ck.readStringAttribute("/", "kind") != "riser-checkpoint")
    throw SceneError(checkpoint + ": not a riser checkpoint");
  nlohmann::json doc = parseJsonText(ck.readStringAttribute("/", "scene"), checkpoint + "@scene");
  for (auto& o : overrides) applyOverride(doc, o);
  Scene scene = parseScene(resolveScene(doc, checkpoint));
  auto seed = static_cast<std::uint64_t>(ck.readIntAttribute("/", "seed"));
  auto sim = std::make_unique<Simulation>(scene, seed);
  const CheckpointState st = readCheckpointState(ck, checkpoint);
  sim->restoreState(st);
  return sim;
}
}  // namespace

std::unique_ptr<Simulation> simulationFromCheckpoint(const std::string& checkpoint,
                                                     const std::vector<std::string>& overrides) {
  h5::File ck = h5::File::openRead(checkpoint);
  return restore(ck, checkpoint, overrides);
}

RunResult resumeRun(const std::string& checkpoint, const std::vector<std::string>& overrides, const RunOptions& opt) {
  h5::File ck = h5::File::openRead(checkpoint);
  std::unique_ptr<Simulation> simp = restore(ck, checkpoint, overrides);
  Simulation& sim = *simp;
  const Scene& scene = sim.scene();
  const std::int64_t step0 = sim.stepIndex();
  Series series;
  series.read(ck);
  if (step0 >= scene.stepCount())
    throw SceneError(checkpoint + ": the checkpoint is at step " + std::to_string(step0) + " (t = " +
                     std::to_string(sim.time()) + " s), not before run.t_end; raise it with --set run.t_end=...");
  // The realization runs again from this checkpoint: a successor half-written beside it by a
  // killed process goes (drive() removes the one of the checkpoint it writes, if another).
  std::error_code ec;
  std::filesystem::remove(checkpointTempPath(checkpoint), ec);
  return drive(sim, opt, series, FieldWriter{}, &ck);
}

}  // namespace riser
