#pragma once
//! SUNDIALS CVODE as a particle integrator: the 6 ODEs of velocity and spin of one
//! particle over one step, with the local gas state frozen, to a set relative tolerance. Also the
//! reference (rtol 1e-12) of the work-precision comparison. RAII over the SUNDIALS C API; every
//! failing call becomes riser::SolverError.
#include <memory>

namespace riser::physics {

class CvodeIntegrator {
 public:
  //! rhs(y, ydot, ctx): y = (vx, vy, vz, wx, wy, wz).
  using Rhs = void (*)(const double* y, double* ydot, void* ctx);
  CvodeIntegrator(double rtol, double atolVelocity, double atolSpin);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  //! Advance y over dt in place.
  void advance(Rhs rhs, void* ctx, double* y, double dt);

  struct Impl;  // public so that the C callback can reach it

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace riser::physics
