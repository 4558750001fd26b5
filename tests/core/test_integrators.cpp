// The particle integrators through the real step loop (docs/VERIFICATION.md "Particle
// forces": approach to terminal velocity against CVODE at rtol 1e-10; error vs step size).
#include <gtest/gtest.h>

#include <cmath>

#include "support_run.hpp"

using namespace riser;
using namespace riser::test;

namespace {
// One particle falling from rest in still air with an initial spin (drag, gravity, Magnus,
// torque), 2 s; returns the vz history (one entry per step) and the final state.
struct Trajectory {
  std::vector<double> vz;
  double vy = 0, wx = 0, vzEnd = 0;
};
Trajectory fall(const std::string& integrator, double dt, double rtol = 1e-8) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", dt);
  std::string dts = buf;
  std::snprintf(buf, sizeof buf, "%.17g", rtol);
  Scene s = scene("particle", {"gas.model=\"uniform\"", "geometry.height=100", "geometry.cells=[1,1]",
                               "particle.position=[0.04,95]", "particle.spin=[300,0,0]", "run.t_end=2",
                               "numerics.dt=" + dts, "numerics.integrator=\"" + integrator + "\"",
                               std::string("numerics.rtol=") + buf, "output.series_interval=0.1"});
  Trajectory t;
  RunOptions opt;
  opt.afterStep = [&](Simulation& sim) { t.vz.push_back(sim.particles().vz[0]); };
  TempDir dir;
  auto out = runToFile(dir, "p.h5", s, 1, opt);
  h5::File f = h5::File::openRead(out);
  t.vy = f.readDoubles("/particles/final/vy").at(0);
  t.wx = f.readDoubles("/particles/final/wx").at(0);
  t.vzEnd = f.readDoubles("/particles/final/vz").at(0);
  return t;
}
}  // namespace

// Reference: CVODE at rtol 1e-10; 99 % of v_t = 3.832 m/s is reached after about 1.25 s.
TEST(Integrators, CvodeReachesTerminalVelocity) {
  const double dt = 1e-3;
  Trajectory ref = fall("cvode", dt, 1e-10);
  std::size_t k = 0;
  while (k < ref.vz.size() && -ref.vz[k] < 0.99 * 3.832) ++k;
  double t99 = (k + 1) * dt;
  std::printf("CVODE: 99 %% of v_t after %.3f s; v(2 s) = %.5f m/s\n", t99, -ref.vzEnd);
  EXPECT_NEAR(t99, 1.25, 0.05);
  EXPECT_NEAR(-ref.vzEnd, 3.832, 0.01);
}

// Every integrator converges to the CVODE reference as dt shrinks, at its order: first for
// euler, semi_implicit and exponential (frozen factors), second for rk2.
TEST(Integrators, ConvergeToCvodeAtTheirOrder) {
  Trajectory ref = fall("cvode", 1e-3, 1e-12);
  struct Case {
    const char* name;
    double order;
  } cases[] = {{"euler", 1}, {"semi_implicit", 1}, {"exponential", 1}, {"rk2", 2}};
  for (auto [name, order] : cases) {
    double e1 = std::fabs(fall(name, 1e-3).vzEnd - ref.vzEnd) + std::fabs(fall(name, 1e-3).wx - ref.wx) * 1e-3;
    double e2 = std::fabs(fall(name, 5e-4).vzEnd - ref.vzEnd) + std::fabs(fall(name, 5e-4).wx - ref.wx) * 1e-3;
    double observed = std::log2(e1 / e2);
    std::printf("%-14s error at dt 1e-3: %.3e, at 5e-4: %.3e, observed order %.2f\n", name, e1, e2, observed);
    EXPECT_GT(observed, order - 0.3) << name;
    EXPECT_LT(e2, 1e-3) << name;  // within 1 mm/s of the reference at the paper's dt
  }
}
