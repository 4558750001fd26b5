//! The pressure correction of SIMPLE (Simple.cpp, step 3 of the outer iteration): the 5-point
//! matrix sum_f C_f (p'_c - p'_nb) assembled into its fixed pattern, its LL^T factor in natural
//! order copied to a dense band, and the band solve done every outer iteration.
#include <algorithm>
#include <cstddef>

#include "core/gas/SimpleImpl.hpp"
#include "core/util/Isa.hpp"
#include "core/util/Errors.hpp"

namespace riser::gas {

void SimpleSolver::Impl::assembleAndFactor() {
  double* val = A.valuePtr();
  std::fill(val, val + A.nonZeros(), 0.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int c = cell(j, k);
      val[posDiag[c]] = cY[fy(j, k)] + cY[fy(j + 1, k)] + cZ[fz(j, k)] + cZ[fz(j, k + 1)];
    }
  for (int k = 0; k < nz; ++k)
    for (int j = 1; j < ny; ++j) {
      const int f = fy(j, k);
      val[posY1[f]] = val[posY2[f]] = -cY[f];
    }
  for (int k = 1; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const int f = fz(j, k);
      val[posZ1[f]] = val[posZ2[f]] = -cZ[f];
    }
  if (closed) {
    // pin p' = 0 in cell 0: identity row and column (keeps the matrix symmetric); the neighbours
    // keep their coupling on the diagonal, i.e. they see a Dirichlet value p'_0 = 0.
    val[posDiag[0]] = 1.0;
    if (ny > 1) val[slot(0, 1)] = val[slot(1, 0)] = 0.0;
    if (nz > 1) val[slot(0, ny)] = val[slot(ny, 0)] = 0.0;
  }
  llt.factorize(A);
  if (llt.info() != Eigen::Success)
    throw SolverError(
        "gas: pressure-correction factorization failed: SIMPLE diverged (non-finite coefficients); "
        "lower relax_velocity / relax_pressure or dt");
  // Copy the factor L (lower, column-major sparse) into the dense band.
  const SpMat L = llt.matrixL();
  std::fill(lBand.begin(), lBand.end(), 0.0);
  for (int j = 0; j < nc; ++j)
    for (SpMat::InnerIterator e(L, j); e; ++e) {
      const int i = int(e.row());
      if (i == j) {
        invDiag[i] = 1.0 / e.value();
      } else {
        if (i < j || i - j > band) throw Error("gas: pressure-correction factor outside its band (internal)");
        lBand[std::size_t(i) * band + (j - (i - band))] = e.value();
      }
    }
  cYf = cY;
  cZf = cZ;
  cYfInv.resize(cYf.size());
  cZfInv.resize(cZf.size());
  for (std::size_t f = 0; f < cYf.size(); ++f) cYfInv[f] = cYf[f] > 0 ? 1.0 / cYf[f] : 0.0;
  for (std::size_t f = 0; f < cZf.size(); ++f) cZfInv[f] = cZf[f] > 0 ? 1.0 / cZf[f] : 0.0;
  factored = true;
}

[[gnu::always_inline]] inline void SimpleSolver::Impl::solveBandBody(const std::vector<double>& b, double* w) {
  // L L^T x = b on the band: w[band + i] holds b_i, then y_i, then x_i; w[0 .. band) stay zero so
  // that every row has exactly `band` terms. Forward: y_i = (b_i - sum_t L_i,t y) / L_ii, the
  // terms before the last as four partial sums (fixed order: deterministic), then the last one,
  // L_i,i-1 y_i-1: it is the only term on the recurrence, so y_i-1 stays in a register and the
  // rest is computed ahead. Backward by rows of L: once x_i is known, subtract L_ik x_i from the
  // k < i (a contiguous axpy), the element i-1 first and in a register (the next x).
  const int nb = band;
  double* y = w + nb;
  for (int i = 0; i < nc; ++i) y[i] = b[i];
  double prev = 0.0;  // y_i-1 (the padding's zero for i = 0)
  for (int i = 0; i < nc; ++i) {
    const double* row = lBand.data() + std::size_t(i) * nb;
    const double* yy = y + i - nb;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int t = 0;
    for (; t + 4 <= nb - 1; t += 4) {
      s0 += row[t] * yy[t];
      s1 += row[t + 1] * yy[t + 1];
      s2 += row[t + 2] * yy[t + 2];
      s3 += row[t + 3] * yy[t + 3];
    }
    for (; t < nb - 1; ++t) s0 += row[t] * yy[t];
    prev = ((y[i] - ((s0 + s1) + (s2 + s3))) - row[nb - 1] * prev) * invDiag[i];
    y[i] = prev;
  }
  double cur = y[nc - 1];  // y_i less the contributions of every row below i
  for (int i = nc - 1; i >= 0; --i) {
    const double xi = cur * invDiag[i];
    y[i] = xi;
    const double* row = lBand.data() + std::size_t(i) * nb;
    double* yy = y + i - nb;
    cur = yy[nb - 1] - row[nb - 1] * xi;  // row i is the last contribution to element i-1
    for (int t = 0; t < nb - 1; ++t) yy[t] -= row[t] * xi;
  }
  for (int t = 0; t < nb; ++t) w[t] = 0.0;  // the padding took the updates of rows < band
}

void SimpleSolver::Impl::solveBand(const std::vector<double>& b, double* w) {
  return runIsa<&SimpleSolver::Impl::solveBandBody>(*this, b, w);
}

}  // namespace riser::gas
