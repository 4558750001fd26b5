#include "core/util/SampleDesign.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/util/Hash.hpp"

namespace riser::sampling {

namespace {

// Domain tags, so that the MC coordinates, the LHS permutations and jitters and the Sobol' shifts
// of one design seed are unrelated streams.
constexpr std::uint64_t kTagMonteCarlo = 0x4d43'0000'0000'0001ULL;
constexpr std::uint64_t kTagLhsPermutation = 0x4c48'5300'0000'0002ULL;
constexpr std::uint64_t kTagLhsJitter = 0x4c48'5300'0000'0003ULL;
constexpr std::uint64_t kTagSobolShift = 0x534f'424c'0000'0004ULL;
constexpr std::uint64_t kTagRunSeed = 0x5255'4e00'0000'0005ULL;

// GSL's Sobol' generator works on 30-bit integers: every coordinate is an integer over 2^30
// (qrng/sobol.c, SOBOL_BIT_COUNT). The digital shift acts on those integers.
constexpr int kSobolBits = 30;
constexpr double kSobolScale = 1073741824.0;  // 2^30

std::uint64_t hash3(std::uint64_t seed, std::uint64_t tag, std::uint64_t a, std::uint64_t b) {
  return hashCombine(hashCombine(hashCombine(seed, tag), a), b);
}

//! (h >> 11 + 1/2) 2^-53: the 53 high bits, centred in their cell, so never 0 or 1.
double unitFromHash(std::uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53; }

//! Integer in [0, n) from a 64-bit hash: floor(u n) with u the 53-bit unit value (a bias of order
//! n 2^-53, far below anything a design of n points can show).
std::size_t indexFromHash(std::uint64_t h, std::size_t n) {
  return std::min(n - 1, static_cast<std::size_t>(unitFromHash(h) * static_cast<double>(n)));
}

struct QrngFree {
  void operator()(gsl_qrng* q) const { gsl_qrng_free(q); }
};

PointSet sobolPoints(const DesignSettings& s, std::size_t dim, std::size_t first, std::size_t count) {
  if (dim > kSobolMaxDim)
    throw std::invalid_argument("Sobol' design: dimension " + std::to_string(dim) + " above GSL's limit of " +
                                std::to_string(kSobolMaxDim) + " (use Monte Carlo)");
  std::unique_ptr<gsl_qrng, QrngFree> q(gsl_qrng_alloc(gsl_qrng_sobol, static_cast<unsigned>(dim)));
  if (!q) throw std::bad_alloc();
  std::vector<double> x(dim);
  // GSL's generator starts at the sequence's point 1 (its first output is (1/2, ..., 1/2)): it
  // never returns point 0 = (0, ..., 0). The shifted design puts point 0 back in front, so that its
  // first 2^m points are the net of the whole sequence's first 2^m points; the unshifted design is
  // GSL's stream as it is. The sequence is generated in order: point i costs i Gray-code steps.
  const bool zeroFirst = s.sobol_digital_shift;
  std::size_t index = 0;  // of the next point `next` yields
  auto next = [&] {
    if (zeroFirst && index == 0) std::fill(x.begin(), x.end(), 0.0);
    else gsl_qrng_get(q.get(), x.data());
    ++index;
  };
  for (std::size_t i = 0; i < first; ++i) next();
  std::vector<std::uint32_t> shift(dim, 0);
  if (s.sobol_digital_shift)
    for (std::size_t k = 0; k < dim; ++k)
      shift[k] = static_cast<std::uint32_t>(hash3(s.seed, kTagSobolShift, k, 0) >> (64 - kSobolBits));
  PointSet p{count, dim, std::vector<double>(count * dim)};
  for (std::size_t i = 0; i < count; ++i) {
    next();
    for (std::size_t k = 0; k < dim; ++k) {
      if (s.sobol_digital_shift) {
        const auto xi = static_cast<std::uint32_t>(std::lround(x[k] * kSobolScale));
        // + 1/2: the point sits in the middle of its 2^-30 cell, strictly inside (0, 1); no
        // elementary box of the nets (side >= 2^-30) changes.
        p.u[i * dim + k] = (static_cast<double>(xi ^ shift[k]) + 0.5) / kSobolScale;
      } else {
        p.u[i * dim + k] = x[k];  // > 0: each 1-D projection of the sequence's first 2^m points
                                  // is {k / 2^m}, 0 only at point 0, which GSL does not return
      }
    }
  }
  return p;
}

PointSet lhsPoints(const DesignSettings& s, std::size_t dim, std::size_t first, std::size_t count) {
  const std::size_t n = s.lhs_points;
  if (n == 0) throw std::invalid_argument("Latin hypercube design: lhs_points (its fixed size N) is 0");
  if (first + count > n)
    throw std::invalid_argument("Latin hypercube design: points up to " + std::to_string(first + count) +
                                " asked of a design of fixed size " + std::to_string(n) +
                                " (an LHS of size N is not a prefix of a larger one: make a new design)");
  // The design depends on N: the seed is mixed with it.
  const std::uint64_t seed = hashCombine(s.seed, n);
  PointSet p{count, dim, std::vector<double>(count * dim)};
  std::vector<std::size_t> perm(n);
  for (std::size_t k = 0; k < dim; ++k) {
    // Column k: a Fisher-Yates permutation of the strata 0 .. N-1, drawn from counter hashes.
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    for (std::size_t m = n; m > 1; --m)
      std::swap(perm[m - 1], perm[indexFromHash(hash3(seed, kTagLhsPermutation, k, m), m)]);
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t row = first + i;
      const double jitter = unitFromHash(hash3(seed, kTagLhsJitter, row, k));
      p.u[i * dim + k] = (static_cast<double>(perm[row]) + jitter) / static_cast<double>(n);
    }
  }
  return p;
}

double stdNormalFromUnit(double za, double zb, double u) {
  // Inverse CDF on the truncated range [za, zb]. Above the mean the upper tail Q = 1 - P is used,
  // so that a range far in the upper tail keeps its precision (P would round to 1).
  if (za > 0) {
    const double qa = gsl_cdf_ugaussian_Q(za), qb = gsl_cdf_ugaussian_Q(zb);
    return gsl_cdf_ugaussian_Qinv(qa - u * (qa - qb));
  }
  const double pa = gsl_cdf_ugaussian_P(za), pb = gsl_cdf_ugaussian_P(zb);
  return gsl_cdf_ugaussian_Pinv(pa + u * (pb - pa));
}

double truncatedMass(double za, double zb) {
  if (za > 0) return gsl_cdf_ugaussian_Q(za) - gsl_cdf_ugaussian_Q(zb);
  return gsl_cdf_ugaussian_P(zb) - gsl_cdf_ugaussian_P(za);
}

}  // namespace

