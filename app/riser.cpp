//! riser: the command line. Sub-commands dispatch to the layers; exit status 0 ok, 1 run failed,
//! 2 bad input.
#include <CLI/CLI.hpp>
#include <gsl/gsl_errno.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "adaptive/Driver.hpp"
#include "app/bench.hpp"
#include "app/cli.hpp"
#include "app/extend.hpp"
#include "core/run/Runner.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"
#include "core/util/Isa.hpp"
#include "core/util/Version.hpp"
#include "ensemble/Study.hpp"

namespace {

int usage() {
  std::puts(
      "riser: DSMC gas-solid riser simulator and study framework\n\n"
      "usage: riser <command> [options]   (riser <command> --help for details)\n\n"
      "commands:\n"
      "  run SCENE --seed N --out FILE.h5 [--set key.path=value]... [--threads T]   run one realization\n"
      "  run --resume CKPT --out FILE.h5 [--set run.t_end=...]          continue from a checkpoint\n"
      "  validate SCENE [--set ...]     check a scene and print it resolved\n"
      "  scene [NAME]                   list the built-in scenes, or print one\n"
      "  study plan|run|status|makefile|exec|slurm SPEC.json ...   ensembles of realizations\n"
      "  study schema scene             print the scene JSON Schema\n"
      "  analyze SPEC.json [--results DIR]                   statistics and reports\n"
      "  threshold SPEC.json TABLE.csv [--out DIR]           the critical velocity from a realizations.csv\n"
      "  bench reference [--steps N]    throughput benchmark (docs/PERFORMANCE.md)\n"
      "  version                        print the program version\n\n"
      "exit status: 0 ok, 1 run failed, 2 bad input");
  return 0;
}

using riser::app::cliExit;

int cmdRun(int argc, char** argv) {
  CLI::App app{"Run one realization of a scene and write its HDF5 output", "riser run"};
  std::string scene, out, checkpoint, resume, extend;
  std::uint64_t seed = 1;
  std::vector<std::string> sets;
  bool quiet = false;
  int threads = 1;
  app.add_option("scene", scene, "scene JSON file or built-in name (paper, box, particle)");
  auto* seedOpt = app.add_option("--seed", seed,
                                 "random seed, required with SCENE (a realization is a pure function of scene and seed)");
  app.add_option("--out", out, "output file, must end in .h5 (written as .part, renamed when complete)")->required();
  app.add_option("--set", sets, "override a scene key: key.path=value (repeatable)");
  app.add_option("--checkpoint", checkpoint, "checkpoint file (default OUT.h5.ckpt); given: also written at the end");
  app.add_option("--resume", resume, "continue from this checkpoint instead of starting from SCENE");
  app.add_option("--extend", extend,
                 "continuation rule (runs/<id>.extend.json, written by `riser study`): continue while not developed");
  app.add_flag("--quiet", quiet, "no progress line, no summary");
  app.add_option("--threads", threads, "threads of the step (default 1); results are bitwise the same for any count")
      ->check(CLI::Range(1, 1024));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  riser::RunOptions opt;
  opt.threads = threads;
  opt.out = out;
  opt.checkpoint = checkpoint;
  opt.checkpointAtEnd = !checkpoint.empty();
  opt.progress = !quiet;
  riser::RunResult res;
  if (!resume.empty()) {
    if (!scene.empty()) throw riser::SceneError("riser run: give either SCENE or --resume, not both");
    if (!extend.empty()) throw riser::SceneError("riser run: --extend starts from SCENE, not from --resume");
    res = riser::resumeRun(resume, sets, opt);
  } else {
    if (scene.empty()) throw riser::SceneError("riser run: a SCENE (file or built-in name) is required");
    // No silent default: a run without its seed could not be told from another.
    if (seedOpt->count() == 0)
      throw riser::SceneError("riser run: --seed N is required (a realization is a pure function of scene and seed)");
    riser::Scene s = riser::loadScene(scene, sets);
    auto skipped = riser::decideActiveTerms(s).skipped();
    if (!quiet && !skipped.empty()) {
      std::fprintf(stderr, "skipping:");
      for (auto& k : skipped) std::fprintf(stderr, " [%s]", k.c_str());
      std::fprintf(stderr, "\n");
    }
    if (!extend.empty()) {
      if (!checkpoint.empty()) throw riser::SceneError("riser run: --extend keeps its own checkpoints; drop --checkpoint");
      return riser::app::runExtended(s, seed, extend, opt);
    }
    res = riser::runScene(s, seed, opt);
  }
  switch (res.status) {
    case riser::RunResult::Status::Complete:
      if (!quiet)
        std::fprintf(stderr, "done: %lld steps, %lld particle-steps, %.2f s wall, %.3g particle-steps/s -> %s\n",
                     static_cast<long long>(res.steps), static_cast<long long>(res.particleSteps), res.wallSeconds,
                     res.wallSeconds > 0 ? res.particleSteps / res.wallSeconds : 0.0, out.c_str());
      return 0;
    case riser::RunResult::Status::Interrupted:
      std::fprintf(stderr, "riser run: %s\n", res.message.c_str());
      return 128 + res.signal;
    case riser::RunResult::Status::Failed:
      std::fprintf(stderr, "riser run: failed: %s (partial output: %s.failed)\n", res.message.c_str(), out.c_str());
      return 1;
  }
  return 1;
}

int cmdValidate(int argc, char** argv) {
  CLI::App app{"Validate a scene and print it with defaults filled in", "riser validate"};
  std::string scene;
  std::vector<std::string> sets;
  app.add_option("scene", scene, "scene JSON file or built-in name")->required();
  app.add_option("--set", sets, "override a scene key: key.path=value (repeatable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  riser::Scene s = riser::loadScene(scene, sets);
  std::cout << s.resolved.dump(2) << "\n";
  // alpha: how many real particles one simulated particle stands for, from the scene's own rule.
  const char* rule = s.kind == riser::SceneKind::Riser ? "a riser: Eq. 16, Q_p = alpha m N_IN / (W dt)"
                     : s.kind == riser::SceneKind::Box ? "a box: phi = alpha N V_p / (W L)"
                                                       : "a single particle";
  std::fprintf(stderr,
               "%s: valid (%s); alpha = %.6g real particles per simulated particle, %lld steps of %g s.\n"
               "The resolved document above lists every section; a scene reads only those of its kind.\n",
               scene.c_str(), rule, s.alpha(), s.stepCount(), s.numerics.dt);
  return 0;
}

int cmdScene(int argc, char** argv) {
  CLI::App app{"List the built-in scenes, or print one resolved (all keys)", "riser scene"};
  std::string name;
  app.add_option("name", name, "built-in scene name");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cliExit(app, e);
  }
  if (name.empty()) {
    for (auto& n : riser::builtinSceneNames()) std::cout << n << "\n";
    return 0;
  }
  std::cout << riser::resolveScene(riser::builtinScene(name), name).dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // GSL reports through return codes, which the analysis checks; its default handler would abort.
  gsl_set_error_handler_off();
  if (argc < 2) return usage(), 2;
  std::string cmd = argv[1];
  try {
    riser::activeIsa();  // a bad RISER_ISA is refused before anything runs
    if (cmd == "run") return cmdRun(argc - 1, argv + 1);
    if (cmd == "validate") return cmdValidate(argc - 1, argv + 1);
    if (cmd == "scene") return cmdScene(argc - 1, argv + 1);
    if (cmd == "study") {
      // Adaptive specs are driven by the design layer, which sits above ensemble and analysis.
      riser::ensemble::AdaptiveCommands adaptive{riser::adaptive::runDesign, riser::adaptive::designStatus,
                                                 riser::adaptive::designPlan};
      return riser::app::studyMain(argc - 1, argv + 1, adaptive);
    }
    if (cmd == "analyze") return riser::app::analyzeMain(argc - 1, argv + 1);
    if (cmd == "threshold") return riser::app::thresholdMain(argc - 1, argv + 1);
    if (cmd == "bench") return riser::app::benchMain(argc - 1, argv + 1);
    if (cmd == "version" || cmd == "--version") {
      // The kernels' instruction-set path (every path gives the same bits: docs/DETERMINISM.md).
      std::printf("%s (kernels: %s)\n", riser::programVersion(), riser::isaName(riser::activeIsa()));
      return 0;
    }
    if (cmd == "help" || cmd == "--help" || cmd == "-h") return usage();
    std::fprintf(stderr, "riser: unknown command '%s'\n", cmd.c_str());
    usage();
    return 2;
  } catch (const std::exception& e) {
    std::string command = "riser ";
    command += cmd;
    return riser::reportCommandError(command, e);
  }
}
