#include "ensemble/Study.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"
#include "ensemble/Generate.hpp"
#include "ensemble/Mpi.hpp"
#include "ensemble/Results.hpp"
#include "ensemble/Runner.hpp"
#include "ensemble/Spec.hpp"

namespace riser::ensemble {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using Options = StudyOptions;

std::string absolute(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// Written to PATH.tmp and renamed: a generated Makefile or job script is whole or absent.
void writeTextAtomic(const std::string& path, const std::string& text) {
  std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out) throw IoError(tmp + ": cannot write");
  }
  fs::rename(tmp, path);
}



int cmdPlan(const Options& o) {
  Plan plan = loadPlan(o.spec);
  StudyDir dir(o.results, plan.spec.name);
  if (o.as_json) {
    std::cout << layout::planJson(studyIndex(plan, std::vector<RealizationState>(plan.realizations.size()))).dump(1)
              << "\n";
    return 0;
  }
  std::printf("study %s: %zu point%s x %d seed%s = %zu realizations -> %s\n", plan.spec.name.c_str(), plan.points.size(),
              plan.points.size() == 1 ? "" : "s", plan.spec.seed_count, plan.spec.seed_count == 1 ? "" : "s",
              plan.realizations.size(), dir.root.c_str());
  std::printf("%-16s  %-16s  %5s  %-19s  %s\n", "id", "point_id", "seed#", "seed", "path | values");
  for (auto& r : plan.realizations) {
    auto& p = plan.points[r.point];
    std::string derived = p.derived.empty() ? "" : " (derived: " + describeValues(p.derived) + ")";
    std::printf("%-16s  %-16s  %5d  %-19llu  %s | %s%s\n", r.id.c_str(), p.point_id.c_str(), r.seed_index,
                static_cast<unsigned long long>(r.seed), (dir.root + "/" + r.path()).c_str(),
                describeValues(p.values).c_str(), derived.c_str());
  }
  return 0;
}

// A word for a POSIX shell: as is when it is made of safe characters, else in single quotes.
std::string shellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=.,/:@%") ==
                        std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The closing hint of `study run`: the analysis command (as this program was invoked) and its make
// target, with the spec and results root as given.
std::string nextHint(const Options& o) {
  const char* self = program_invocation_name != nullptr && *program_invocation_name ? program_invocation_name : "riser";
  std::string results = o.results == "results" ? "" : " RESULTS=" + shellWord(o.results);
  return "next: " + shellWord(self) + " analyze " + shellWord(o.spec) + " --results " + shellWord(o.results) +
         "\n  (or: make -f Makefile.studies analyze STUDY=" + shellWord(o.spec) + results + ")";
}

int cmdRun(const Options& o) {
  PoolOptions pool{o.jobs, o.retry_failed, o.quiet, nextHint(o), o.threads};
  if (o.mpi) return runMpi(o.spec, o.results, pool);
  Plan plan = loadPlan(o.spec);
  StudyDir dir(o.results, plan.spec.name);
  return runLocal(plan, dir, pool, riserExecutable());
}

int cmdStatus(const Options& o) {
  Plan plan = loadPlan(o.spec);
  StudyDir dir(o.results, plan.spec.name);
  auto states = scanAll(plan, dir);
  if (o.as_json) {
    std::cout << indexJson(plan, states).dump(1) << "\n";
    return 0;
  }
  std::size_t n[4] = {0, 0, 0, 0};
  double wall = 0;
  std::size_t walls = 0;
  for (auto& s : states) {
    ++n[static_cast<int>(s.status)];
    if (s.status == Status::Done && s.wall_time >= 0) wall += s.wall_time, ++walls;
  }
  std::size_t done = n[static_cast<int>(Status::Done)], running = n[static_cast<int>(Status::Running)],
              failed = n[static_cast<int>(Status::Failed)], missing = n[static_cast<int>(Status::Missing)];
  std::printf("study %s: %zu realizations (%zu points x %d seeds) in %s\n", plan.spec.name.c_str(), states.size(),
              plan.points.size(), plan.spec.seed_count, dir.root.c_str());
  std::size_t rejected = 0;
  for (auto& s : states) rejected += !s.rejected.empty();
  std::printf("  done %zu   running %zu   failed %zu   missing %zu", done, running, failed, missing);
  if (rejected) std::printf(" (%zu with a rejected file, listed below)", rejected);
  std::printf("\n");
  std::vector<std::size_t> pointDone(plan.points.size(), 0), pointTotal(plan.points.size(), 0);
  for (std::size_t i = 0; i < states.size(); ++i) {
    ++pointTotal[plan.realizations[i].point];
    pointDone[plan.realizations[i].point] += states[i].status == Status::Done;
  }
  for (std::size_t p = 0; p < plan.points.size(); ++p)
    std::printf("  %-16s %3zu/%-3zu %s\n", plan.points[p].point_id.c_str(), pointDone[p], pointTotal[p],
                describeValues(plan.points[p].values).c_str());
  for (std::size_t i = 0; i < states.size(); ++i) {
    auto& r = plan.realizations[i];
    if (states[i].status == Status::Failed)
      std::printf("  failed  %s (%s, seed #%d): %s\n", r.id.c_str(), describeValues(plan.points[r.point].values).c_str(),
                  r.seed_index, states[i].error.c_str());
    else if (states[i].status == Status::Running)
      std::printf("  running %s (%s, seed #%d)\n", r.id.c_str(), describeValues(plan.points[r.point].values).c_str(),
                  r.seed_index);
    if (!states[i].rejected.empty())
      std::printf("  rejected %s (%s, seed #%d): %s; not counted as done (a rerun keeps it as .h5.rejected)\n",
                  r.id.c_str(), describeValues(plan.points[r.point].values).c_str(), r.seed_index,
                  states[i].rejected.c_str());
  }
  std::size_t left = missing + running;
  if (left == 0) {
    std::printf("  time left: 0:00%s\n", failed ? " (failed ones are retried only with --retry-failed)" : "");
  } else if (walls == 0) {
    std::printf("  time left: unknown (no realization done yet)\n");
  } else {
    double mean = wall / static_cast<double>(walls);
    int jobs = o.jobs < 1 ? 1 : o.jobs;
    std::printf("  time left: ~%s with %d job%s (mean %.2f s per realization over %zu done)\n",
                formatDuration(mean * static_cast<double>(left) / jobs).c_str(), jobs, jobs == 1 ? "" : "s", mean, walls);
  }
  return 0;
}