const char* designKindName(DesignKind k) {
  switch (k) {
    case DesignKind::MonteCarlo: return "monte_carlo";
    case DesignKind::LatinHypercube: return "latin_hypercube";
    case DesignKind::Sobol: return "sobol";
  }
  return "?";
}

double monteCarloUnit(std::uint64_t seed, std::size_t i, std::size_t k) {
  return unitFromHash(hash3(seed, kTagMonteCarlo, i, k));
}

std::uint64_t runSeed(std::uint64_t base, std::size_t run, std::size_t replicate) {
  return hash3(base, kTagRunSeed, run, replicate);
}

PointSet unitPoints(const DesignSettings& s, std::size_t dim, std::size_t first, std::size_t count) {
  if (dim == 0) throw std::invalid_argument("sample design: dimension 0");
  switch (s.kind) {
    case DesignKind::MonteCarlo: {
      PointSet p{count, dim, std::vector<double>(count * dim)};
      for (std::size_t i = 0; i < count; ++i)
        for (std::size_t k = 0; k < dim; ++k) p.u[i * dim + k] = monteCarloUnit(s.seed, first + i, k);
      return p;
    }
    case DesignKind::LatinHypercube: return lhsPoints(s, dim, first, count);
    case DesignKind::Sobol: return sobolPoints(s, dim, first, count);
  }
  throw std::invalid_argument("sample design: unknown kind");
}

std::size_t saltelliRuns(std::size_t d, std::size_t rows) { return rows * (d + 2); }

SaltelliRole saltelliRole(std::size_t d, std::size_t run) { return {run / (d + 2), run % (d + 2)}; }

std::size_t saltelliRun(std::size_t d, const SaltelliRole& role) {
  if (role.block >= d + 2) throw std::invalid_argument("Saltelli design: block beyond d + 2");
  return role.row * (d + 2) + role.block;
}

PointSet saltelliPoints(const DesignSettings& s, std::size_t d, std::size_t rows) {
  if (d == 0) throw std::invalid_argument("Saltelli design: no inputs");
  DesignSettings base = s;
  if (base.kind == DesignKind::LatinHypercube && base.lhs_points == 0) base.lhs_points = rows;
  const PointSet ab = unitPoints(base, 2 * d, 0, rows);
  PointSet p{saltelliRuns(d, rows), d, std::vector<double>(saltelliRuns(d, rows) * d)};
  for (std::size_t j = 0; j < rows; ++j)
    for (std::size_t block = 0; block < d + 2; ++block) {
      double* out = &p.u[saltelliRun(d, {j, block}) * d];
      for (std::size_t k = 0; k < d; ++k) {
        const double a = ab(j, k), b = ab(j, d + k);
        out[k] = block == kBlockA ? a : block == kBlockB ? b : (k == block - 2 ? b : a);
      }
    }
  return p;
}

InputDistribution uniformInput(double lo, double hi) {
  InputDistribution d;
  d.kind = InputDistribution::Kind::Uniform;
  d.lo = lo, d.hi = hi;
  validate(d);
  return d;
}

