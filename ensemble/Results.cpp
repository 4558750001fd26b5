#include "ensemble/Results.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/io/H5.hpp"
#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"

namespace riser::ensemble {

using nlohmann::json;
namespace fs = std::filesystem;

StudyDir::StudyDir(const std::string& results, const std::string& name)
    : root((results.empty() ? std::string("results") : results) + "/" + name) {
  // Collapse repeated slashes (a results root given with a trailing '/').
  std::string out;
  for (char c : root)
    if (!(c == '/' && !out.empty() && out.back() == '/')) out.push_back(c);
  root = out;
}

std::string hostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string isoNow() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double monotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void writeJsonAtomic(const std::string& path, const json& j) {
  std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(tmp + ": cannot write");
    out << j.dump(1) << "\n";
    out.flush();
    if (!out) throw IoError(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot rename from " + tmp + ": " + std::strerror(errno));
  }
}

json readJsonOrNull(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::exception&) {
    return nullptr;
  }
}

// Alive and still the run of this realization: a zombie (a reaper-less PID 1 in containers
// leaves killed children unreaped) is dead, and a reused pid runs some other command.
static bool processAlive(long pid, const std::string& id) {
  if (pid <= 0) return false;
  if (!(kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) return false;
  std::string proc = "/proc/" + std::to_string(pid);
  std::ifstream stat(proc + "/stat");
  std::string line;
  if (std::getline(stat, line)) {
    auto close = line.rfind(')');
    if (close != std::string::npos && close + 2 < line.size() && (line[close + 2] == 'Z' || line[close + 2] == 'X'))
      return false;
  }
  std::ifstream cmd(proc + "/cmdline", std::ios::binary);
  if (!cmd) return true;  // no /proc: trust kill()
  std::stringstream ss;
  ss << cmd.rdbuf();
  return ss.str().find(id) != std::string::npos;
}

std::string checkResultFile(const std::string& path, const std::string& scene_hash, std::uint64_t seed) {
  try {
    h5::quietErrors();
    auto f = h5::File::openRead(path);  // refuses what is not HDF5 (garbage, truncated), naming the file
    if (f.hasAttribute("/", "kind"))
      return path + ": a " + f.readStringAttribute("/", "kind") + " file, not a result of `riser run`";
    if (!f.hasAttribute("/", "status")) return path + ": no root attribute 'status' (not a result of `riser run`)";
    std::string status = f.readStringAttribute("/", "status");
    if (status != "complete") return path + ": root attribute status = '" + status + "', expected 'complete'";
    if (!f.hasAttribute("/", "scene_hash")) return path + ": no root attribute 'scene_hash'";
    std::string h = f.readStringAttribute("/", "scene_hash");
    if (h != scene_hash)
      return path + ": scene_hash " + h + " differs from the planned " + scene_hash + " (a foreign or stale file)";
    if (!f.hasAttribute("/", "seed")) return path + ": no root attribute 'seed'";
    auto s = f.readIntAttribute("/", "seed");
    if (static_cast<std::uint64_t>(s) != seed)
      return path + ": seed " + std::to_string(s) + " differs from the planned " + std::to_string(seed);
  } catch (const std::exception& e) {
    std::string what = e.what();
    return what.rfind(path, 0) == 0 ? what : path + ": " + what;
  }
  return "";
}

json extensionRecord(const Extension& ext) { return ext.enabled() ? ext.toJson() : json(); }

std::string checkResultFile(const std::string& path, const Point& point, const Extension& ext, std::uint64_t seed,
                            double* t_end) {
  double t = ext.t_end;
  std::string hash = point.scene_hash;
  try {
    h5::quietErrors();
    auto f = h5::File::openRead(path);
    if (f.hasAttribute("/", "scene") && !f.hasAttribute("/", "kind")) {
      json sc = parseJsonText(f.readStringAttribute("/", "scene"), path + "@scene");
      t = sc.at("run").at("t_end").get<double>();
    }
  } catch (const std::exception&) {
    return checkResultFile(path, hash, seed);  // names what is wrong with the file
  }
  if (t != ext.t_end) {
    if (!ext.enabled() || t < ext.t_end || t > ext.cap)
      return path + ": ends at run.t_end = " + json(t).dump() + " s, expected " + json(ext.t_end).dump() +
             (ext.enabled() ? " to " + json(ext.cap).dump() : "") + " s (a foreign or stale file)";
    hash = sceneHash(sceneRunTo(point.scene, t));
  }
  std::string problem = checkResultFile(path, hash, seed);
  if (problem.empty() && t_end) *t_end = t;
  return problem;
}

RealizationState scanOne(const Plan& plan, const Realization& r, const StudyDir& dir) {
  RealizationState st;
  json rec = readJsonOrNull(dir.record(r.id));
  if (!rec.is_object()) return st;
  try {
    st.attempts = rec.value("attempt", 0);
    const auto& pt = plan.points[r.point];
    // A record of another scene or seed (cannot happen with hashed ids, but never trust a stale file).
    if (rec.value("scene_hash", "") != pt.scene_hash || rec.value("seed", std::uint64_t{0}) != r.seed) return st;
    std::string status = rec.value("status", "");
    if (status == "done") {
      // The record alone is not enough: the file must be the one verified at completion. A
      // file of the right size can still be garbage or another study's result, so it is opened.
      std::string h5 = dir.h5(r.id);
      struct stat sb{};
      if (::stat(h5.c_str(), &sb) != 0) return st;  // deleted: missing, nothing to report
      auto recorded = rec.value("h5_size", std::int64_t{-1});
      if (!S_ISREG(sb.st_mode)) st.rejected = h5 + ": not a regular file";
      else if (rec.value("exit_status", -1) != 0) st.rejected = dir.record(r.id) + ": says done without exit status 0";
      else if (recorded != static_cast<std::int64_t>(sb.st_size))
        st.rejected = h5 + ": " + std::to_string(static_cast<long long>(sb.st_size)) + " bytes, not the " +
                      std::to_string(recorded) + " verified at completion (truncated or replaced)";
      else st.rejected = checkResultFile(h5, pt, plan.extension(pt), r.seed, &st.t_end);
      // Done under another continuation rule (or none, before continuations): not final under
      // this one. Missing, not rejected: launch() hands the file to the child, which continues it.
      if (st.rejected.empty() && rec.value("extension", json()) != extensionRecord(plan.extension(pt))) return st;
      if (st.rejected.empty()) {
        st.status = Status::Done;
        st.wall_time = rec.value("wall_time", -1.0);
      }
      return st;
    }
    if (status == "failed") {
      st.status = Status::Failed;
      st.error = rec.value("error", "failed (no message recorded)");
      st.wall_time = rec.value("wall_time", -1.0);
      return st;
    }
    if (status == "running") {
      struct stat sb{};
      bool fresh = ::stat(dir.record(r.id).c_str(), &sb) == 0 &&
                   std::difftime(std::time(nullptr), sb.st_mtime) < kStaleSeconds;
      bool here = rec.value("host", "") == hostName();
      if (fresh && (!here || processAlive(rec.value("pid", 0L), r.id))) st.status = Status::Running;
    }
  } catch (const json::exception&) {  // a record with fields of the wrong type: trust none of it
    RealizationState none;
    none.rejected = dir.record(r.id) + ": not a valid realization record";
    return none;
  }
  return st;
}

std::vector<RealizationState> scanAll(const Plan& plan, const StudyDir& dir) {
  std::vector<RealizationState> out;
  out.reserve(plan.realizations.size());
  for (auto& r : plan.realizations) out.push_back(scanOne(plan, r, dir));
  return out;
}

void prepareDir(const Plan& plan, const StudyDir& dir) {
  std::error_code ec;
  fs::create_directories(dir.runs(), ec);
  if (ec) throw IoError(dir.runs() + ": cannot create: " + ec.message());
  json spec = json::parse(plan.spec.raw.dump());
  if (readJsonOrNull(dir.root + "/spec.json") != spec) writeJsonAtomic(dir.root + "/spec.json", spec);
}

layout::StudyIndex studyIndex(const Plan& plan, const std::vector<RealizationState>& states) {
  layout::StudyIndex idx;
  idx.name = plan.spec.name;
  idx.program_version = RISER_VERSION;
  idx.developed = {{"t_discard", plan.developed.t_discard},
                   {"z_min", plan.developed.z_min},
                   {"z_max", plan.developed.z_max}};
  idx.analysis = plan.spec.analysis;
  idx.warnings = plan.spec.warnings;
  idx.grid_keys = plan.grid_keys;
  if (plan.spec.uncertain.enabled)
    for (const auto& in : plan.spec.uncertain.inputs) idx.uncertain_inputs.push_back(in.key);
  idx.seed_count = plan.spec.seed_count;
  idx.seed_root = plan.spec.seed_root;
  idx.updated = isoNow();
  for (const auto& p : plan.points) {
    layout::IndexPoint ip;
    ip.point_id = p.point_id;
    ip.values = p.values;
    ip.scene_hash = p.scene_hash;
    if (!p.derived.is_null()) ip.derived = p.derived;
    ip.sample = p.sample;
    idx.points.push_back(std::move(ip));
  }
  for (std::size_t i = 0; i < plan.realizations.size(); ++i) {
    const auto& r = plan.realizations[i];
    const auto& p = plan.points[r.point];
    const RealizationState& st = states[i];
    layout::IndexRealization e;
    e.id = r.id;
    e.point_id = p.point_id;
    e.seed_index = r.seed_index;
    e.seed = r.seed;
    e.values = p.values;
    e.scene_hash = p.scene_hash;
    e.path = r.path();
    e.status = st.status;
    if (st.status == Status::Failed) e.error = st.error;
    e.rejected = st.rejected;
    if (st.wall_time >= 0) e.wall_time = st.wall_time;
    if (st.status == Status::Done && st.t_end > 0) {
      // A continued result: its end, the window the analysis checks (the study's length, ending
      // there) and the hash its file carries (docs/STUDY_LAYOUT.md).
      const Extension ext = plan.extension(p);
      e.t_end = st.t_end;
      if (st.t_end != ext.t_end) {
        e.t_discard = ext.windowStart(st.t_end);
        e.result_hash = sceneHash(sceneRunTo(p.scene, st.t_end));
      }
    }
    idx.realizations.push_back(std::move(e));
  }
  return idx;
}

json indexJson(const Plan& plan, const std::vector<RealizationState>& states) {
  return layout::toJson(studyIndex(plan, states));
}

namespace {
// Holds an exclusive flock on the study directory for its lifetime: index writers serialise.
struct DirLock {
  int fd;
  explicit DirLock(const std::string& path) : fd(::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd >= 0) ::flock(fd, LOCK_EX);
  }
  ~DirLock() {
    if (fd >= 0) ::close(fd);
  }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
};
}  // namespace

void writeIndex(const Plan& plan, const StudyDir& dir, const std::vector<RealizationState>& states) {
  DirLock lock(dir.root);
  writeJsonAtomic(dir.index(), indexJson(plan, states));
}

void rescanAndWriteIndex(const Plan& plan, const StudyDir& dir) {
  DirLock lock(dir.root);
  writeJsonAtomic(dir.index(), indexJson(plan, scanAll(plan, dir)));
}

}  // namespace riser::ensemble
