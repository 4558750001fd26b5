// Batched Philox4x32-10 (see Rng.hpp). The AVX2 and AVX-512 paths compute the 32 x 32 -> 64-bit
// products of the even and odd lanes with vpmuludq and recombine the high halves; they are checked
// against Random123 for every remainder length on every path (tests/core/test_rng.cpp).
#include "core/particles/Rng.hpp"

#include <immintrin.h>

#include "core/util/Isa.hpp"

namespace riser {

namespace {

constexpr std::uint32_t M0 = 0xD2511F53u, M1 = 0xCD9E8D57u, W0 = 0x9E3779B9u, W1 = 0xBB67AE85u;

void philoxScalar(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2, std::uint32_t b0, std::size_t from,
                  std::size_t n, std::uint32_t k0, std::uint32_t k1, std::uint32_t* o0, std::uint32_t* o1,
                  std::uint32_t* o2, std::uint32_t* o3) {
  for (std::size_t q = from; q < n; ++q) {
    std::uint32_t x0 = c0, x1 = c1, x2 = c2, x3 = b0 + static_cast<std::uint32_t>(q);
    std::uint32_t key0 = k0, key1 = k1;
    for (int r = 0; r < 10; ++r) {
      const std::uint64_t p0 = static_cast<std::uint64_t>(M0) * x0;
      const std::uint64_t p1 = static_cast<std::uint64_t>(M1) * x2;
      const std::uint32_t y0 = static_cast<std::uint32_t>(p1 >> 32) ^ x1 ^ key0;
      const std::uint32_t y2 = static_cast<std::uint32_t>(p0 >> 32) ^ x3 ^ key1;
      x1 = static_cast<std::uint32_t>(p1);
      x3 = static_cast<std::uint32_t>(p0);
      x0 = y0;
      x2 = y2;
      key0 += W0;
      key1 += W1;
    }
    o0[q] = x0, o1[q] = x1, o2[q] = x2, o3[q] = x3;
  }
}

// High 32 bits of the eight lane products x * m.
[[gnu::target("avx2")]] inline __m256i mulhi32(__m256i x, __m256i m) {
  const __m256i even = _mm256_srli_epi64(_mm256_mul_epu32(x, m), 32);        // lanes 0, 2, ... in low halves
  const __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(x, 32), m);         // lanes 1, 3, ... in high halves
  return _mm256_blend_epi32(even, odd, 0xAA);
}

// Sixteen counters per iteration, as two independent groups of eight, so that the processor
// overlaps the latency of one group's multiplies with the other's.
[[gnu::target("avx2")]] std::size_t philoxAvx2(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2,
                                                std::uint32_t b0, std::size_t n, std::uint32_t k0, std::uint32_t k1,
                                                std::uint32_t* o0, std::uint32_t* o1, std::uint32_t* o2,
                                                std::uint32_t* o3) {
  constexpr int G = 2;
  const __m256i m0 = _mm256_set1_epi32(static_cast<int>(M0)), m1 = _mm256_set1_epi32(static_cast<int>(M1));
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t q = 0;
  for (; q + 8 * G <= n; q += 8 * G) {
    __m256i x0[G], x1[G], x2[G], x3[G];
    for (int g = 0; g < G; ++g) {
      x0[g] = _mm256_set1_epi32(static_cast<int>(c0));
      x1[g] = _mm256_set1_epi32(static_cast<int>(c1));
      x2[g] = _mm256_set1_epi32(static_cast<int>(c2));
      x3[g] = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(b0 + static_cast<std::uint32_t>(q + 8 * g))), lane);
    }
    std::uint32_t key0 = k0, key1 = k1;
    for (int r = 0; r < 10; ++r) {
      const __m256i kk0 = _mm256_set1_epi32(static_cast<int>(key0)), kk1 = _mm256_set1_epi32(static_cast<int>(key1));
      for (int g = 0; g < G; ++g) {
        const __m256i hi0 = mulhi32(x0[g], m0), lo0 = _mm256_mullo_epi32(x0[g], m0);
        const __m256i hi1 = mulhi32(x2[g], m1), lo1 = _mm256_mullo_epi32(x2[g], m1);
        x0[g] = _mm256_xor_si256(_mm256_xor_si256(hi1, x1[g]), kk0);
        x2[g] = _mm256_xor_si256(_mm256_xor_si256(hi0, x3[g]), kk1);
        x1[g] = lo1;
        x3[g] = lo0;
      }
      key0 += W0;
      key1 += W1;
    }
    for (int g = 0; g < G; ++g) {
      const std::size_t at = q + 8 * g;
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(o0 + at), x0[g]);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(o1 + at), x1[g]);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(o2 + at), x2[g]);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(o3 + at), x3[g]);
    }
  }
  return q;
}

// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_epi32(), which its own
// -Wuninitialized then reports where they are inlined (GCC bug 105593): a false positive, off here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// High 32 bits of the sixteen lane products x * m.
[[gnu::target("avx512f")]] inline __m512i mulhi32x16(__m512i x, __m512i m) {
  const __m512i even = _mm512_srli_epi64(_mm512_mul_epu32(x, m), 32);
  const __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(x, 32), m);
  return _mm512_mask_blend_epi32(static_cast<__mmask16>(0xAAAA), even, odd);
}

// G groups of sixteen counters from q on, the groups interleaved as in the AVX2 path.
template <int G>
[[gnu::target("avx512f")]] inline void philoxGroups512(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2,
                                                       std::uint32_t b0, std::size_t q, std::uint32_t k0,
                                                       std::uint32_t k1, std::uint32_t* o0, std::uint32_t* o1,
                                                       std::uint32_t* o2, std::uint32_t* o3) {
  const __m512i m0 = _mm512_set1_epi32(static_cast<int>(M0)), m1 = _mm512_set1_epi32(static_cast<int>(M1));
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  __m512i x0[G], x1[G], x2[G], x3[G];
  for (int g = 0; g < G; ++g) {
    x0[g] = _mm512_set1_epi32(static_cast<int>(c0));
    x1[g] = _mm512_set1_epi32(static_cast<int>(c1));
    x2[g] = _mm512_set1_epi32(static_cast<int>(c2));
    x3[g] = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(b0 + static_cast<std::uint32_t>(q + 16 * g))), lane);
  }
  std::uint32_t key0 = k0, key1 = k1;
  for (int r = 0; r < 10; ++r) {
    const __m512i kk0 = _mm512_set1_epi32(static_cast<int>(key0)), kk1 = _mm512_set1_epi32(static_cast<int>(key1));
    for (int g = 0; g < G; ++g) {
      const __m512i hi0 = mulhi32x16(x0[g], m0), lo0 = _mm512_mullo_epi32(x0[g], m0);
      const __m512i hi1 = mulhi32x16(x2[g], m1), lo1 = _mm512_mullo_epi32(x2[g], m1);
      x0[g] = _mm512_xor_si512(_mm512_xor_si512(hi1, x1[g]), kk0);
      x2[g] = _mm512_xor_si512(_mm512_xor_si512(hi0, x3[g]), kk1);
      x1[g] = lo1;
      x3[g] = lo0;
    }
    key0 += W0;
    key1 += W1;
  }
  for (int g = 0; g < G; ++g) {
    const std::size_t at = q + 16 * g;
    _mm512_storeu_si512(o0 + at, x0[g]);
    _mm512_storeu_si512(o1 + at, x1[g]);
    _mm512_storeu_si512(o2 + at, x2[g]);
    _mm512_storeu_si512(o3 + at, x3[g]);
  }
}

// The same rounds on sixteen lanes: 32 counters per iteration, then one group of sixteen (the
// collision pass pads its batches to a multiple of sixteen).
[[gnu::target("avx512f")]] std::size_t philoxAvx512(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2,
                                                    std::uint32_t b0, std::size_t n, std::uint32_t k0, std::uint32_t k1,
                                                    std::uint32_t* o0, std::uint32_t* o1, std::uint32_t* o2,
                                                    std::uint32_t* o3) {
  std::size_t q = 0;
  for (; q + 32 <= n; q += 32) philoxGroups512<2>(c0, c1, c2, b0, q, k0, k1, o0, o1, o2, o3);
  for (; q + 16 <= n; q += 16) philoxGroups512<1>(c0, c1, c2, b0, q, k0, k1, o0, o1, o2, o3);
  return q;
}
#pragma GCC diagnostic pop

}  // namespace

void CounterRng::philoxBatch(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2, std::uint32_t b0, std::size_t n,
                             std::uint32_t k0, std::uint32_t k1, std::uint32_t* o0, std::uint32_t* o1,
                             std::uint32_t* o2, std::uint32_t* o3) {
  std::size_t done = 0;
#if !RISER_ONE_ISA
  static const Isa isa = activeIsa();
  if (isa == Isa::Avx512)
    done = philoxAvx512(c0, c1, c2, b0, n, k0, k1, o0, o1, o2, o3);
  else if (isa == Isa::Avx2)
    done = philoxAvx2(c0, c1, c2, b0, n, k0, k1, o0, o1, o2, o3);
#endif
  philoxScalar(c0, c1, c2, b0, done, n, k0, k1, o0, o1, o2, o3);
}

}  // namespace riser
