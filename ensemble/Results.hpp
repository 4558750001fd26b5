#pragma once
//! The results directory of a study (docs/STUDY_LAYOUT.md): per-realization provenance records,
//! the status of each realization as read from the files, and the study index.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ensemble/Spec.hpp"
#include "layout/StudyIndex.hpp"

namespace riser::ensemble {

//! The status index.json records (layout/StudyIndex.hpp owns its names).
using Status = layout::RunStatus;
using layout::statusName;

//! What the files say about one realization.
struct RealizationState {
  Status status = Status::Missing;
  std::string error;       //!< when failed
  double wall_time = -1;   //!< [s] when done or failed
  int attempts = 0;        //!< runs started so far (from the record)
  double t_end = -1;       //!< [s] when done: the simulated end of the result (> run.t_end when continued)
  //! When the record says done but runs/<id>.h5 is not this realization's complete result
  //! (garbage, truncated, another study's file, a checkpoint): why, naming the file. The
  //! realization then counts as missing; a rerun moves the file aside to runs/<id>.h5.rejected
  //! and says so (launch() in Runner.cpp).
  std::string rejected;
};

//! Paths inside DIR/<name>/.
struct StudyDir {
  std::string root;  //!< DIR/<name>
  StudyDir(const std::string& results, const std::string& name);
  std::string runs() const { return root + "/runs"; }
  std::string h5(const std::string& id) const { return runs() + "/" + id + ".h5"; }
  std::string record(const std::string& id) const { return runs() + "/" + id + ".json"; }
  std::string log(const std::string& id) const { return runs() + "/" + id + ".log"; }
  std::string sceneFile(const std::string& id) const { return runs() + "/" + id + ".scene.json"; }
  std::string index() const { return root + "/index.json"; }
  //! A continuation's working files (docs/STUDY_LAYOUT.md): the result so far, its end checkpoint,
  //! and the rule the child follows. runs/<id>.h5 appears only when the realization is final.
  std::string segment(const std::string& id) const { return runs() + "/" + id + ".seg.h5"; }
  std::string extendFile(const std::string& id) const { return runs() + "/" + id + ".extend.json"; }
};

//! "" when `path` is a complete `riser run` result of this scene hash and seed: an HDF5 file whose
//! root attributes say status "complete", this scene_hash and this seed, and that is not a
//! checkpoint. Otherwise what is wrong, starting with the path. What the runner checks before it
//! records a realization as done, and what scanOne checks before it believes that record.
std::string checkResultFile(const std::string& path, const std::string& scene_hash, std::uint64_t seed);
//! The record's `extension` (docs/STUDY_LAYOUT.md): the rule's JSON, null when it never continues.
nlohmann::json extensionRecord(const Extension& ext);
//! The same for a point whose realizations may be continued: the file may also end after
//! run.t_end, up to the extension's cap, with the hash of sceneRunTo(point scene, its end).
//! `t_end` (when given) receives the file's end.
std::string checkResultFile(const std::string& path, const Point& point, const Extension& ext, std::uint64_t seed,
                            double* t_end = nullptr);

//! Status from the files: done only if the record says done with exit 0 for this scene hash and
//! seed, the HDF5 file has the size verified at completion and passes checkResultFile (else
//! missing, with `rejected` saying why); running only if the record says so and its heartbeat is
//! fresh (and, on this host, its process is alive).
RealizationState scanOne(const Plan& plan, const Realization& r, const StudyDir& dir);
std::vector<RealizationState> scanAll(const Plan& plan, const StudyDir& dir);

//! Creates DIR/<name>/runs and writes spec.json (the spec as given).
void prepareDir(const Plan& plan, const StudyDir& dir);
//! index.json from the given states, written to a temporary name and renamed.
void writeIndex(const Plan& plan, const StudyDir& dir, const std::vector<RealizationState>& states);
//! Rescans and rewrites index.json while holding an exclusive lock on the study directory, so
//! concurrent writers (make -j) serialise and the last one sees every record.
void rescanAndWriteIndex(const Plan& plan, const StudyDir& dir);
//! The index of the plan and the files' states (layout/StudyIndex.hpp): what index.json holds, and
//! what the adaptive driver hands the analysis in memory.
layout::StudyIndex studyIndex(const Plan& plan, const std::vector<RealizationState>& states);
//! layout::toJson(studyIndex(plan, states)).
nlohmann::json indexJson(const Plan& plan, const std::vector<RealizationState>& states);

//! JSON helpers: atomic write (tmp + rename), read (null when absent or unreadable).
void writeJsonAtomic(const std::string& path, const nlohmann::json& j);
nlohmann::json readJsonOrNull(const std::string& path);

//! Host name and UTC time stamps for records.
std::string hostName();
std::string isoNow();
double monotonicSeconds();

//! How often a running realization's record is touched, and when a silent one counts as gone.
constexpr double kHeartbeatSeconds = 20.0;
constexpr double kStaleSeconds = 120.0;

}  // namespace riser::ensemble
