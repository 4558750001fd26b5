#include "core/run/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <vector>

#include "core/util/Errors.hpp"

namespace riser {

// ---------------------------------------------------------------------------------------------
// Diagnostics

namespace {
// <|a - <a>|^2> over the particles of a 3-vector field stored as three arrays (docs/MODEL.md §5 notation:
// temperatures are always peculiar).
double peculiarMeanSquare(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
  const std::size_t n = x.size();
  if (n == 0) return 0.0;
  double s[3] = {0, 0, 0}, s2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s[0] += x[i], s[1] += y[i], s[2] += z[i];
    s2 += x[i] * x[i] + y[i] * y[i] + z[i] * z[i];
  }
  double mean2 = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / (double(n) * n);
  return std::max(0.0, s2 / n - mean2);
}
}  // namespace

double Simulation::temperatureTranslational() const {
  return scene_.particles.mass() / 3.0 * peculiarMeanSquare(p_.vx, p_.vy, p_.vz);
}

double Simulation::temperatureRotational() const {
  return scene_.particles.inertia() / 3.0 * peculiarMeanSquare(p_.wx, p_.wy, p_.wz);
}

double Simulation::kineticEnergy() const {
  double e = 0;
  const double m = scene_.particles.mass(), I = scene_.particles.inertia();
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += 0.5 * m * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]) +
         0.5 * I * (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]);
  return e;
}

SeriesSample Simulation::seriesSample() const {
  SeriesSample s;
  s.step = step_;
  s.time = time();
  s.particles = static_cast<std::int64_t>(p_.size());
  s.temperatureTranslational = temperatureTranslational();
  s.temperatureRotational = temperatureRotational();
  s.kineticEnergy = kineticEnergy();
  s.counters = counters_;
  return s;
}

std::size_t Simulation::particleMemoryBytes() const {
  std::size_t b = 0;
  for (auto* a : p_.arrays()) b += a->capacity() * sizeof(double);
  for (auto* a : sortBuffers_.doubleBuffer.arrays()) b += a->capacity() * sizeof(double);
  b += (sortBuffers_.cell.capacity() + sortBuffers_.source.capacity()) * sizeof(std::int32_t);
  const dsmc::Scratch& serial = work_.collisionScratch.front();
  b += serial.pending.capacity() * sizeof(dsmc::PendingVelocity) + serial.partner.capacity() * sizeof(std::int32_t) +
       serial.hit.capacity();
  b += serial.drawWords.capacity() * sizeof(std::uint32_t);
  return b;
}

void Simulation::fieldFrame(FieldFrame& f) const {
  const int cells = coupling_.grid.cells();
  const double cellVol = coupling_.grid.dy * coupling_.grid.dz, alpha = scene_.alpha(), vp = scene_.particles.volume();
  f.solid_fraction.assign(cells, 0.0);
  f.particle_count.assign(cells, 0.0);
  f.particle_velocity_z.assign(cells, 0.0);
  f.particle_velocity_y.assign(cells, 0.0);
  std::vector<double> weighted;
  if (active_.cic) gas::cicCounts(p_, coupling_.grid, weighted);
  for (int c = 0; c < cells; ++c) {
    // 1 - eps of Eq. 20, unfloored, with the scene's weighting
    f.solid_fraction[c] = alpha * (active_.cic ? weighted[c] : static_cast<double>(cells_.count[c])) * vp / cellVol;
    f.particle_count[c] = cells_.count[c];
    double s = 0, sy = 0;
    for (int q = cells_.start[c]; q < cells_.start[c] + cells_.count[c]; ++q) s += p_.vz[q], sy += p_.vy[q];
    f.particle_velocity_z[c] = cells_.count[c] > 0 ? s / cells_.count[c] : 0.0;
    f.particle_velocity_y[c] = cells_.count[c] > 0 ? sy / cells_.count[c] : 0.0;
  }
  f.gas_velocity_y = coupling_.fields.uy;
  f.gas_velocity_z = coupling_.fields.uz;
  f.pressure = coupling_.solver ? coupling_.state.p : std::vector<double>(cells, 0.0);
  if (f.pressure.size() != static_cast<std::size_t>(cells)) f.pressure.assign(cells, 0.0);
}

bool Simulation::allFinite() const {
  // x * 0 is 0 for finite x and NaN otherwise: one vectorisable pass per array.
  double acc = 0.0;
  for (const auto* a : p_.arrays())
    for (double x : *a) acc += x * 0.0;
  if (coupling_.solver)
    for (const auto* a : {&coupling_.state.uy, &coupling_.state.uz, &coupling_.state.p})
      for (double x : *a) acc += x * 0.0;
  return acc == 0.0;
}

void Simulation::checkFinite() const {
  const auto& names = ParticleStore::names;
  auto arrs = p_.arrays();
  for (std::size_t a = 0; a < arrs.size(); ++a)
    for (std::size_t i = 0; i < arrs[a]->size(); ++i)
      if (!std::isfinite((*arrs[a])[i])) {
        std::ostringstream os;
        os << "step " << step_ << " (t = " << time() << " s): particle " << i << " has non-finite " << names[a] << " = "
           << (*arrs[a])[i];
        throw SolverError(os.str());
      }
  if (!coupling_.solver) return;
  auto checkGas = [&](const std::vector<double>& v, const char* what, int stride) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) {
        std::ostringstream os;
        os << "step " << step_ << " (t = " << time() << " s): gas " << what << " is " << v[i] << " at index " << i
           << " (j " << (i % stride) << ", k " << (i / stride) << ")";
        throw SolverError(os.str());
      }
  };
  checkGas(coupling_.state.uy, "velocity u_y", coupling_.grid.ny + 1);
  checkGas(coupling_.state.uz, "velocity u_z", coupling_.grid.ny);
  checkGas(coupling_.state.p, "pressure", coupling_.grid.ny);
}

}  // namespace riser
