//! The command line of `riser study` (docs/ENSEMBLE.md): options parsed here, the commands in
//! ensemble/Study.cpp.
#include "app/cli.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "analysis/Filter.hpp"
#include "analysis/Settings.hpp"
#include "core/util/Errors.hpp"
#include "ensemble/Spec.hpp"

namespace riser::app {

namespace {

// The order parameter's filter box against every point's grid (analysis/Filter.hpp), before the
// runs: a given box that a grid does not refine is refused naming /analysis/filter. For the default
// box such a grid's own cell is the box, which the report states (no warning here: the small test
// grids would print it on every command). Adaptive designs choose their points as they run; their
// base scene at the lowest velocity is checked.
void checkFilter(const ensemble::StudySpec& spec, const analysis::FilterBox& filter) {
  if (!filter.given) return;
  const ensemble::Plan plan =
      spec.design.enabled ? ensemble::expandAt(spec, {ensemble::DesignPoint{spec.design.u_lo, 1}}) : ensemble::expand(spec);
  for (const auto& p : plan.points) {
    const nlohmann::json& g = p.scene.at("geometry");
    const analysis::FilterFit fit = analysis::fitFilter(filter, g.at("cells").at(0).get<int>(), g.at("cells").at(1).get<int>(),
                                                        g.at("width").get<double>(), g.at("height").get<double>());
    if (!fit.fits) throw SceneError(spec.origin, "/analysis/filter", fit.problem);
  }
}

}  // namespace

int studyMain(int argc, char** argv, const ensemble::AdaptiveCommands& adaptive) {
  CLI::App app{"Study specs -> realizations -> execution (local pool, make, MPI). See docs/ENSEMBLE.md.", "riser study"};
  app.require_subcommand(1);
  ensemble::StudyOptions o;
  auto addSpec = [&](CLI::App* c) {
    c->add_option("spec", o.spec, "study spec (JSON)")->required();
    c->add_option("--results", o.results, "results root; the study lives in RESULTS/<name>/")->capture_default_str();
  };
  auto* plan = app.add_subcommand("plan", "list the realizations: ids, seeds, paths (runs nothing)");
  addSpec(plan);
  plan->add_flag("--json", o.as_json, "print the plan as JSON");
  auto* run = app.add_subcommand("run", "run every missing realization (local pool, or MPI with --mpi)");
  addSpec(run);
  run->add_option("--jobs,-j", o.jobs, "parallel realizations (local pool)")->check(CLI::PositiveNumber);
  run->add_flag("--mpi", o.mpi, "use MPI: rank 0 hands out realizations to the other ranks");
  run->add_flag("--retry-failed", o.retry_failed, "also rerun realizations that failed before");
  run->add_flag("--quiet,-q", o.quiet, "no progress line");
  run->add_option("--threads", o.threads, "threads inside each realization (results do not depend on it)")
      ->check(CLI::Range(1, 1024));
  auto* status = app.add_subcommand("status", "done / running / failed / missing and the time left");
  addSpec(status);
  status->add_flag("--json", o.as_json, "print the index as JSON");
  status->add_option("--jobs,-j", o.jobs, "jobs assumed for the time estimate")->check(CLI::PositiveNumber);
  auto* makefile = app.add_subcommand("makefile", "write RESULTS/<name>/Makefile.generated and print its path");
  addSpec(makefile);
  auto* exec = app.add_subcommand("exec", "run one realization (what make targets and Slurm tasks call)");
  addSpec(exec);
  exec->add_option("--id", o.id, "realization id (from `plan`)")->required();
  exec->add_flag("--retry-failed", o.retry_failed, "run it even if it failed before");
  exec->add_flag("--quiet,-q", o.quiet, "say nothing when it is already done");
  exec->add_option("--threads", o.threads, "threads inside the realization")->check(CLI::Range(1, 1024));
  auto* slurm = app.add_subcommand("slurm", "write RESULTS/<name>/slurm.sh, a job array over what is not done");
  addSpec(slurm);
  slurm->add_option("--max-parallel", o.max_parallel, "array throttle (%N); 0 = none");
  slurm->add_option("--threads", o.threads, "CPUs per array task, threads inside each realization")
      ->check(CLI::Range(1, 1024));
  slurm->add_option("--jobs,-j", o.slurm_jobs,
                    "adaptive designs: realizations the design's job runs at once (default: the design's batch)")
      ->check(CLI::PositiveNumber);
  auto* schema = app.add_subcommand("schema", "print a JSON Schema ('scene' or 'study')");
  schema->add_option("what", o.what, "scene or study")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  for (auto* c : {plan, run, status, makefile, exec, slurm, schema})
    if (*c)
      return ensemble::studyCommand(c->get_name(), o, adaptive, [](const ensemble::StudySpec& spec) {
        // The analysis's own parser, as `riser analyze` and every continuation apply it: a typo
        // in the block is found here, before the runs, not after them.
        const analysis::AnalysisSettings settings =
            analysis::parseSettings(spec.analysis, nlohmann::json(nullptr), spec.origin);
        checkFilter(spec, settings.filter);
      });
  return 2;
}

}  // namespace riser::app
