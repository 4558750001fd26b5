#include "ensemble/Runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"

namespace riser::ensemble {

using nlohmann::json;
namespace fs = std::filesystem;

std::string riserExecutable() {
  if (const char* e = std::getenv("RISER_EXECUTABLE"); e && *e) return e;
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw IoError("/proc/self/exe: cannot find the riser executable; set RISER_EXECUTABLE");
  return std::string(buf, static_cast<std::size_t>(n));
}

namespace {

void removeIfExists(const std::string& path) { std::remove(path.c_str()); }

// The last few non-empty lines of the run's log: what `riser run` said when it failed.
std::string logTail(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  std::string out;
  std::size_t from = lines.size() > 3 ? lines.size() - 3 : 0;
  for (std::size_t i = from; i < lines.size(); ++i) out += (out.empty() ? "" : " | ") + lines[i];
  if (out.size() > 600) out = "..." + out.substr(out.size() - 597);
  return out;
}

std::string describeWait(int ws) {
  if (WIFEXITED(ws)) return "exit status " + std::to_string(WEXITSTATUS(ws));
  if (WIFSIGNALED(ws)) return std::string("killed by signal ") + std::to_string(WTERMSIG(ws)) + " (" + strsignal(WTERMSIG(ws)) + ")";
  return "wait status " + std::to_string(ws);
}

// Checks the renamed result: returns "" when it is the complete file of this scene and seed
// (continued or not, within the point's extension), with its end in `t_end`.
std::string verifyResult(const std::string& path, const Point& p, const Extension& ext, std::uint64_t seed,
                         double* t_end) {
  struct stat sb{};
  if (::stat(path.c_str(), &sb) != 0) return "exited 0 but " + path + " does not exist";
  return checkResultFile(path, p, ext, seed, t_end);
}

// The continuation's working files beside runs/<id>.seg.h5 (app/extend.cpp writes them).
constexpr const char* kSegmentFiles[] = {".seg.h5", ".seg.h5.part", ".seg.h5.failed", ".seg.h5.ckpt",
                                         ".seg.h5.ckpt.next", ".seg.h5.ckpt.next.tmp", ".seg.xmf", ".extend.json"};

}  // namespace

Launch launch(const Plan& plan, std::size_t index, const StudyDir& dir, const std::string& exe, const json& extra,
              int threads) {
  const Realization& r = plan.realizations[index];
  const Point& p = plan.points[r.point];
  Launch l;
  l.index = index;

  // A file the record called done that failed its check (garbage, truncated, another study's
  // result): not replaced silently. It is kept as runs/<id>.h5.rejected and the reason printed.
  {
    RealizationState prev = scanOne(plan, r, dir);
    struct stat sb{};
    if (!prev.rejected.empty() && ::stat(dir.h5(r.id).c_str(), &sb) == 0) {
      std::string aside = dir.h5(r.id) + ".rejected";
      if (std::rename(dir.h5(r.id).c_str(), aside.c_str()) != 0)
        throw IoError(dir.h5(r.id) + ": cannot move the rejected file aside to " + aside + ": " + std::strerror(errno));
      std::fprintf(stderr, "riser study: %s; moved to %s, running %s again\n", prev.rejected.c_str(), aside.c_str(),
                   r.id.c_str());
    }
  }
  const Extension ext = plan.extension(p);
  if (ext.enabled()) {
    // A complete result of this point that is not final under this rule (run before continuations,
    // or under another cap, or a child killed after its last rename): the child's starting point,
    // so that nothing already simulated runs again (docs/ENSEMBLE.md, "Continuation").
    struct stat sb{};
    if (::stat(dir.h5(r.id).c_str(), &sb) == 0 && checkResultFile(dir.h5(r.id), p, ext, r.seed).empty()) {
      if (std::rename(dir.h5(r.id).c_str(), dir.segment(r.id).c_str()) != 0)
        throw IoError(dir.h5(r.id) + ": cannot move to " + dir.segment(r.id) + ": " + std::strerror(errno));
    }
  } else {
    for (const char* f : kSegmentFiles) removeIfExists(dir.runs() + "/" + r.id + f);
  }
  // Never count a stale or partial file: the child rewrites all of these.
  for (const char* e : {".h5", ".h5.part", ".h5.failed"}) removeIfExists(dir.runs() + "/" + r.id + e);
  writeJsonAtomic(dir.sceneFile(r.id), p.scene);
  if (ext.enabled()) {
    json rule = ext.toJson();
    rule["developed"] = {{"t_discard", plan.developed.t_discard},
                         {"z_min", plan.developed.z_min},
                         {"z_max", plan.developed.z_max}};
    rule["analysis"] = plan.spec.analysis;
    writeJsonAtomic(dir.extendFile(r.id), rule);
  }

  json old = readJsonOrNull(dir.record(r.id));
  int attempt = (old.is_object() ? old.value("attempt", 0) : 0) + 1;
  std::string seed = std::to_string(r.seed);
  std::vector<std::string> args = {exe, "run", dir.sceneFile(r.id), "--seed", seed, "--out", dir.h5(r.id), "--quiet"};
  if (threads > 1) args.insert(args.end(), {"--threads", std::to_string(threads)});
  if (ext.enabled()) args.insert(args.end(), {"--extend", dir.extendFile(r.id)});

  l.record = {{"id", r.id},
              {"study", plan.spec.name},
              {"point_id", p.point_id},
              {"seed_index", r.seed_index},
              {"seed", r.seed},
              {"values", p.values},
              {"scene_hash", p.scene_hash},
              {"scene", p.scene},
              {"program_version", RISER_VERSION},
              {"host", hostName()},
              {"start", isoNow()},
              {"attempt", attempt},
              {"command", args},
              {"status", "running"}};
  if (ext.enabled()) l.record["extension"] = extensionRecord(ext);
  if (!p.derived.empty()) l.record["derived"] = p.derived;
  l.record.update(extra);
  if (old.is_object() && old.value("status", "") == "failed") l.record["previous_error"] = old.value("error", "");

  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::string logPath = dir.log(r.id);

  std::fflush(nullptr);
  pid_t parent = getpid();
  pid_t pid = fork();
  if (pid < 0) throw IoError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    int fd = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      if (fd > 2) ::close(fd);
    }
    int nul = ::open("/dev/null", O_RDONLY);
    if (nul >= 0) dup2(nul, 0);
    execv(argv[0], argv.data());
    const char msg[] = "riser study: exec of the riser executable failed\n";
    ssize_t ignored = ::write(2, msg, sizeof msg - 1);
    (void)ignored;
    _exit(127);
  }
  l.pid = pid;
  l.t0 = l.last_beat = monotonicSeconds();
  l.record["pid"] = static_cast<long>(pid);
  writeJsonAtomic(dir.record(r.id), l.record);
  return l;
}

