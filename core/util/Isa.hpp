#pragma once
//! The instruction-set paths of the hot kernels (docs/DETERMINISM.md, "Instruction-set paths"):
//! every kernel is compiled three times, for the x86-64 baseline, for AVX2 and for AVX-512, and the
//! path is chosen once per process, the widest the processor has, or the one RISER_ISA names
//! (`baseline`, `avx2`, `avx512`: for tests and the bench). The build has no FMA contraction and no
//! fast-math, so the three paths do the same IEEE operations in the same order and give the same
//! bits; a test runs the golden cases on each.
//!
//! A kernel is written once as an always-inline body (a function or a member function);
//! IsaEntry<&body> compiles its three entry points (the body and what it inlines take the entry
//! point's instruction set) and `pick()` returns the active one. With RISER_NO_CLONES (the
//! sanitizer presets) only the baseline is compiled and every path runs it: an instrumented build
//! of all the move kernels' variants is too slow (docs/HARDENING.md).
#include <string>

namespace riser {

enum class Isa { Baseline = 0, Avx2 = 1, Avx512 = 2 };

//! The path of this process: RISER_ISA if set, else the widest the processor supports. Throws
//! SceneError naming RISER_ISA for a value that is not a path's name or a path this processor
//! cannot run. Decided on the first call; thread-safe.
Isa activeIsa();
//! "baseline", "avx2", "avx512".
const char* isaName(Isa isa);
//! Whether this processor can run the path.
bool isaSupported(Isa isa);

//! The entry point of the active path among the three compiled ones.
template <class Fn>
Fn pickIsa(Fn baseline, Fn avx2, Fn avx512) {
  switch (activeIsa()) {
    case Isa::Avx512:
      return avx512;
    case Isa::Avx2:
      return avx2;
    default:
      return baseline;
  }
}

}  // namespace riser

#if defined(RISER_NO_CLONES) || !defined(__x86_64__)
#define RISER_ONE_ISA 1
#define RISER_TARGET_AVX2
#define RISER_TARGET_AVX512
#else
#define RISER_ONE_ISA 0
#define RISER_TARGET_AVX2 [[gnu::target("avx2")]]
// 512-bit vectors (GCC's generic tuning would keep AVX-512 code at 256 bits).
#define RISER_TARGET_AVX512 [[gnu::target("avx512f,avx512vl,avx512dq,avx512bw,avx2,prefer-vector-width=512")]]
#endif

namespace riser {

template <auto Body>
struct IsaEntry;

//! The three entry points of a free function `Body`.
template <class R, class... A, R (*Body)(A...)>
struct IsaEntry<Body> {
  using Fn = R (*)(A...);
  static R baseline(A... a) { return Body(a...); }
#if RISER_ONE_ISA
  static R avx2(A... a) { return baseline(a...); }
  static R avx512(A... a) { return baseline(a...); }
#else
  RISER_TARGET_AVX2 static R avx2(A... a) { return Body(a...); }
  RISER_TARGET_AVX512 static R avx512(A... a) { return Body(a...); }
#endif
  static Fn pick() { return pickIsa<Fn>(&baseline, &avx2, &avx512); }
};

//! The three entry points of a member function `Body` of C, taking the object first.
template <class C, class R, class... A, R (C::*Body)(A...)>
struct IsaEntry<Body> {
  using Fn = R (*)(C&, A...);
  static R baseline(C& c, A... a) { return (c.*Body)(a...); }
#if RISER_ONE_ISA
  static R avx2(C& c, A... a) { return baseline(c, a...); }
  static R avx512(C& c, A... a) { return baseline(c, a...); }
#else
  RISER_TARGET_AVX2 static R avx2(C& c, A... a) { return (c.*Body)(a...); }
  RISER_TARGET_AVX512 static R avx512(C& c, A... a) { return (c.*Body)(a...); }
#endif
  static Fn pick() { return pickIsa<Fn>(&baseline, &avx2, &avx512); }
};

//! Call the active path's entry point of Body (chosen on the first call).
template <auto Body, class... A>
inline decltype(auto) runIsa(A&&... a) {
  static const auto fn = IsaEntry<Body>::pick();
  return fn(static_cast<A&&>(a)...);
}

}  // namespace riser
