#pragma once
//! SimpleSolver's private state and the passes of one outer iteration, shared by Simple.cpp (the
//! step and its SIMPLE loop), SimpleEquations.cpp (coefficients, residuals, momentum updates) and
//! PressureCorrection.cpp (the correction matrix, its factor and the band solve). The
//! discretisation they implement is written out at the top of Simple.cpp.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <vector>

#include "core/gas/Simple.hpp"

namespace riser::gas {

struct SimpleSolver::Impl {
  using SpMat = Eigen::SparseMatrix<double>;

  Impl(const GasGrid& g, const SimpleSettings& s);

  int ny, nz, nc, nfy, nfz;
  double dy, dz, rho, U;
  bool closed;
  double mom_tol;

  // face void fraction and body acceleration F/(rho eps_f) of the current step
  std::vector<double> epsY, epsZ, accY, accZ;
  // implicit drag reaction: B_f / (rho eps_f) [1/s] on each face (zero when explicit)
  std::vector<double> dragY, dragZ;
  std::vector<double> uyOld, uzOld, uyIt, uzIt;
  // momentum coefficients: P, W, E, S, N, source b (without pressure)
  std::vector<double> yP, yW, yE, yS, yN, yB;
  std::vector<double> zP, zW, zE, zS, zN, zB;
  // 1/a_P and alpha_u/a_P: the sweeps and residuals multiply (a division per face and use was
  // the largest cost of the iteration, and a latency in the Gauss-Seidel recurrence)
  std::vector<double> yR, zR, yA, zA;
  std::vector<double> dY, dZ;    // velocity-correction coefficient d_f
  std::vector<double> cY, cZ;    // correction conductances C_f
  std::vector<double> cYf, cZf;  // C_f at the last factorization
  std::vector<double> cYfInv, cZfInv;  // their inverses (0 where C_f = 0), for the staleness test
  std::vector<double> mass;      // cell imbalance m_c [m^2/s]
  std::vector<double> massBase;  // its storage term (eps_new - eps_old) dy dz / dt, fixed over a step
  // per-cell / per-face residuals of the last evaluation and their maxima, for the worst cell
  std::vector<double> cellWork, faceWorkY, faceWorkZ;
  double cellMax = 0, faceMax = 0;

  SpMat A;
  std::vector<int> posDiag, posY1, posY2, posZ1, posZ2;  // value slots in A
  // Natural (row-major) ordering: the factor of the 5-point matrix then lies within the band of
  // half-width ny (fill stays inside the band), so it is copied to a dense band (lBand, row i
  // holds columns i-ny .. i-1, zero-padded) and the solve, done every outer iteration, runs as
  // fixed-length contiguous loops instead of Eigen's indexed sparse triangular solves (which
  // were a third of the gas time).
  Eigen::SimplicialLLT<SpMat, Eigen::Lower, Eigen::NaturalOrdering<int>> llt;
  bool factored = false;
  int band = 0;
  std::vector<double> lBand, invDiag;
  std::vector<double> work;  // band + nc: the right-hand side, then the solution, after band zeros
  // The passes below with a Body are compiled for each instruction-set path (core/util/Isa.hpp);
  // the plain member runs the active one.
  void solveBand(const std::vector<double>& rhs, double* x);
  void solveBandBody(const std::vector<double>& rhs, double* x);
  std::vector<double> rhs;

  int fy(int j, int k) const { return k * (ny + 1) + j; }
  int fz(int j, int k) const { return k * ny + j; }
  int cell(int j, int k) const { return k * ny + j; }
  int slot(int r, int c) const {
    const int* inner = A.innerIndexPtr();
    const int b = A.outerIndexPtr()[c], e = A.outerIndexPtr()[c + 1];
    const int* it = std::lower_bound(inner + b, inner + e, r);
    return int(it - inner);
  }

  void faceEps(const std::vector<double>& eps, std::vector<double>& ey,
               std::vector<double>& ez) const;
  void prepareStep(const GasState& s, const std::vector<double>& epsNew, double dt);
  void buildCoefficients(const GasState& s, double dt, double alpha_u);
  void buildCoefficientsBody(const GasState& s, double dt, double alpha_u);
  double continuity(const GasState& s);
  double continuityBody(const GasState& s);
  double momentumResidualAndRhs(const GasState& s, double alpha_u, bool jacobi);
  double momentumResidualAndRhsBody(const GasState& s, double alpha_u, bool jacobi);
  int worstContinuityCell() const;
  int worstMomentumCell() const;
  double stale = 0;  // largest relative change of a C_f since the factorization (buildCoefficients)
  void sweepMomentum(GasState& s, int sweeps);
  void takeJacobiUpdate(GasState& s) const;
  void assembleAndFactor();
};

}  // namespace riser::gas