GenerateContext context(const Options& o) { return {absolute(o.spec), absolute(o.results), riserExecutable()}; }

int cmdMakefile(const Options& o) {
  Plan plan = loadPlan(o.spec);
  GenerateContext ctx = context(o);
  StudyDir dir(ctx.results, plan.spec.name);
  prepareDir(plan, dir);
  auto states = scanAll(plan, dir);
  std::string path = dir.root + "/Makefile.generated";
  writeTextAtomic(path, makefileText(plan, dir, ctx, states));
  writeIndex(plan, dir, states);
  std::printf("%s\n", path.c_str());
  return 0;
}

int cmdSlurm(const Options& o) {
  Plan plan = loadPlan(o.spec);
  GenerateContext ctx = context(o);
  StudyDir dir(ctx.results, plan.spec.name);
  prepareDir(plan, dir);
  auto states = scanAll(plan, dir);
  std::string path = dir.root + "/slurm.sh";
  writeTextAtomic(path, slurmText(plan, dir, ctx, states, o.max_parallel, o.threads));
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  std::printf("%s\n", path.c_str());
  return 0;
}

int cmdExec(const Options& o) {
  Plan plan = loadPlan(o.spec);
  StudyDir dir(o.results, plan.spec.name);
  const Realization* r = plan.find(o.id);
  if (!r)
    throw SceneError("--id " + o.id + ": no such realization in study '" + plan.spec.name + "' (`riser study plan " +
                     o.spec + "` lists them)");
  auto index = static_cast<std::size_t>(r - plan.realizations.data());
  prepareDir(plan, dir);
  RealizationState st = scanOne(plan, *r, dir);
  if (st.status == Status::Done) {
    if (!o.quiet) std::fprintf(stderr, "riser study exec: %s is already done\n", r->id.c_str());
    return 0;
  }
  if (st.status == Status::Running) {
    std::fprintf(stderr, "riser study exec: %s is running in another process; not started twice\n", r->id.c_str());
    return 1;
  }
  if (st.status == Status::Failed && !o.retry_failed) {
    std::fprintf(stderr, "riser study exec: %s failed earlier: %s\n  (retry with --retry-failed; make: RETRY=1)\n",
                 r->id.c_str(), st.error.c_str());
    return 1;
  }
  st = runBlocking(plan, index, dir, riserExecutable(), json::object(), o.threads);
  rescanAndWriteIndex(plan, dir);
  if (st.status != Status::Done) {
    std::fprintf(stderr, "riser study exec: %s (%s, seed #%d) failed: %s\n", r->id.c_str(),
                 describeValues(plan.points[r->point].values).c_str(), r->seed_index, st.error.c_str());
    return 1;
  }
  return 0;
}

#include "StudySchema.inc"

int cmdSchema(const Options& o) {
  if (o.what == "study") {
    std::cout << kStudySchema;
    return 0;
  }
  if (o.what != "scene") throw SceneError("schema: expected 'scene' or 'study', got '" + o.what + "'");
  std::cout << sceneSchema().dump(2) << "\n";
  return 0;
}

}  // namespace