void heartbeat(const StudyDir& dir, Launch& l) {
  double now = monotonicSeconds();
  if (now - l.last_beat < kHeartbeatSeconds) return;
  l.last_beat = now;
  std::string path = dir.record(l.record.value("id", ""));
  utimensat(AT_FDCWD, path.c_str(), nullptr, 0);
}

RealizationState finish(const Plan& plan, Launch& l, int ws, const StudyDir& dir) {
  const Realization& r = plan.realizations[l.index];
  const Point& p = plan.points[r.point];
  double wall = monotonicSeconds() - l.t0;
  json rec = l.record;
  rec["wall_time"] = wall;
  rec["exit_status"] = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
  rec.erase("pid");

  std::string error;
  double t_end = -1;
  if (WIFEXITED(ws) && WEXITSTATUS(ws) == 0) {
    error = verifyResult(dir.h5(r.id), p, plan.extension(p), r.seed, &t_end);
  } else {
    std::string tail = logTail(dir.log(r.id));
    error = "riser run: " + describeWait(ws) + (tail.empty() ? "" : ": " + tail);
  }
  RealizationState st;
  st.wall_time = wall;
  st.attempts = rec.value("attempt", 1);
  if (error.empty()) {
    struct stat sb{};
    ::stat(dir.h5(r.id).c_str(), &sb);
    rec["status"] = "done";
    rec["h5_size"] = static_cast<std::int64_t>(sb.st_size);
    rec["t_end"] = t_end;
    st.status = Status::Done;
    st.t_end = t_end;
  } else {
    rec["status"] = "failed";
    rec["error"] = error;
    if (rec["exit_status"] == 0) rec["exit_status"] = 1;  // exited 0 but the result is not valid
    // A result that failed verification must not look done to make (which checks existence).
    removeIfExists(dir.h5(r.id));
    st.status = Status::Failed;
    st.error = error;
  }
  writeJsonAtomic(dir.record(r.id), rec);
  removeIfExists(dir.sceneFile(r.id));
  removeIfExists(dir.extendFile(r.id));
  return st;
}

