#include "core/physics/CvodeIntegrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <string>

#include "core/util/Errors.hpp"

namespace riser::physics {

struct CvodeIntegrator::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  double rtol;
  bool initialised = false;
  Rhs rhs = nullptr;
  void* user = nullptr;
};

static int cvodeRhs(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  auto* impl = static_cast<CvodeIntegrator::Impl*>(data);
  impl->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), impl->user);
  return 0;
}

static void check(int flag, const char* what) {
  if (flag < 0) throw SolverError(std::string("CVODE: ") + what + " failed with flag " + std::to_string(flag));
}

CvodeIntegrator::CvodeIntegrator(double rtol, double atolVelocity, double atolSpin) : impl_(std::make_unique<Impl>()) {
  auto& s = *impl_;
  s.rtol = rtol;
  check(SUNContext_Create(nullptr, &s.ctx), "SUNContext_Create");
  s.y = N_VNew_Serial(6, s.ctx);
  s.atol = N_VNew_Serial(6, s.ctx);
  double* a = N_VGetArrayPointer(s.atol);
  for (int i = 0; i < 3; ++i) a[i] = atolVelocity, a[i + 3] = atolSpin;
  s.A = SUNDenseMatrix(6, 6, s.ctx);
  s.LS = SUNLinSol_Dense(s.y, s.A, s.ctx);
  s.mem = CVodeCreate(CV_BDF, s.ctx);
  if (!s.y || !s.atol || !s.A || !s.LS || !s.mem) throw SolverError("CVODE: allocation failed");
}

CvodeIntegrator::~CvodeIntegrator() {
  auto& s = *impl_;
  if (s.mem) CVodeFree(&s.mem);
  if (s.LS) SUNLinSolFree(s.LS);
  if (s.A) SUNMatDestroy(s.A);
  if (s.y) N_VDestroy(s.y);
  if (s.atol) N_VDestroy(s.atol);
  if (s.ctx) SUNContext_Free(&s.ctx);
}

void CvodeIntegrator::advance(Rhs rhs, void* ctx, double* y, double dt) {
  auto& s = *impl_;
  s.rhs = rhs;
  s.user = ctx;
  double* yv = N_VGetArrayPointer(s.y);
  for (int i = 0; i < 6; ++i) yv[i] = y[i];
  if (!s.initialised) {
    check(CVodeInit(s.mem, cvodeRhs, 0.0, s.y), "CVodeInit");
    check(CVodeSVtolerances(s.mem, s.rtol, s.atol), "CVodeSVtolerances");
    check(CVodeSetLinearSolver(s.mem, s.LS, s.A), "CVodeSetLinearSolver");
    check(CVodeSetUserData(s.mem, &s), "CVodeSetUserData");
    check(CVodeSetMaxNumSteps(s.mem, 100000), "CVodeSetMaxNumSteps");
    s.initialised = true;
  } else {
    check(CVodeReInit(s.mem, 0.0, s.y), "CVodeReInit");
  }
  check(CVodeSetStopTime(s.mem, dt), "CVodeSetStopTime");
  sunrealtype t = 0;
  check(CVode(s.mem, dt, s.y, &t, CV_NORMAL), "CVode");
  for (int i = 0; i < 6; ++i) y[i] = yv[i];
}

}  // namespace riser::physics
