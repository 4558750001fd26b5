#include "app/extend.hpp"

#include <cstdio>
#include <filesystem>
#include <optional>

#include "analysis/DevelopedVerdict.hpp"
#include "analysis/Metrics.hpp"
#include "analysis/Settings.hpp"
#include "core/io/DatasetNames.hpp"
#include "core/io/H5.hpp"
#include "core/io/Output.hpp"
#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"
#include "core/util/TextFile.hpp"
#include "ensemble/Results.hpp"
#include "ensemble/Spec.hpp"

namespace riser::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::int64_t stepsAttribute(const std::string& path, const char* name) {
  try {
    h5::quietErrors();
    auto f = h5::File::openRead(path);
    return f.hasAttribute("/", name) ? f.readIntAttribute("/", name) : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

void renameOrThrow(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw IoError(from + ": cannot rename to " + to + ": " + ec.message());
}

// Exit status of a segment that did not complete (riser run's), after saying why.
int segmentExit(const RunResult& r, const std::string& what) {
  if (r.status == RunResult::Status::Interrupted) {
    std::fprintf(stderr, "riser run: %s: %s\n", what.c_str(), r.message.c_str());
    return 128 + r.signal;
  }
  std::fprintf(stderr, "riser run: failed: %s: %s\n", what.c_str(), r.message.c_str());
  return 1;
}

}  // namespace

int runExtended(const Scene& scene, std::uint64_t seed, const std::string& rulePath, RunOptions opt) {
  const json rule = parseUserJson<json>(readTextFile(rulePath, "the continuation rule"), rulePath);
  const ensemble::Extension ext = ensemble::Extension::fromJson(rule, rulePath);
  if (ext.t_end != scene.run.t_end)
    throw SceneError(rulePath + ": /t_end: expected the scene's run.t_end (" + json(scene.run.t_end).dump() +
                     " s), got " + json(ext.t_end).dump());
  const analysis::AnalysisSettings base =
      analysis::parseSettings(rule.value("analysis", json::object()), rule.value("developed", json()), rulePath);

  const std::string out = opt.out;
  if (out.size() < 4 || out.substr(out.size() - 3) != ".h5")
    throw SceneError("--out " + out + ": expected a file name ending in .h5");
  const std::string seg = out.substr(0, out.size() - 3) + ".seg.h5", ckpt = seg + ".ckpt", next = seg + ".ckpt.next";
  ensemble::Point point;
  point.scene = scene.resolved;
  point.scene_hash = sceneHash(scene.resolved);
  std::error_code ec;

  // Where a previous call (or the study runner, handing over a result) left off: the segment's
  // end when it is a complete result of this realization, and whether its end checkpoint is there.
  std::optional<double> t;
  if (fs::exists(seg)) {
    double end = 0;
    if (ensemble::checkResultFile(seg, point, ext, seed, &end).empty()) t = end;
    else fs::remove(seg, ec);
  }
  const std::int64_t segSteps = t ? stepsAttribute(seg, "steps") : -1;
  // A checkpoint written at a segment's end before the segment's result was renamed: promoted
  // when that rename happened, else the segment runs again.
  if (fs::exists(next)) {
    if (t && stepsAttribute(next, "step") == segSteps) renameOrThrow(next, ckpt);
    else fs::remove(next, ec);
  }
  bool haveCkpt = t && fs::exists(ckpt) && stepsAttribute(ckpt, "step") == segSteps;
  if (!haveCkpt) fs::remove(ckpt, ec);

  RunOptions segOpt = opt;
  segOpt.out = seg;
  segOpt.checkpoint = next;
  segOpt.checkpointAtEnd = true;
  // Runs from step 0 to `to` (bitwise the realization continued to `to`), its end checkpoint kept.
  auto runFromStart = [&](double to) -> int {
    const Scene s = to == scene.run.t_end ? scene : parseScene(sceneRunTo(scene.resolved, to));
    RunResult r = runScene(s, seed, segOpt);
    if (r.status != RunResult::Status::Complete) return segmentExit(r, "run to t = " + json(to).dump() + " s");
    renameOrThrow(next, ckpt);
    t = to;
    haveCkpt = true;
    return 0;
  };
  // What the log says about the start, so that a resumed study shows what it did not run again.
  if (t)
    std::printf("continuing from %s, which ends at t = %s s, %s\n", seg.c_str(), json(*t).dump().c_str(),
                haveCkpt ? "from its end checkpoint" : "without its end checkpoint (a continuation would start at step 0)");
  else
    std::printf("starting at step 0\n");
  if (!t)
    if (int rc = runFromStart(ext.t_end)) return rc;

  for (;;) {
    analysis::AnalysisSettings settings = base;
    settings.developed.t_discard = ext.windowStart(*t);
    const analysis::DevelopedVerdict verdict =
        analysis::developedVerdict(analysis::computeMetrics(seg, settings), settings.check);
    std::printf("t_end %s s, window from %s s: %s\n", json(*t).dump().c_str(),
                json(settings.developed.t_discard).dump().c_str(),
                verdict.passed() ? "developed" : ("not developed: " + verdict.text()).c_str());
    std::fflush(stdout);
    if (verdict.passed() || *t >= ext.cap) break;
    const double to = ext.next(*t);
    std::printf("continuing to t = %s s\n", json(to).dump().c_str());
    if (!haveCkpt) {
      // A result without its end checkpoint (run before continuations): from step 0 straight to
      // the next end, which costs what the continuation would have.
      if (int rc = runFromStart(to)) return rc;
      continue;
    }
    RunResult r = resumeRun(ckpt, {runToOverride(to)}, segOpt);
    if (r.status != RunResult::Status::Complete)
      return segmentExit(r, "continuation from t = " + json(*t).dump() + " to " + json(to).dump() + " s");
    renameOrThrow(next, ckpt);
    t = to;
  }
  renameOrThrow(seg, out);
  fs::remove(ckpt, ec);
  // The fields' XDMF names its HDF5 file: written again for the final name.
  const std::string segXmf = seg.substr(0, seg.size() - 3) + ".xmf";
  if (fs::exists(segXmf)) {
    h5::File f = h5::File::openRead(out);
    const Scene last = *t == scene.run.t_end ? scene : parseScene(sceneRunTo(scene.resolved, *t));
    writeXdmf(out, last, f.readDoubles(io::names::kFieldTime));
    fs::remove(segXmf, ec);
  }
  return 0;
}

}  // namespace riser::app