RealizationState runBlocking(const Plan& plan, std::size_t index, const StudyDir& dir, const std::string& exe,
                             const json& extra, int threads) {
  Launch l = launch(plan, index, dir, exe, extra, threads);
  int ws = 0;
  for (;;) {
    pid_t w = waitpid(l.pid, &ws, WNOHANG);
    if (w == l.pid) break;
    if (w < 0 && errno != EINTR) throw IoError(std::string("waitpid: ") + std::strerror(errno));
    heartbeat(dir, l);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return finish(plan, l, ws, dir);
}

// ---------------------------------------------------------------------------------------------


Progress::Progress(std::string name, std::size_t total, std::size_t done_before, std::size_t failed_before,
                   int parallel, bool quiet, double interval)
    : name_(std::move(name)), total_(total), done_(done_before), failed_(failed_before),
      parallel_(parallel < 1 ? 1 : parallel), quiet_(quiet), tty_(isatty(2) != 0), interval_(interval),
      t0_(monotonicSeconds()), last_(t0_) {}

std::string Progress::counts(std::size_t running) const {
  std::string s = std::to_string(done_) + "/" + std::to_string(total_) + " done, " + std::to_string(failed_) +
                  " failed, " + std::to_string(running) + " running, elapsed " +
                  formatDuration(monotonicSeconds() - t0_) + ", left ";
  std::size_t left = total_ - done_ - failed_;
  if (left == 0) return s + "0:00";
  if (done_now_ == 0) return s + "?";
  // Realizations finish at about `parallel` per mean wall time.
  return s + "~" + formatDuration(wall_sum_ / done_now_ * static_cast<double>(left) / parallel_);
}

namespace {
// Event text goes on one line: a log tail or a message never breaks it.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}
}  // namespace

void Progress::event(const std::string& what, std::size_t running, const std::string& tail) {
  if (quiet_ || tty_) return;
  std::fprintf(stderr, "[%s] %s: %s%s\n", name_.c_str(), oneLine(what).c_str(), counts(running).c_str(),
               oneLine(tail).c_str());
  std::fflush(stderr);
  last_ = monotonicSeconds();
}

void Progress::refresh(std::size_t running, bool force) {
  if (quiet_) return;
  double now = monotonicSeconds();
  if (tty_) {
    if (!force && !dirty_ && now - last_ < 0.5) return;
    std::fprintf(stderr, "\r[%s] %s\033[K", name_.c_str(), counts(running).c_str());
  } else {
    if (!force && now - last_ < interval_) return;
    std::fprintf(stderr, "[%s] status: %s\n", name_.c_str(), counts(running).c_str());
  }
  std::fflush(stderr);
  dirty_ = false;
  last_ = now;
}

void Progress::started(const std::string& id, std::size_t running) {
  dirty_ = true;  // the terminal line is redrawn at the next tick, after every free slot is filled
  event("started " + id, running);
}

void Progress::tick(std::size_t running) { refresh(running, false); }

void Progress::finished(const RealizationState& st, const std::string& id, std::size_t running) {
  dirty_ = true;
  if (st.status == Status::Done) {
    ++done_;
    ++done_now_;
    wall_sum_ += st.wall_time;
    char wall[32];
    std::snprintf(wall, sizeof wall, " (%.2f s)", st.wall_time);
    event("done " + id + wall, running);
  } else {
    ++failed_;
    if (!quiet_ && tty_) {
      std::fprintf(stderr, "\r\033[K[%s] realization %s failed: %s\n", name_.c_str(), id.c_str(), st.error.c_str());
      std::fflush(stderr);
    }
    event("failed " + id, running, "; error: " + st.error);
  }
}

void Progress::close(std::size_t running) {
  if (quiet_ || !tty_) return;
  refresh(running, true);
  std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::vector<std::size_t> todoList(const std::vector<RealizationState>& states, bool retry_failed) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i].status == Status::Missing || (retry_failed && states[i].status == Status::Failed)) todo.push_back(i);
  return todo;
}

