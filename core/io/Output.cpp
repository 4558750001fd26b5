//! What a run writes (docs/OUTPUT.md): the time series, the field frames and their XDMF index,
//! the particles, the root attributes, and the checkpoint (the whole state, by name, with a format
//! version). Each series, field and checkpoint counter is one line of a table here.
#include "core/io/Output.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include "core/io/DatasetNames.hpp"
#include "core/util/Errors.hpp"
#include "core/util/JsonText.hpp"
#include "core/util/Isa.hpp"
#include "core/util/Version.hpp"

namespace riser {

namespace names = io::names;

namespace {

//! The time series, each under its name in /series/NAME (docs/OUTPUT.md): one line per series
//! here, read from the simulation at each sample; adding a series is this line and its name in
//! DatasetNames.hpp.
template <class T>
struct SeriesColumn {
  const char* path;
  T (*get)(const SeriesSample&);
};
const SeriesColumn<double> kRealSeries[] = {
    {names::kSeriesTime, [](const SeriesSample& s) { return s.time; }},
    {names::kTemperatureTranslational, [](const SeriesSample& s) { return s.temperatureTranslational; }},
    {names::kTemperatureRotational, [](const SeriesSample& s) { return s.temperatureRotational; }},
    {names::kKineticEnergy, [](const SeriesSample& s) { return s.kineticEnergy; }},
    {names::kSimpleResidual, [](const SeriesSample& s) { return s.counters.last_simple_residual; }},
};
const SeriesColumn<std::int64_t> kIntSeries[] = {
    {names::kStep, [](const SeriesSample& s) { return s.step; }},
    {names::kParticlesInDomain, [](const SeriesSample& s) { return s.particles; }},
    {names::kInjected, [](const SeriesSample& s) { return s.counters.injected; }},
    {names::kLeftTop, [](const SeriesSample& s) { return s.counters.left_top; }},
    {names::kLeftBottom, [](const SeriesSample& s) { return s.counters.left_bottom; }},
    {names::kCollisions, [](const SeriesSample& s) { return s.counters.collisions; }},
    {names::kWallCollisions, [](const SeriesSample& s) { return s.counters.wall_collisions; }},
    {names::kSubcycledCells, [](const SeriesSample& s) { return s.counters.subcycled_cells; }},
    {names::kNanbuViolations, [](const SeriesSample& s) { return s.counters.nanbu_violations; }},
    {names::kFlooredCells, [](const SeriesSample& s) { return s.counters.floored_cells; }},
    {names::kSimpleIterations, [](const SeriesSample& s) { return s.counters.last_simple_iterations; }},
    {names::kUnconvergedSteps, [](const SeriesSample& s) { return s.counters.unconverged_steps; }},
};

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

std::string jsonArray(const std::vector<std::string>& v) {
  nlohmann::json j = v;
  return j.dump();
}

//! The field frames, each under its name in /fields/NAME ([frame][z][y]), one line per field.
struct FieldColumn {
  const char* path;
  std::vector<double> FieldFrame::*data;
};
const FieldColumn kFields[] = {
    {names::kSolidFraction, &FieldFrame::solid_fraction},
    {names::kGasVelocityY, &FieldFrame::gas_velocity_y},
    {names::kGasVelocityZ, &FieldFrame::gas_velocity_z},
    {names::kPressure, &FieldFrame::pressure},
    {names::kParticleVelocityZ, &FieldFrame::particle_velocity_z},
    {names::kParticleCount, &FieldFrame::particle_count},
    {names::kParticleVelocityY, &FieldFrame::particle_velocity_y},
};

}  // namespace

void FieldWriter::create(h5::File& f, const Scene& s) {
  const auto& g = s.geometry;
  for (const auto& k : kFields) f.createFrames(k.path, g.nz, g.ny);
  f.writeAttribute(names::kFields, "width", g.width);
  f.writeAttribute(names::kFields, "height", g.height);
  f.writeAttribute(names::kFields, "ny", static_cast<std::int64_t>(g.ny));
  f.writeAttribute(names::kFields, "nz", static_cast<std::int64_t>(g.nz));
}

void FieldWriter::append(h5::File& f, const FieldFrame& frame, double time) {
  for (const auto& k : kFields) f.appendFrame(k.path, frame.*k.data);
  times.push_back(time);
}

Series::Series()
    : reals(std::size(kRealSeries)), ints(std::size(kIntSeries)) {}

void Series::sample(const SeriesSample& s) {
  for (std::size_t i = 0; i < std::size(kRealSeries); ++i) reals[i].push_back(kRealSeries[i].get(s));
  for (std::size_t i = 0; i < std::size(kIntSeries); ++i) ints[i].push_back(kIntSeries[i].get(s));
  // Mass balance is exact at every sample: injected = in domain + left top + left bottom.
  const Counters& c = s.counters;
  if (c.injected != s.particles + c.left_top + c.left_bottom)
    throw SolverError("step " + std::to_string(s.step) + ": mass balance broken (injected " +
                      std::to_string(c.injected) + " != in domain + left)");
}

void Series::write(h5::File& f) const {
  for (std::size_t i = 0; i < std::size(kRealSeries); ++i) f.write(kRealSeries[i].path, reals[i]);
  for (std::size_t i = 0; i < std::size(kIntSeries); ++i) f.write(kIntSeries[i].path, ints[i]);
}

void Series::read(const h5::File& f) {
  for (std::size_t i = 0; i < std::size(kRealSeries); ++i) reals[i] = f.readDoubles(kRealSeries[i].path);
  for (std::size_t i = 0; i < std::size(kIntSeries); ++i) ints[i] = f.readInts(kIntSeries[i].path);
}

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
    for (const auto& k : kFields) {
      x << "<Attribute Name=\"" << names::leafName(k.path) << "\" Center=\"Cell\">\n"
        << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << g.nz << " " << g.ny << "\">\n"
        << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << t << " 0 0 1 1 1 1 " << g.nz << " " << g.ny << "</DataItem>\n"
        << "<DataItem Dimensions=\"" << times.size() << " " << g.nz << " " << g.ny << "\" Format=\"HDF\">" << file
        << ":" << k.path << "</DataItem>\n</DataItem>\n</Attribute>\n";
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

void writeRootAttributes(h5::File& f, const Scene& s, std::uint64_t seed, const std::vector<std::string>& skipped) {
  f.writeAttribute("/", "scene", s.resolved.dump());
  f.writeAttribute("/", "scene_hash", sceneHash(s.resolved));
  f.writeAttribute("/", "seed", static_cast<std::int64_t>(seed));
  f.writeAttribute("/", "version", std::string(programVersion()));
  f.writeAttribute("/", "isa", std::string(isaName(activeIsa())));  // the kernels' path (the same bits on every path)
  f.writeAttribute("/", "skipped", jsonArray(skipped));
  f.writeAttribute("/", "status", std::string("running"));
}

std::string checkpointTempPath(const std::string& path) { return path + ".tmp"; }

// Checkpoint: the whole state (step index is the RNG state: all draws are counter-based),
// series so far and field frames so far.
void writeCheckpoint(const std::string& path, const Scene& scene, std::uint64_t seed, const std::vector<std::string>& skipped,
                     const CheckpointView& state, const Series& series, h5::File* part, const FieldWriter& fields) {
  const std::string tmp = checkpointTempPath(path);
  {
    h5::File f = h5::File::create(tmp);
    writeRootAttributes(f, scene, seed, skipped);
    f.writeAttribute("/", "kind", std::string("riser-checkpoint"));
    f.writeAttribute("/", "step", static_cast<std::int64_t>(state.step));
    f.writeAttribute("/", "checkpoint_format", static_cast<std::int64_t>(kCheckpointFormat));
    const Counters& c = state.counters;
    for (const auto& k : kCounterFields) {
      const std::string name = std::string("/state/counters/") + k.name;
      if (k.i) f.write(name, std::vector<std::int64_t>{c.*k.i});
      else f.write(name, std::vector<double>{c.*k.d});
    }
    writeParticles(f, "/state/particles", state.particles);
    const auto& g = state.gas;
    f.write("/state/gas/uy", g.uy);
    f.write("/state/gas/uz", g.uz);
    f.write("/state/gas/p", g.p);
    f.write("/state/gas/eps", g.eps);
    f.write("/state/gas/factor", state.gasFactor);
    series.write(f);
    if (part && part->exists(names::kFields)) {
      part->flush();
      f.copyFrom(*part, names::kFields);
      f.write("/state/field_times", fields.times);
    }
    f.flush();  // throws IoError (e.g. disk full) before a truncated checkpoint could be renamed
  }
  std::filesystem::rename(tmp, path);
}


CheckpointState readCheckpointState(const h5::File& ck, const std::string& checkpoint) {
  CheckpointState st;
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
  return st;
}

}  // namespace riser
