#pragma once
//! Function multi-versioning of the hot kernels: an AVX2 clone chosen when the program loads,
//! beside the baseline (both give the same bits: docs/DETERMINISM.md). With RISER_NO_CLONES (set
//! by the sanitizer preset) only the baseline is compiled: the same source, and an instrumented
//! build of the move kernel's clones for every term mask and integrator took over 25 minutes.
#if defined(RISER_NO_CLONES)
#define RISER_AVX2_CLONES
#else
#define RISER_AVX2_CLONES [[gnu::target_clones("avx2", "default")]]
#endif
