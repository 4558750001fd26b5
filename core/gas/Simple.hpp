#pragma once
//! The gas phase of docs/MODEL.md §7: inviscid local-mean equations (Eq. 18-19) on a staggered grid,
//! advanced one implicit step by SIMPLE (Patankar) with upwind convection. The pressure
//! correction is symmetric positive definite, factored with Eigen's SimplicialLLT in natural
//! order (the factor stays in the band of half-width ny, copied to a dense band for the solves):
//! the symbolic analysis is done once (the pattern never changes), the numeric factor is reused
//! across outer iterations and steps while its coefficients stay within `refactor_tolerance`
//! of the current ones (an approximate correction operator is legitimate in SIMPLE because
//! both residuals are always evaluated with the exact discrete equations). Details and the
//! residual definitions: Simple.cpp.
//!
//! Grid: ny x nz cells of dy x dz, cell (j, k) with j across (y) and k along (z), row-major
//! index c = k * ny + j. Staggered unknowns:
//!   uy  on y-faces: (ny + 1) x nz, index k * (ny + 1) + j, face j between cells j-1 and j
//!       (j = 0 and j = ny are the walls: uy = 0, free slip / impermeable)
//!   uz  on z-faces: ny x (nz + 1), index k * ny + j, face k between cells k-1 and k
//!       (k = 0 the inlet: eps uz = U; k = nz the outlet: zero gradient)
//!   p   at cell centres: ny x nz (outlet pressure fixed: p = 0 at z = L)
#include <memory>
#include <string>
#include <vector>

#include "core/params/SimpleSettings.hpp"

namespace riser::gas {

//! The solver's grid: ny x nz cells of dy x dz. It has no defaults of its own: the scene's
//! Geometry is the one source (gas::gridOf in Coupling.hpp).
struct GasGrid {
  int ny = 0, nz = 0;
  double dy = 0, dz = 0;  // [m]
  int cells() const { return ny * nz; }
};

//! The gas state carried from step to step (part of a checkpoint).
struct GasState {
  std::vector<double> uy, uz, p;  // staggered, see above [m/s], [m/s], [Pa]
  std::vector<double> eps;        // [-] void fraction at cell centres of the current step (floored)
  void resize(const GasGrid& g);
};

struct SimpleReport {
  int iterations = 0;
  double residual = 0;  // scaled continuity residual at exit
  bool converged = false;
  int worst_cell = -1;  // index of the cell with the largest continuity residual
  double momentum_residual = 0;  // scaled momentum residual at exit (see Simple.cpp)
  int momentum_worst_cell = -1;  // cell beside the face with the largest momentum residual
                                 // (uy face (j, k) -> cell (min(j, ny-1), k); uz face (j, k) -> cell (j, min(k, nz-1)))
  int factorizations = 0;        // numeric factorizations of the pressure correction this step
  //! Converged means residual <= tolerance and momentum_residual <= momentum_tolerance. For a
  //! step that did not converge: the worst cell of the criterion furthest above its tolerance
  //! (the cell to name in a failure message); -1 when converged.
  int failing_cell = -1;
};

//! Cell-centred values seen by particles (nearest-cell interpolation).
struct CellFields {
  std::vector<double> uy, uz;   // [m/s]
  std::vector<double> duzdy;    // [1/s] du_z/dy
  std::vector<double> curl;     // [1/s] du_z/dy - du_y/dz (x component of curl u)
};

class SimpleSolver {
 public:
  SimpleSolver(const GasGrid& grid, const SimpleSettings& settings);
  //! Initial state: eps = 1, uz = U everywhere, uy = 0, p = 0.
  void initialise(GasState& s) const;
  //! Advance one step of dt. epsNew: floored void fraction (cells); fy, fz: F_p of Eq. 21 per
  //! unit cell volume [N/m^3] at cell centres. dragB (optional): B = -dF_p/du per cell
  //! [kg/(m^3 s)], >= 0, to take the drag reaction implicitly (Simple.cpp). Updates s in place.
  SimpleReport step(GasState& s, const std::vector<double>& epsNew, const std::vector<double>& fy,
                    const std::vector<double>& fz, double dt, const std::vector<double>* dragB = nullptr);
  //! Interpolate the staggered state to cell centres, with gradients for lift and torque.
  void cellFields(const GasState& s, CellFields& out) const;
  //! Volume fluxes eps_f u_f per unit face area on the staggered faces [m/s], with the face void
  //! fraction the solver uses (mean of the two cells; a boundary face takes its cell's eps),
  //! computed from s.eps. For verification of the discrete continuity equation.
  void faceFluxes(const GasState& s, std::vector<double>& fluxY, std::vector<double>& fluxZ) const;
  const GasGrid& grid() const { return grid_; }
  //! The solver's memory beyond GasState: the correction conductances the current factor was
  //! built from (empty if none). A checkpoint stores it so that a resumed run reuses the same
  //! factor and stays bitwise identical to an uninterrupted one.
  std::vector<double> factorState() const;
  void restoreFactorState(const std::vector<double>& state);

 private:
  GasGrid grid_;
  SimpleSettings set_;
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace riser::gas