InputDistribution normalInput(double mu, double sd, double lo, double hi) {
  InputDistribution d;
  d.kind = InputDistribution::Kind::Normal;
  d.mu = mu, d.sd = sd, d.lo = lo, d.hi = hi;
  validate(d);
  return d;
}

InputDistribution logNormalInput(double mu, double sd, double lo, double hi) {
  InputDistribution d;
  d.kind = InputDistribution::Kind::LogNormal;
  d.mu = mu, d.sd = sd, d.lo = lo, d.hi = hi;
  validate(d);
  return d;
}

InputDistribution choiceInput(std::vector<double> values, std::vector<double> weights) {
  InputDistribution d;
  d.kind = InputDistribution::Kind::Choice;
  d.values = std::move(values), d.weights = std::move(weights);
  validate(d);
  return d;
}

void validate(const InputDistribution& d) {
  using K = InputDistribution::Kind;
  auto fail = [](const std::string& m) { throw std::invalid_argument("input distribution: " + m); };
  if (d.kind == K::Choice) {
    if (d.values.empty()) fail("choice without values");
    if (!d.weights.empty() && d.weights.size() != d.values.size())
      fail("choice with " + std::to_string(d.weights.size()) + " weights for " + std::to_string(d.values.size()) +
           " values");
    double sum = 0;
    for (double w : d.weights) {
      if (!(w >= 0) || !std::isfinite(w)) fail("choice weight negative or not finite");
      sum += w;
    }
    if (!d.weights.empty() && sum <= 0) fail("choice weights sum to 0");
    return;
  }
  if (std::isnan(d.lo) || std::isnan(d.hi) || !(d.lo < d.hi)) fail("empty range [lo, hi]");
  if (d.kind == K::Uniform) {
    if (!std::isfinite(d.lo) || !std::isfinite(d.hi)) fail("uniform with an infinite bound");
    return;
  }
  if (!std::isfinite(d.mu) || !(d.sd > 0) || !std::isfinite(d.sd)) fail("sd not positive or mu not finite");
  double lo = d.lo, hi = d.hi;
  if (d.kind == K::LogNormal) {
    if (d.lo < 0) fail("lognormal with lo < 0");
    lo = std::log(d.lo), hi = std::log(d.hi);  // log(0) = -inf: untruncated below
  }
  if (!(truncatedMass((lo - d.mu) / d.sd, (hi - d.mu) / d.sd) > 0))
    fail("no probability mass in [lo, hi] (truncation too far in the tail)");
}

double fromUnit(const InputDistribution& d, double u) {
  using K = InputDistribution::Kind;
  if (!(u >= 0 && u <= 1)) throw std::invalid_argument("fromUnit: u outside [0, 1]");
  switch (d.kind) {
    case K::Uniform: return u == 1 ? d.hi : std::clamp(d.lo + u * (d.hi - d.lo), d.lo, d.hi);
    case K::Normal:
    case K::LogNormal: {
      // The bounds exactly at u = 0 and 1; inside, the inverse CDF clamped, since rounding in
      // P(za) + u (P(zb) - P(za)) may step a last ulp over a bound.
      if (u == 0) return d.lo;
      if (u == 1) return d.hi;
      const bool lg = d.kind == K::LogNormal;
      const double lo = lg ? std::log(d.lo) : d.lo, hi = lg ? std::log(d.hi) : d.hi;
      const double z = stdNormalFromUnit((lo - d.mu) / d.sd, (hi - d.mu) / d.sd, u);
      const double x = d.mu + d.sd * z;
      return std::clamp(lg ? std::exp(x) : x, d.lo, d.hi);
    }
    case K::Choice: {
      const std::size_t n = d.values.size();
      double total = 0;
      for (std::size_t k = 0; k < n; ++k) total += d.weights.empty() ? 1.0 : d.weights[k];
      double cum = 0;
      for (std::size_t k = 0; k < n; ++k) {
        cum += d.weights.empty() ? 1.0 : d.weights[k];
        if (u * total < cum) return d.values[k];
      }
      // u = 1, or rounding of the cumulative sum: the last value of positive weight.
      for (std::size_t k = n; k-- > 0;)
        if (d.weights.empty() || d.weights[k] > 0) return d.values[k];
      return d.values.back();
    }
  }
  throw std::invalid_argument("fromUnit: unknown distribution");
}

PointSet toInputs(const std::vector<InputDistribution>& inputs, const PointSet& p) {
  if (inputs.size() != p.dim)
    throw std::invalid_argument("toInputs: " + std::to_string(inputs.size()) + " distributions for points of dimension " +
                                std::to_string(p.dim));
  PointSet x{p.count, p.dim, std::vector<double>(p.u.size())};
  for (std::size_t i = 0; i < p.count; ++i)
    for (std::size_t k = 0; k < p.dim; ++k) x.u[i * p.dim + k] = fromUnit(inputs[k], p(i, k));
  return x;
}

}  // namespace riser::sampling
