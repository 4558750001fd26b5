#pragma once
//! Counter-based random numbers (Random123 Philox4x32-10). Every draw is a pure function of
//! (seed, stream, step, a, b): no generator state is carried, so results do not depend on thread
//! count or on the order in which cells are processed, and a checkpoint needs only the step.
#include <Random123/philox.h>

#include <array>
#include <cstdint>

namespace riser {

enum class Stream : std::uint32_t { Inject = 0, Candidate = 1, Geometry = 2, Initial = 3, NtcPair = 4, NtcGeometry = 5 };

class CounterRng {
 public:
  explicit CounterRng(std::uint64_t seed) : key_{{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}} {}
  //! Four 32-bit words for counter (stream, step, a, b).
  std::array<std::uint32_t, 4> block(Stream s, std::uint64_t step, std::uint32_t a, std::uint32_t b) const {
    // The step occupies 32 bits of the counter; runs longer than 2^32 steps are refused at load.
    r123::Philox4x32::ctr_type c = {{static_cast<std::uint32_t>(s) | (static_cast<std::uint32_t>(step >> 32) << 8),
                                     static_cast<std::uint32_t>(step), a, b}};
    auto r = gen_(c, key_);
    return {r.v[0], r.v[1], r.v[2], r.v[3]};
  }
  //! Uniform double in [0, 1) from two words (53 bits).
  static double uniform(std::uint32_t hi, std::uint32_t lo) {
    std::uint64_t u = (static_cast<std::uint64_t>(hi) << 32) | lo;
    return static_cast<double>(u >> 11) * 0x1.0p-53;
  }
  //! Two uniforms in [0, 1) for counter (stream, step, a, b).
  std::array<double, 2> uniform2(Stream s, std::uint64_t step, std::uint32_t a, std::uint32_t b) const {
    auto w = block(s, step, a, b);
    return {uniform(w[0], w[1]), uniform(w[2], w[3])};
  }

 private:
  r123::Philox4x32::key_type key_;
  r123::Philox4x32 gen_;
};

}  // namespace riser