namespace {

// An adaptive design decides its realizations batch by batch: make and Slurm run its driver.
std::string adaptiveMakefile(const StudySpec& spec, const GenerateContext& ctx) {
  return "# Generated by `riser study makefile` for the adaptive study " + spec.name +
         " (docs/ADAPTIVE.md).\n# Its realizations are decided batch by batch from the results so far, so one target\n"
         "# runs the design's driver with JOBS parallel realizations; it resumes where a stopped run left off.\n"
         "JOBS ?= 2\nTHREADS ?= 1\nRISER ?= " + shellWord(ctx.exe) + "\nSTUDY_FLAGS ?=\n.PHONY: all\nall:\n\t$(RISER) study run " +
         shellWord(ctx.spec_path) + " --results " + shellWord(ctx.results) +
         " --jobs $(JOBS) --threads $(THREADS) $(STUDY_FLAGS)\n";
}

//! The design's one job asks for the CPUs it uses: `jobs` realizations at once (default: the
//! design's batch) times `threads` inside each (a fixed count pended forever where the partition has
//! fewer CPUs).
std::string adaptiveSlurm(const StudySpec& spec, const GenerateContext& ctx, int jobs, int threads) {
  jobs = std::max(1, jobs > 0 ? jobs : spec.design.batch);
  threads = std::max(1, threads);
  return "#!/bin/bash\n# Generated by `riser study slurm` for the adaptive study " + spec.name +
         " (docs/ADAPTIVE.md): one job runs\n# the design's driver, " + std::to_string(jobs) +
         " realizations at once with " + std::to_string(threads) +
         " thread(s) each; resubmit to continue after a time limit.\n#SBATCH --job-name=riser-" + spec.name +
         "\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" + std::to_string(jobs * threads) + "\nexec " +
         shellWord(ctx.exe) + " study run " + shellWord(ctx.spec_path) + " --results " + shellWord(ctx.results) +
         " --jobs " + std::to_string(jobs) + " --threads " + std::to_string(threads) + "\n";
}

int adaptiveCommand(const StudySpec& spec, const Options& o, const AdaptiveCommands& a, const std::string& cmd) {
  auto need = [&](bool have) {
    if (!have) throw SceneError(o.spec + ": /design/adaptive: this program has no adaptive driver for `" + cmd + "`");
  };
  if (cmd == "plan") return need(bool(a.plan)), a.plan(spec, o.results, o.as_json);
  if (cmd == "status") return need(bool(a.status)), a.status(spec, o.results, o.as_json);
  if (cmd == "run") {
    need(bool(a.run));
    return a.run(spec, o.results, PoolOptions{o.jobs, o.retry_failed, o.quiet, nextHint(o), o.threads}, o.mpi);
  }
  GenerateContext ctx = context(o);
  StudyDir dir(ctx.results, spec.name);
  fs::create_directories(dir.root);
  if (cmd == "makefile") {
    std::string path = dir.root + "/Makefile.generated";
    writeTextAtomic(path, adaptiveMakefile(spec, ctx));
    std::printf("%s\n", path.c_str());
    return 0;
  }
  if (cmd == "slurm") {
    std::string path = dir.root + "/slurm.sh";
    writeTextAtomic(path, adaptiveSlurm(spec, ctx, o.slurm_jobs, o.threads));
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    std::printf("%s\n", path.c_str());
    return 0;
  }
  throw SceneError(o.spec + ": /design/adaptive: `study " + cmd +
                   "` takes a grid study; an adaptive design runs its realizations itself (`riser study run`)");
}

}  // namespace

int studyCommand(const std::string& cmd, const StudyOptions& o, const AdaptiveCommands& adaptive,
                 const AnalysisCheck& checkAnalysis) {
  try {
    // Jobs times threads beyond the cores only slows every realization down (results are the same).
    const unsigned cores = std::thread::hardware_concurrency();
    if (cmd == "run" && !o.mpi && cores > 0 && static_cast<long>(o.jobs) * o.threads > static_cast<long>(cores))
      std::fprintf(stderr, "riser study: warning: --jobs %d x --threads %d = %ld exceeds the %u cores of this machine\n",
                   o.jobs, o.threads, static_cast<long>(o.jobs) * o.threads, cores);
    if (cmd == "schema") return cmdSchema(o);
    StudySpec spec = loadSpec(o.spec);
    if (checkAnalysis) checkAnalysis(spec);
    if (!(o.quiet && cmd == "exec"))
      for (const auto& w : spec.warnings) std::fprintf(stderr, "riser study: warning: %s\n", w.c_str());
    if (spec.design.enabled) return adaptiveCommand(spec, o, adaptive, cmd);
    if (cmd == "plan") return cmdPlan(o);
    if (cmd == "run") return cmdRun(o);
    if (cmd == "status") return cmdStatus(o);
    if (cmd == "makefile") return cmdMakefile(o);
    if (cmd == "exec") return cmdExec(o);
    if (cmd == "slurm") return cmdSlurm(o);
    throw SceneError("study: unknown command '" + cmd + "'");
  } catch (const std::exception& e) {
    return reportCommandError("riser study", e);
  }
}

}  // namespace riser::ensemble
