#pragma once
//! Counter-based random numbers (Random123 Philox4x32-10). Every draw is a pure function of
//! (seed, stream, step, a, b): no generator state is carried, so results do not depend on thread
//! count or on the order in which cells are processed, and a checkpoint needs only the step.
#include <Random123/philox.h>

#include <array>
#include <cstddef>
#include <cstdint>

namespace riser {

// The stream is part of every counter, so the numbers are fixed (renumbering one would change
// every realization that draws from it): Geometry = 2 is reserved (the Nanbu contact geometry comes
// from words 2-3 of the candidate block). NTC draws its candidate pair from NtcPair, the
// acceptance of the pair from NtcAccept and the contact geometry of an accepted pair from
// NtcContact, each keyed by (step, cell, candidate).
enum class Stream : std::uint32_t {
  Inject = 0,
  Candidate = 1,
  Geometry = 2,
  Initial = 3,
  NtcPair = 4,
  NtcAccept = 5,
  NtcContact = 6
};

class CounterRng {
 public:
  explicit CounterRng(std::uint64_t seed) : key_{{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}} {}
  //! Four 32-bit words for counter (stream, step, a, b).
  std::array<std::uint32_t, 4> block(Stream s, std::uint64_t step, std::uint32_t a, std::uint32_t b) const {
    // Word 0 holds the stream in bits 0-7 and bits 32-55 of the step in bits 8-31, word 1 the low
    // 32 bits of the step: 56 bits of step. The scene refuses more than 1e12 steps (parseScene)
    // and a Simulation 2^40 or more, so every step of a run has its own counters.
    r123::Philox4x32::ctr_type c = {{static_cast<std::uint32_t>(s) | (static_cast<std::uint32_t>(step >> 32) << 8),
                                     static_cast<std::uint32_t>(step), a, b}};
    auto r = gen_(c, key_);
    return {r.v[0], r.v[1], r.v[2], r.v[3]};
  }
  //! The blocks of the counters (s, step, a, b0 + q) for q = 0 .. n-1, word j of block q in
  //! w[j][q]: bitwise the same values as block(), computed as one loop over the batch with no
  //! dependence between its elements, so the compiler vectorises it (and the processor overlaps
  //! the ten dependent rounds of different blocks). The DSMC draws one block per particle of a
  //! cell; done one at a time between branches, Philox was 40 % of the collision phase.
  void blocks(Stream s, std::uint64_t step, std::uint32_t a, std::uint32_t b0, std::size_t n,
              std::uint32_t* const w[4]) const {
    const std::uint32_t c0 = static_cast<std::uint32_t>(s) | (static_cast<std::uint32_t>(step >> 32) << 8);
    const std::uint32_t c1 = static_cast<std::uint32_t>(step);
    philoxBatch(c0, c1, a, b0, n, key_.v[0], key_.v[1], w[0], w[1], w[2], w[3]);
  }
  //! Uniform double in [0, 1) from two words (53 bits).
  //! ((hi 2^32 + lo) >> 11) 2^-53, computed as hi 2^21 + (lo >> 11) in double (every step exact,
  //! so the same value) with 32-bit conversions only: loops of draws then vectorise (there is
  //! no 64-bit integer conversion before AVX-512).
  static double uniform(std::uint32_t hi, std::uint32_t lo) {
    const double h = static_cast<double>(static_cast<std::int32_t>(hi ^ 0x80000000u)) + 2147483648.0;
    const double l = static_cast<double>(static_cast<std::int32_t>(lo >> 11));
    return (h * 2097152.0 + l) * 0x1.0p-53;
  }
  //! Two uniforms in [0, 1) for counter (stream, step, a, b).
  std::array<double, 2> uniform2(Stream s, std::uint64_t step, std::uint32_t a, std::uint32_t b) const {
    auto w = block(s, step, a, b);
    return {uniform(w[0], w[1]), uniform(w[2], w[3])};
  }

 private:
  // Philox4x32-10 (Salmon et al. 2011; the rounds and constants of Random123's philox.h) over
  // counters {c0, c1, c2, b0 + q}: eight counters per AVX2 register where the processor has it
  // (chosen once at run time), one at a time otherwise. Integer arithmetic: both give the same bits.
  static void philoxBatch(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2, std::uint32_t b0, std::size_t n,
                          std::uint32_t k0, std::uint32_t k1, std::uint32_t* o0, std::uint32_t* o1, std::uint32_t* o2,
                          std::uint32_t* o3);
  r123::Philox4x32::key_type key_;
  r123::Philox4x32 gen_;
};

}  // namespace riser