int summarize(const Plan& plan, const StudyDir& dir, const std::vector<RealizationState>& states, bool quiet,
              const std::string& next) {
  std::size_t done = 0, failed = 0, running = 0, missing = 0;
  for (auto& s : states) {
    if (s.status == Status::Done) ++done;
    else if (s.status == Status::Failed) ++failed;
    else if (s.status == Status::Running) ++running;
    else ++missing;
  }
  if (!quiet || failed > 0) {
    std::fprintf(stderr, "[%s] %zu/%zu done, %zu failed, %zu running elsewhere, %zu missing (%s)\n",
                 plan.spec.name.c_str(), done, states.size(), failed, running, missing, dir.root.c_str());
    for (std::size_t i = 0; i < states.size(); ++i)
      if (states[i].status == Status::Failed)
        std::fprintf(stderr, "  failed %s (%s, seed #%d): %s\n", plan.realizations[i].id.c_str(),
                     describeValues(plan.points[plan.realizations[i].point].values).c_str(),
                     plan.realizations[i].seed_index, states[i].error.c_str());
    if (failed > 0) std::fprintf(stderr, "  (log: runs/<id>.log; run again with --retry-failed to retry)\n");
  }
  if (!quiet && done > 0 && !next.empty()) std::fprintf(stderr, "%s\n", next.c_str());
  return done == states.size() ? 0 : 1;
}

int runLocal(const Plan& plan, const StudyDir& dir, const PoolOptions& opt, const std::string& exe) {
  prepareDir(plan, dir);
  std::vector<RealizationState> states = scanAll(plan, dir);
  std::vector<std::size_t> todo = todoList(states, opt.retry_failed);
  std::size_t done0 = 0, failed0 = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i].status == Status::Done) ++done0;
    else if (states[i].status == Status::Failed && !opt.retry_failed) ++failed0;
  }
  writeIndex(plan, dir, states);
  int jobs = opt.jobs < 1 ? 1 : opt.jobs;
  Progress progress(plan.spec.name, states.size(), done0, failed0, jobs, opt.quiet);
  if (!opt.quiet && !todo.empty())
    std::fprintf(stderr, "[%s] running %zu of %zu realizations with %d job%s\n", plan.spec.name.c_str(), todo.size(),
                 states.size(), jobs, jobs == 1 ? "" : "s");

  std::vector<Launch> active;
  std::size_t next = 0;
  while (next < todo.size() || !active.empty()) {
    while (next < todo.size() && static_cast<int>(active.size()) < jobs) {
      std::size_t i = todo[next++];
      active.push_back(launch(plan, i, dir, exe, json::object(), opt.threads));
      states[i].status = Status::Running;
      writeIndex(plan, dir, states);
      progress.started(plan.realizations[i].id, active.size());
    }
    int ws = 0;
    pid_t w = waitpid(-1, &ws, WNOHANG);
    if (w > 0) {
      for (std::size_t a = 0; a < active.size(); ++a) {
        if (active[a].pid != w) continue;
        Launch l = active[a];
        active.erase(active.begin() + static_cast<long>(a));
        states[l.index] = finish(plan, l, ws, dir);
        writeIndex(plan, dir, states);
        progress.finished(states[l.index], plan.realizations[l.index].id, active.size());
        break;
      }
      continue;
    }
    if (w < 0 && errno != EINTR && errno != ECHILD) throw IoError(std::string("waitpid: ") + std::strerror(errno));
    for (auto& l : active) heartbeat(dir, l);
    progress.tick(active.size());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  progress.close();
  // Others (make, another runner) may have finished realizations meanwhile: report the files.
  states = scanAll(plan, dir);
  writeIndex(plan, dir, states);
  return summarize(plan, dir, states, opt.quiet, opt.next);
}

}  // namespace riser::ensemble
