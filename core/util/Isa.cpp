#include "core/util/Isa.hpp"

#include <cstdlib>
#include <string>

#include "core/util/Errors.hpp"

namespace riser {

namespace {

Isa decideIsa() {
#if defined(__x86_64__)
  __builtin_cpu_init();  // a static initialiser may run before libgcc's own CPU detection
#endif
  const char* env = std::getenv("RISER_ISA");
  if (!env || !*env) {
    for (Isa isa : {Isa::Avx512, Isa::Avx2})
      if (isaSupported(isa)) return isa;
    return Isa::Baseline;
  }
  const std::string want = env;
  for (Isa isa : {Isa::Baseline, Isa::Avx2, Isa::Avx512}) {
    if (want != isaName(isa)) continue;
    if (!isaSupported(isa))
      throw SceneError(std::string("environment variable RISER_ISA = '") + want +
                       "': this processor cannot run that path (it runs: baseline" +
                       (isaSupported(Isa::Avx2) ? ", avx2" : "") + ")");
    return isa;
  }
  throw SceneError("environment variable RISER_ISA = '" + want + "': expected baseline, avx2 or avx512");
}

}  // namespace

bool isaSupported(Isa isa) {
#if defined(__x86_64__)
  __builtin_cpu_init();
  switch (isa) {
    case Isa::Baseline:
      return true;
    case Isa::Avx2:
      return __builtin_cpu_supports("avx2") != 0;
    case Isa::Avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx2");
  }
  return false;
#else
  return isa == Isa::Baseline;
#endif
}

const char* isaName(Isa isa) {
  switch (isa) {
    case Isa::Avx2:
      return "avx2";
    case Isa::Avx512:
      return "avx512";
    default:
      return "baseline";
  }
}

Isa activeIsa() {
  // Checked in every build (a bad RISER_ISA is an error); a build with one path runs only that.
  static const Isa isa = decideIsa();
  return RISER_ONE_ISA ? Isa::Baseline : isa;
}

}  // namespace riser
