#pragma once
//! Sample designs for uncertain scene inputs (docs/SENSITIVITY.md, "Designs"): points of the unit
//! hypercube (0,1)^d, their transforms to the inputs' distributions, and the Saltelli pick-freeze
//! design whose runs the Sobol' indices of analysis/SobolIndices are computed from.
//!
//! Every point is a pure function of (design settings, index): a study that grows from N to N' > N
//! input samples reruns nothing, because sample i is the same for every N >= i + 1. That holds for
//!  - Monte Carlo: counter-based, u_ik = a hash of (seed, i, k) (core's splitmix64, Hash.hpp);
//!  - Sobol': GSL's gsl_qrng_sobol (Bratley & Fox 1988, Algorithm 659; at most 40 dimensions),
//!    randomised by a digital shift drawn from the seed (a 30-bit XOR per dimension, Owen 2003,
//!    "Variance with alternative scramblings of digital nets", §2.1). GSL never returns the
//!    sequence's point 0 = (0, ..., 0) (its first output is (1/2, ..., 1/2)); the shifted design
//!    puts it back in front, since the shift moves it away from 0, where an unbounded inverse CDF is
//!    infinite, and with it the first 2^m points are a (t,m)-net (dropping point 0 spoils that
//!    balance, Owen 2022, "On dropping the first Sobol' point"). The shift keeps every net a net.
//!    Without the shift the design is GSL's stream as it is (point 0 left out). Distinct seeds give
//!    independent randomisations: replicated designs for honest error bars;
//! and does NOT hold for
//!  - Latin hypercube (McKay, Beckman & Conover 1979): its strata are 1/N wide, so a design of size
//!    N is not a prefix of one of size 2N. It is fixed-N: its size is part of the settings
//!    (`lhs_points`), points beyond it are refused, and a larger study is a new design.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace riser::sampling {

enum class DesignKind { MonteCarlo, LatinHypercube, Sobol };
const char* designKindName(DesignKind k);

//! gsl_qrng_sobol's dimension limit; a Saltelli design on a Sobol' base needs 2 d <= 40.
inline constexpr std::size_t kSobolMaxDim = 40;

struct DesignSettings {
  DesignKind kind = DesignKind::Sobol;
  std::uint64_t seed = 1;           //!< the design seed (MC hash, LHS permutations, Sobol' shift)
  std::size_t lhs_points = 0;       //!< Latin hypercube only: its fixed size N
  bool sobol_digital_shift = true;  //!< false: GSL's raw stream (from the sequence's point 1)
};

//! `count` points of dimension `dim`, row-major: u[i * dim + k] (unit points in (0, 1), or inputs).
struct PointSet {
  std::size_t count = 0, dim = 0;
  std::vector<double> u;
  double operator()(std::size_t i, std::size_t k) const { return u[i * dim + k]; }
};

//! Points first .. first + count - 1 of the design's sequence in dimension `dim`. Throws
//! std::invalid_argument for dim = 0, a Sobol' dim above kSobolMaxDim, or LHS points beyond
//! lhs_points.
PointSet unitPoints(const DesignSettings& s, std::size_t dim, std::size_t first, std::size_t count);

//! Coordinate k of Monte Carlo point i: (h >> 11 + 1/2) 2^-53 with h = hash(seed, i, k), in (0, 1).
double monteCarloUnit(std::uint64_t seed, std::size_t i, std::size_t k);

//! Seed of replicate `replicate` of run `run` of a design: distinct for every (base, run,
//! replicate). The noise correction of the Sobol' indices assumes that the seeds of different runs
//! are independent (no common random numbers across the blocks of a Saltelli row).
std::uint64_t runSeed(std::uint64_t base, std::size_t run, std::size_t replicate);

// --- Saltelli pick-freeze design (Saltelli 2002; Saltelli et al. 2010, Comput. Phys. Commun.
// 181:259, §3) ---------------------------------------------------------------------------------
// Row j of the base sequence in dimension 2d gives A_j (its first d coordinates) and B_j (the
// last d). The row's d + 2 runs are A_j, B_j and A_B^(i)_j = A_j with coordinate i from B_j,
// i = 0 .. d - 1. Runs are numbered row-major, run = j (d + 2) + block, so the runs of N rows are a
// prefix of the runs of N' > N rows (for an extensible base design).

inline constexpr std::size_t kBlockA = 0;
inline constexpr std::size_t kBlockB = 1;
//! Block of A_B^(i).
inline constexpr std::size_t blockAB(std::size_t i) { return 2 + i; }

struct SaltelliRole {
  std::size_t row = 0;    //!< j, the base sample
  std::size_t block = 0;  //!< kBlockA, kBlockB or blockAB(i)
  bool isA() const { return block == kBlockA; }
  bool isB() const { return block == kBlockB; }
  //! i for A_B^(i); only when !isA() && !isB().
  std::size_t input() const { return block - 2; }
  bool operator==(const SaltelliRole&) const = default;
};

//! N (d + 2): the model runs (input samples) of N rows; each runs with r seeds.
std::size_t saltelliRuns(std::size_t d, std::size_t rows);
SaltelliRole saltelliRole(std::size_t d, std::size_t run);
std::size_t saltelliRun(std::size_t d, const SaltelliRole& role);

//! The unit points of the runs 0 .. rows (d + 2) - 1 (dimension d), from the base design in
//! dimension 2 d (for LHS: lhs_points = rows).
PointSet saltelliPoints(const DesignSettings& s, std::size_t d, std::size_t rows);

// --- Transforms from U(0, 1) to the inputs' distributions -----------------------------------------

//! An uncertain input's distribution. Normal and LogNormal are truncated to [lo, hi] (infinite
//! bounds: no truncation) and sampled by the inverse CDF on the truncated range,
//! x = F^-1(F(lo) + u (F(hi) - F(lo))), so a design's stratification carries over to the input.
struct InputDistribution {
  enum class Kind { Uniform, Normal, LogNormal, Choice };
  Kind kind = Kind::Uniform;
  double lo = 0, hi = 1;           //!< Uniform: the range; Normal, LogNormal: the truncation
  double mu = 0, sd = 1;           //!< Normal: of X; LogNormal: of ln X (GSL's zeta, sigma)
  std::vector<double> values;      //!< Choice: the values ...
  std::vector<double> weights;     //!< ... and their weights (empty: equal), normalised on use
};

InputDistribution uniformInput(double lo, double hi);
InputDistribution normalInput(double mu, double sd, double lo = -std::numeric_limits<double>::infinity(),
                              double hi = std::numeric_limits<double>::infinity());
InputDistribution logNormalInput(double mu, double sd, double lo = 0,
                                 double hi = std::numeric_limits<double>::infinity());
InputDistribution choiceInput(std::vector<double> values, std::vector<double> weights = {});

//! Throws std::invalid_argument naming the fault (empty range, sd <= 0, a truncation with no mass,
//! lognormal lo < 0, no values, a weight count differing from the values', negative or zero weights).
void validate(const InputDistribution& d);

//! The input value of unit coordinate u in [0, 1]. u = 0 and u = 1 give the bounds lo and hi
//! (+-infinity when untruncated); Choice gives values[k] for the first k with u < W_k, W the
//! cumulative normalised weights (u = 1: the last value).
double fromUnit(const InputDistribution& d, double u);

//! Each point's coordinates through its input's transform: the same layout as `p`.
PointSet toInputs(const std::vector<InputDistribution>& inputs, const PointSet& p);

}  // namespace riser::sampling
