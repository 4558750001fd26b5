#include "core/run/Runner.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/io/H5.hpp"
#include "core/util/Errors.hpp"

namespace riser {

const char* programVersion() { return RISER_VERSION; }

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

//! The time series, each under its name in /series/NAME (docs/OUTPUT.md): one line per series
//! here, read from the simulation at each sample; adding a series is one edit.
template <class T>
struct SeriesColumn {
  const char* name;
  T (*get)(const Simulation&);
};
const SeriesColumn<double> kRealSeries[] = {
    {"time", [](const Simulation& s) { return s.time(); }},
    {"temperature_translational", [](const Simulation& s) { return s.temperatureTranslational(); }},
    {"temperature_rotational", [](const Simulation& s) { return s.temperatureRotational(); }},
    {"kinetic_energy", [](const Simulation& s) { return s.kineticEnergy(); }},
    {"simple_residual", [](const Simulation& s) { return s.counters().last_simple_residual; }},
};
const SeriesColumn<std::int64_t> kIntSeries[] = {
    {"step", [](const Simulation& s) { return s.stepIndex(); }},
    {"particles_in_domain", [](const Simulation& s) { return static_cast<std::int64_t>(s.particles().size()); }},
    {"injected", [](const Simulation& s) { return s.counters().injected; }},
    {"left_top", [](const Simulation& s) { return s.counters().left_top; }},
    {"left_bottom", [](const Simulation& s) { return s.counters().left_bottom; }},
    {"collisions", [](const Simulation& s) { return s.counters().collisions; }},
    {"wall_collisions", [](const Simulation& s) { return s.counters().wall_collisions; }},
    {"subcycled_cells", [](const Simulation& s) { return s.counters().subcycled_cells; }},
    {"nanbu_violations", [](const Simulation& s) { return s.counters().nanbu_violations; }},
    {"floored_cells", [](const Simulation& s) { return s.counters().floored_cells; }},
    {"simple_iterations", [](const Simulation& s) { return s.counters().last_simple_iterations; }},
    {"unconverged_steps", [](const Simulation& s) { return s.counters().unconverged_steps; }},
};

//! Time series buffered in memory (small) and written whole; part of a checkpoint.
struct Series {
  std::vector<std::vector<double>> reals = std::vector<std::vector<double>>(std::size(kRealSeries));
  std::vector<std::vector<std::int64_t>> ints = std::vector<std::vector<std::int64_t>>(std::size(kIntSeries));
  void sample(const Simulation& s) {
    for (std::size_t i = 0; i < std::size(kRealSeries); ++i) reals[i].push_back(kRealSeries[i].get(s));
    for (std::size_t i = 0; i < std::size(kIntSeries); ++i) ints[i].push_back(kIntSeries[i].get(s));
    // Mass balance is exact at every sample: injected = in domain + left top + left bottom.
    const Counters& c = s.counters();
    if (c.injected != static_cast<std::int64_t>(s.particles().size()) + c.left_top + c.left_bottom)
      throw SolverError("step " + std::to_string(s.stepIndex()) + ": mass balance broken (injected " +
                        std::to_string(c.injected) + " != in domain + left)");
  }
  void write(h5::File& f) const {
    for (std::size_t i = 0; i < std::size(kRealSeries); ++i) f.write(std::string("/series/") + kRealSeries[i].name, reals[i]);
    for (std::size_t i = 0; i < std::size(kIntSeries); ++i) f.write(std::string("/series/") + kIntSeries[i].name, ints[i]);
  }
  void read(const h5::File& f) {
    for (std::size_t i = 0; i < std::size(kRealSeries); ++i) reals[i] = f.readDoubles(std::string("/series/") + kRealSeries[i].name);
    for (std::size_t i = 0; i < std::size(kIntSeries); ++i) ints[i] = f.readInts(std::string("/series/") + kIntSeries[i].name);
  }
};

const char* kFieldNames[] = {"solid_fraction", "gas_velocity_y", "gas_velocity_z", "pressure", "particle_velocity_z",
                             "particle_count", "particle_velocity_y"};

struct FieldWriter {
  std::vector<double> times;
  void create(h5::File& f, const Scene& s) {
    const auto& g = s.geometry;
    for (auto* n : kFieldNames) f.createFrames(std::string("/fields/") + n, g.nz, g.ny);
    f.writeAttribute("/fields", "width", g.width);
    f.writeAttribute("/fields", "height", g.height);
    f.writeAttribute("/fields", "ny", static_cast<std::int64_t>(g.ny));
    f.writeAttribute("/fields", "nz", static_cast<std::int64_t>(g.nz));
  }
  void append(h5::File& f, const Simulation& sim) {
    FieldFrame fr;
    sim.fieldFrame(fr);
    const std::vector<double>* data[] = {&fr.solid_fraction, &fr.gas_velocity_y, &fr.gas_velocity_z, &fr.pressure,
                                         &fr.particle_velocity_z, &fr.particle_count, &fr.particle_velocity_y};
    for (std::size_t i = 0; i < std::size(kFieldNames); ++i) f.appendFrame(std::string("/fields/") + kFieldNames[i], *data[i]);
    times.push_back(sim.time());
  }
};

void writeXdmf(const std::string& h5path, const Scene& s, const std::vector<double>& times) {
  const auto& g = s.geometry;
  std::string file = std::filesystem::path(h5path).filename().string();
  std::ofstream x(h5path.substr(0, h5path.size() - 3) + ".xmf");
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"riser\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t t = 0; t < times.size(); ++t) {
    x << "<Grid Name=\"t" << t << "\" GridType=\"Uniform\">\n<Time Value=\"" << times[t] << "\"/>\n"
      << "<Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << g.nz + 1 << " " << g.ny + 1 << "\"/>\n"
      << "<Geometry GeometryType=\"ORIGIN_DXDY\">\n<DataItem Dimensions=\"2\" Format=\"XML\">0 0</DataItem>\n"
      << "<DataItem Dimensions=\"2\" Format=\"XML\">" << g.dz() << " " << g.dy() << "</DataItem>\n</Geometry>\n";
    for (auto* n : kFieldNames) {
      x << "<Attribute Name=\"" << n << "\" Center=\"Cell\">\n"
        << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << g.nz << " " << g.ny << "\">\n"
        << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << t << " 0 0 1 1 1 1 " << g.nz << " " << g.ny << "</DataItem>\n"
        << "<DataItem Dimensions=\"" << times.size() << " " << g.nz << " " << g.ny << "\" Format=\"HDF\">" << file
        << ":/fields/" << n << "</DataItem>\n</DataItem>\n</Attribute>\n";
    }
    x << "</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
}

void writeParticles(h5::File& f, const std::string& group, const ParticleStore& p) {
  auto arrs = p.arrays();
  for (std::size_t a = 0; a < arrs.size(); ++a) f.write(group + "/" + ParticleStore::names[a], *arrs[a]);
}
void readParticles(const h5::File& f, const std::string& group, ParticleStore& p) {
  auto arrs = p.arrays();
  for (std::size_t a = 0; a < arrs.size(); ++a) *arrs[a] = f.readDoubles(group + "/" + ParticleStore::names[a]);
}

std::string jsonArray(const std::vector<std::string>& v) {
  nlohmann::json j = v;
  return j.dump();
}

void writeRootAttributes(h5::File& f, const Scene& s, std::uint64_t seed, const ActiveTerms& active) {
  f.writeAttribute("/", "scene", s.resolved.dump());
  f.writeAttribute("/", "scene_hash", sceneHash(s.resolved));
  f.writeAttribute("/", "seed", static_cast<std::int64_t>(seed));
  f.writeAttribute("/", "version", std::string(programVersion()));
  f.writeAttribute("/", "skipped", jsonArray(active.skipped()));
  f.writeAttribute("/", "status", std::string("running"));
}

// The checkpoint's counters, each under its own name in /state/counters/NAME: adding a counter to
// Counters is one line here, and a checkpoint that lacks one is refused naming it.
struct CounterField {
  const char* name;
  std::int64_t Counters::*i = nullptr;
  double Counters::*d = nullptr;
};
const CounterField kCounterFields[] = {
    {"injected", &Counters::injected},
    {"left_top", &Counters::left_top},
    {"left_bottom", &Counters::left_bottom},
    {"collisions", &Counters::collisions},
    {"wall_collisions", &Counters::wall_collisions},
    {"subcycled_cells", &Counters::subcycled_cells},
    {"nanbu_violations", &Counters::nanbu_violations},
    {"floored_cells", &Counters::floored_cells},
    {"unconverged_steps", &Counters::unconverged_steps},
    {"last_simple_iterations", &Counters::last_simple_iterations},
    {"last_simple_residual", nullptr, &Counters::last_simple_residual},
    {"worst_simple_residual", nullptr, &Counters::worst_simple_residual},
};

// Checkpoint: the whole state (step index is the RNG state: all draws are counter-based),
// series so far and field frames so far.
void writeCheckpoint(const std::string& path, const Simulation& sim, const Series& series, h5::File* part,
                     const FieldWriter& fields) {
  std::string tmp = path + ".tmp";
  {
    h5::File f = h5::File::create(tmp);
    writeRootAttributes(f, sim.scene(), sim.seed(), sim.activeTerms());
    f.writeAttribute("/", "kind", std::string("riser-checkpoint"));
    f.writeAttribute("/", "step", static_cast<std::int64_t>(sim.stepIndex()));
    f.writeAttribute("/", "checkpoint_format", static_cast<std::int64_t>(kCheckpointFormat));
    const Counters& c = sim.counters();
    for (const auto& k : kCounterFields) {
      const std::string name = std::string("/state/counters/") + k.name;
      if (k.i) f.write(name, std::vector<std::int64_t>{c.*k.i});
      else f.write(name, std::vector<double>{c.*k.d});
    }
    writeParticles(f, "/state/particles", sim.particles());
    const auto& g = sim.gasState();
    f.write("/state/gas/uy", g.uy);
    f.write("/state/gas/uz", g.uz);
    f.write("/state/gas/p", g.p);
    f.write("/state/gas/eps", g.eps);
    f.write("/state/gas/factor", sim.gasFactorState());
    series.write(f);
    if (part && part->exists("/fields")) {
      part->flush();
      f.copyFrom(*part, "/fields");
      f.write("/state/field_times", fields.times);
    }
    f.flush();  // throws IoError (e.g. disk full) before a truncated checkpoint could be renamed
  }
  std::filesystem::rename(tmp, path);
}

std::int64_t everySteps(double interval, double dt) {
  if (interval <= 0) return 0;
  return std::max<std::int64_t>(1, std::llround(interval / dt));
}

std::string checkpointPath(const RunOptions& opt) { return opt.checkpoint.empty() ? opt.out + ".ckpt" : opt.checkpoint; }

RunResult drive(Simulation& sim, const RunOptions& opt, Series series, FieldWriter fields, const h5::File* resumeFrom) {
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
  h5::File f = h5::File::create(part);
  writeRootAttributes(f, sc, sim.seed(), sim.activeTerms());
  const std::int64_t steps = sc.stepCount();
  const std::int64_t seriesEvery = std::max<std::int64_t>(1, everySteps(sc.output.series_interval, sc.numerics.dt));
  const std::int64_t fieldEvery = everySteps(sc.output.field_interval, sc.numerics.dt);
  const std::int64_t ckptEvery = everySteps(sc.output.checkpoint_interval, sc.numerics.dt);
  if (fieldEvery > 0) {
    if (resumeFrom && resumeFrom->exists("/fields")) {
      f.copyFrom(*resumeFrom, "/fields");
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
  auto regularOutput = [&]() {
    const std::int64_t k = sim.stepIndex();
    if (k % seriesEvery == 0) series.sample(sim);
    if (fieldEvery > 0 && k % fieldEvery == 0) fields.append(f, sim);
  };
  auto finishFailed = [&](const std::string& msg) {
    res.status = RunResult::Status::Failed;
    res.message = msg;
    try {
      series.write(f);
      if (fieldEvery > 0) f.write("/fields/time", fields.times);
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
        writeCheckpoint(checkpointPath(opt), sim, series, &f, fields);
      if (int sig = gSignal.load()) {
        writeCheckpoint(checkpointPath(opt), sim, series, &f, fields);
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
          double frac = double(sim.stepIndex()) / steps;
          std::fprintf(stderr, "\rt = %.3f / %.3f s  particles %zu  %.0f s left   ", sim.time(), sc.run.t_end,
                       sim.particles().size(), el / std::max(frac, 1e-9) * (1 - frac));
        }
      }
    }
    if (opt.checkpointAtEnd) writeCheckpoint(checkpointPath(opt), sim, series, &f, fields);
    // The end is always sampled, after the checkpoint so that a resumed run's series equals an
    // uninterrupted one.
    if (sim.stepIndex() % seriesEvery != 0) series.sample(sim);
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
  if (fieldEvery > 0) f.write("/fields/time", fields.times);
  if (sc.output.final_particles) writeParticles(f, "/particles/final", sim.particles());
  f.writeAttribute("/", "steps", static_cast<std::int64_t>(sim.stepIndex()));
  f.writeAttribute("/", "wall_time", res.wallSeconds);
  f.writeAttribute("/", "status", std::string("complete"));
  f.flush();  // a write error (disk full) surfaces here as IoError: FILE.h5.part is never renamed
  f.close();
  if (fieldEvery > 0) writeXdmf(opt.out, sc, fields.times);
  std::filesystem::rename(part, opt.out);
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
  Simulation::State st;
  st.step = ck.readIntAttribute("/", "step");
  const std::int64_t format = ck.hasAttribute("/", "checkpoint_format") ? ck.readIntAttribute("/", "checkpoint_format") : 1;
  if (format != kCheckpointFormat)
    throw SceneError(checkpoint + ": checkpoint format " + std::to_string(format) +
                     (format == 1 ? " (positional counters, written by an earlier riser)" : "") + "; this riser (" +
                     programVersion() + ") reads format " + std::to_string(kCheckpointFormat) +
                     ": rerun from the scene, or resume with the riser that wrote it");
  Counters& c = st.counters;
  for (const auto& k : kCounterFields) {
    const std::string name = std::string("/state/counters/") + k.name;
    if (!ck.exists(name)) throw SceneError(checkpoint + ": no counter '" + k.name + "' (" + name + ")");
    if (k.i) {
      auto v = ck.readInts(name);
      if (v.size() != 1) throw SceneError(checkpoint + ": " + name + ": expected one value, got " + std::to_string(v.size()));
      c.*k.i = v[0];
    } else {
      auto v = ck.readDoubles(name);
      if (v.size() != 1) throw SceneError(checkpoint + ": " + name + ": expected one value, got " + std::to_string(v.size()));
      c.*k.d = v[0];
    }
  }
  readParticles(ck, "/state/particles", st.particles);
  st.gas.uy = ck.readDoubles("/state/gas/uy");
  st.gas.uz = ck.readDoubles("/state/gas/uz");
  st.gas.p = ck.readDoubles("/state/gas/p");
  st.gas.eps = ck.readDoubles("/state/gas/eps");
  st.gasFactor = ck.readDoubles("/state/gas/factor");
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
  return drive(sim, opt, series, FieldWriter{}, &ck);
}

}  // namespace riser
