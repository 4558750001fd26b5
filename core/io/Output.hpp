#pragma once
//! The run's output and checkpoint (Output.cpp; layout in docs/OUTPUT.md), written from plain
//! records: the series from samples, the field frames, the state by reference.
#include <cstdint>
#include <string>
#include <vector>

#include "core/gas/Simple.hpp"
#include "core/io/Counters.hpp"
#include "core/io/FieldFrame.hpp"
#include "core/io/H5.hpp"
#include "core/particles/ParticleStore.hpp"
#include "core/scene/Scene.hpp"

namespace riser {

//! The checkpoint file format (root attribute `checkpoint_format`): 2 = counters by name under
//! /state/counters/. A checkpoint of another format is refused, naming both (docs/OUTPUT.md).
inline constexpr int kCheckpointFormat = 2;

//! One sample of every time series (Simulation::seriesSample).
struct SeriesSample {
  std::int64_t step = 0;
  double time = 0;                       // [s]
  std::int64_t particles = 0;            // in the domain
  double temperatureTranslational = 0;   // [J]
  double temperatureRotational = 0;      // [J]
  double kineticEnergy = 0;              // [J]
  Counters counters;
};

//! Time series buffered in memory (small) and written whole; part of a checkpoint.
struct Series {
  Series();
  std::vector<std::vector<double>> reals;        // one per real series, in the table's order
  std::vector<std::vector<std::int64_t>> ints;   // one per integer series
  //! One sample of every series; throws SolverError if the mass balance is broken.
  void sample(const SeriesSample& s);
  void write(h5::File& f) const;
  void read(const h5::File& f);
};

//! The field frames: /fields/NAME datasets created once, a frame appended per field interval.
struct FieldWriter {
  std::vector<double> times;
  void create(h5::File& f, const Scene& s);
  void append(h5::File& f, const FieldFrame& frame, double time);
};

//! The whole state of a run at a step (the step index is the RNG state: all draws are
//! counter-based), as a checkpoint holds it.
struct CheckpointState {
  std::int64_t step = 0;
  Counters counters;
  ParticleStore particles;
  gas::GasState gas;
  std::vector<double> gasFactor;  //!< SimpleSolver::factorState()
};
//! The same state by reference (what writeCheckpoint reads).
struct CheckpointView {
  std::int64_t step;
  const Counters& counters;
  const ParticleStore& particles;
  const gas::GasState& gas;
  std::vector<double> gasFactor;
};

//! The XDMF index beside an output file (FILE.xmf for FILE.h5), for ParaView / VisIt.
void writeXdmf(const std::string& h5path, const Scene& s, const std::vector<double>& times);
void writeParticles(h5::File& f, const std::string& group, const ParticleStore& p);
void readParticles(const h5::File& f, const std::string& group, ParticleStore& p);
//! scene, scene_hash, seed, version, skipped (the names of the skipped terms), status = "running".
void writeRootAttributes(h5::File& f, const Scene& s, std::uint64_t seed, const std::vector<std::string>& skipped);
//! The temporary name a checkpoint is written under before it is renamed to `path`: left behind
//! only by a process killed while writing it (SIGKILL), and removed by the run driver when the
//! realization runs again or completes.
std::string checkpointTempPath(const std::string& path);
//! The state, the series so far and the field frames so far (copied from `part`), written to
//! checkpointTempPath(path) and renamed.
void writeCheckpoint(const std::string& path, const Scene& s, std::uint64_t seed, const std::vector<std::string>& skipped,
                     const CheckpointView& state, const Series& series, h5::File* part, const FieldWriter& fields);
//! The state of a checkpoint; refuses (SceneError naming the file) another format or a missing counter.
CheckpointState readCheckpointState(const h5::File& ck, const std::string& checkpoint);

}  // namespace riser
