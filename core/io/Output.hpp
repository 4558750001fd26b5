#pragma once
//! The run's output and checkpoint (Output.cpp; layout in docs/OUTPUT.md).
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/H5.hpp"
#include "core/run/Simulation.hpp"
#include "core/scene/Scene.hpp"

namespace riser {

//! The checkpoint file format (root attribute `checkpoint_format`): 2 = counters by name under
//! /state/counters/. A checkpoint of another format is refused, naming both (docs/OUTPUT.md).
inline constexpr int kCheckpointFormat = 2;

//! Time series buffered in memory (small) and written whole; part of a checkpoint.
struct Series {
  Series();
  std::vector<std::vector<double>> reals;        // one per real series, in the table's order
  std::vector<std::vector<std::int64_t>> ints;   // one per integer series
  //! One sample of every series; throws SolverError if the mass balance is broken.
  void sample(const Simulation& s);
  void write(h5::File& f) const;
  void read(const h5::File& f);
};

//! The field frames: /fields/NAME datasets created once, a frame appended per field interval.
struct FieldWriter {
  std::vector<double> times;
  void create(h5::File& f, const Scene& s);
  void append(h5::File& f, const Simulation& sim);
};

//! The XDMF index beside an output file (FILE.xmf for FILE.h5), for ParaView / VisIt.
void writeXdmf(const std::string& h5path, const Scene& s, const std::vector<double>& times);
void writeParticles(h5::File& f, const std::string& group, const ParticleStore& p);
void readParticles(const h5::File& f, const std::string& group, ParticleStore& p);
//! scene, scene_hash, seed, version, skipped, status = "running".
void writeRootAttributes(h5::File& f, const Scene& s, std::uint64_t seed, const ActiveTerms& active);
//! The temporary name a checkpoint is written under before it is renamed to `path`: left behind
//! only by a process killed while writing it (SIGKILL), and removed by the run driver when the
//! realization runs again or completes.
std::string checkpointTempPath(const std::string& path);
//! The whole state (the step index is the RNG state: all draws are counter-based), the series so
//! far and the field frames so far (copied from `part`), written to path.tmp and renamed.
void writeCheckpoint(const std::string& path, const Simulation& sim, const Series& series, h5::File* part,
                     const FieldWriter& fields);
//! The state of a checkpoint; refuses (SceneError naming the file) another format or a missing counter.
Simulation::State readCheckpointState(const h5::File& ck, const std::string& checkpoint);

}  // namespace riser
