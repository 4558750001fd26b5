// Counter-based random numbers (core/particles/Rng.hpp). Reference: Random123's own
// Philox4x32-10 (philox.h, Salmon et al. 2011): the batched form the DSMC uses must give the
// same bits as one r123::Philox4x32 call per counter, or results would depend on batching.
#include <gtest/gtest.h>

#include <Random123/philox.h>

#include <cstdint>
#include <vector>

#include "core/particles/Rng.hpp"

namespace {

using riser::CounterRng;
using riser::Stream;

// Random123 directly, with the counter layout documented in Rng.hpp.
std::array<std::uint32_t, 4> reference(std::uint64_t seed, Stream s, std::uint64_t step, std::uint32_t a,
                                       std::uint32_t b) {
  r123::Philox4x32 gen;
  r123::Philox4x32::key_type key = {{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
  r123::Philox4x32::ctr_type c = {{static_cast<std::uint32_t>(s) | (static_cast<std::uint32_t>(step >> 32) << 8),
                                   static_cast<std::uint32_t>(step), a, b}};
  auto r = gen(c, key);
  return {r.v[0], r.v[1], r.v[2], r.v[3]};
}

TEST(CounterRng, BlockIsRandom123Philox4x32_10) {
  const std::uint64_t seed = 0x123456789abcdefULL;
  CounterRng rng(seed);
  for (std::uint32_t b = 0; b < 1000; b += 37)
    EXPECT_EQ(rng.block(Stream::Candidate, 12345, 7, b), reference(seed, Stream::Candidate, 12345, 7, b));
}

TEST(CounterRng, BatchEqualsOneBlockPerCounterBitwise) {
  // Lengths around the vector widths (remainder loops), a step above 2^32, counters that wrap
  // past 2^32 within the batch, and two seeds.
  for (std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{0xfedcba9876543210ULL}}) {
    CounterRng rng(seed);
    for (std::size_t n : {std::size_t{1}, std::size_t{3}, std::size_t{7}, std::size_t{8}, std::size_t{17},
                          std::size_t{64}, std::size_t{1001}}) {
      for (std::uint32_t b0 : {0u, (5u << 20), 0xfffffff0u}) {
        const std::uint64_t step = (std::uint64_t{3} << 32) + 99;
        std::vector<std::uint32_t> w0(n), w1(n), w2(n), w3(n);
        std::uint32_t* w[4] = {w0.data(), w1.data(), w2.data(), w3.data()};
        rng.blocks(Stream::Candidate, step, 42, b0, n, w);
        for (std::size_t q = 0; q < n; ++q) {
          auto ref = reference(seed, Stream::Candidate, step, 42, b0 + static_cast<std::uint32_t>(q));
          ASSERT_EQ(w0[q], ref[0]) << "n " << n << " b0 " << b0 << " q " << q;
          ASSERT_EQ(w1[q], ref[1]);
          ASSERT_EQ(w2[q], ref[2]);
          ASSERT_EQ(w3[q], ref[3]);
        }
      }
    }
  }
}

TEST(CounterRng, UniformIsTheTop53BitsOfTheTwoWords) {
  // The definition: the 64-bit word (hi, lo) shifted to 53 bits, times 2^-53.
  CounterRng rng(77);
  for (std::uint32_t b = 0; b < 20000; ++b) {
    auto w = rng.block(Stream::Candidate, 5, 1, b);
    for (int j = 0; j < 4; j += 2) {
      const std::uint64_t u = (static_cast<std::uint64_t>(w[j]) << 32) | w[j + 1];
      ASSERT_EQ(CounterRng::uniform(w[j], w[j + 1]), static_cast<double>(u >> 11) * 0x1.0p-53);
    }
  }
  for (std::uint32_t hi : {0u, 1u, 0x7fffffffu, 0x80000000u, 0xfffffffeu, 0xffffffffu})
    for (std::uint32_t lo : {0u, 2047u, 2048u, 0x80000000u, 0xffffffffu}) {
      const std::uint64_t u = (static_cast<std::uint64_t>(hi) << 32) | lo;
      ASSERT_EQ(CounterRng::uniform(hi, lo), static_cast<double>(u >> 11) * 0x1.0p-53) << hi << " " << lo;
    }
}

TEST(CounterRng, UniformIsIn01With53Bits) {
  EXPECT_EQ(CounterRng::uniform(0, 0), 0.0);
  EXPECT_LT(CounterRng::uniform(0xffffffffu, 0xffffffffu), 1.0);
  EXPECT_EQ(CounterRng::uniform(0xffffffffu, 0xffffffffu), 1.0 - 0x1.0p-53);
}

}  // namespace
