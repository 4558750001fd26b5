#!/usr/bin/env bash
# The step's instructions by phase and operation (docs/PERFORMANCE.md, "Profile of the step at
# 4633588"): callgrind on `riser bench reference`, counting only Simulation::step() (the checkpoint
# load and the state making are not counted), then a table per particle-step. Instruction counts are
# deterministic, so they resolve differences of well under 1 % on a loaded machine, unlike timings.
#
# usage: bench/profile_step.sh BUILD_DIR [STEPS [riser bench args...]]
#   BUILD_DIR  a build with -O3 and -g, e.g.
#                cmake -S . -B ../prof-build -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#                  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O3 -g -DNDEBUG" -DRISER_BUILD_TESTS=OFF -DRISER_BUILD_BENCH=OFF
#                cmake --build ../prof-build -j1 --target riser
#   STEPS      steps under callgrind (default 100: about 15 s on the reference state)
#   args       passed to the bench: --checkpoint FILE (another developed state), --set key=value
# env: OUT=DIR for callgrind.out and the logs (default /tmp/riser-profile); PROBE=1 also compiles a
# small program against BUILD_DIR's riser_core (in OUT, not in the project) that prints the DSMC
# workload of the same steps: particles, sub-cycled cells, sum of N x sub-cycles, collisions.
# Needs valgrind, objdump and python3. The line numbers of the operations are those of core/ at
# 4633588 (Move.cpp, Nanbu.cpp): check them in profile_step's rules after editing those files.
set -euo pipefail
BUILD=${1:?usage: bench/profile_step.sh BUILD_DIR [STEPS [bench args...]]}
STEPS=${2:-100}
shift $(( $# >= 2 ? 2 : 1 ))
RISER=$BUILD/bin/riser
OUT=${OUT:-/tmp/riser-profile}
mkdir -p "$OUT"
[ -x "$RISER" ] || { echo "not found: $RISER (build the riser target with -O3 -g)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 2; }

# The developed state first, natively (under valgrind its making would take 50x longer).
nice -n 19 "$RISER" bench reference --steps 1 --variants false "$@" > "$OUT/native.log"
nice -n 19 valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file="$OUT/callgrind.out" \
  --toggle-collect='riser::Simulation::step()' \
  "$RISER" bench reference --steps "$STEPS" --variants false --threads 1 "$@" > "$OUT/bench.log" 2>&1
grep -E '^(checkpoint|reference|particles)' "$OUT/bench.log"
MEAN=$(sed -n 's/^particles (mean): \([0-9]*\).*/\1/p' "$OUT/bench.log")
PS=$(( MEAN * STEPS ))

cat > "$OUT/profile_step.py" <<'PYEOF'
#!/usr/bin/env python3
"""The step's instructions by phase and operation from a callgrind profile of `riser bench reference`
(bench/profile_step.sh writes it, --dump-instr=yes). Self costs per (function, source line), inlined
headers resolved; a call into a shared library (libm, libc) is charged, inclusive, to the calling
line. Usage: profile_step.py CALLGRIND.OUT PARTICLE_STEPS RISER_BINARY"""
import collections, re, subprocess, sys

out, ps, binary = sys.argv[1], float(sys.argv[2]), sys.argv[3]
main = binary.split('/')[-1]

def pos(tok, cur):
    if tok == '*': return cur
    if tok[0] in '+-':
        v = int(tok[1:], 16) if tok[1:].startswith('0x') else int(tok[1:])
        return cur + v if tok[0] == '+' else cur - v
    return int(tok, 16) if tok.startswith('0x') else int(tok)

def read(path):
    names, files, objs = {}, {}, {}
    def nm(tab, s):
        m = re.match(r'\((\d+)\)(?: (.*))?', s)
        if not m: return s
        if m.group(2) is not None: tab[m.group(1)] = m.group(2)
        return tab.get(m.group(1), s)
    lines = collections.Counter()    # (fn, file, line) -> Ir, main binary only
    instrs = collections.defaultdict(collections.Counter)  # fn -> address -> Ir
    calls = collections.Counter()    # callee -> number of calls
    fl = fi = fn = ob = cob = cfn = None
    addr = line = 0; npos = 1; call = False
    ismain = lambda o: o is not None and o.split('/')[-1] == main
    for raw in open(path):
        s = raw.rstrip('\n')
        if not s: continue
        c = s[0]
        if c.isdigit() or c in '+-*':
            t = s.split()
            if npos == 2: addr = pos(t[0], addr); line = pos(t[1], line); ir = int(t[2]) if len(t) > 2 else 0
            else: line = pos(t[0], line); ir = int(t[1]) if len(t) > 1 else 0
            if call:
                call = False
                if ismain(ob) and not ismain(cob or ob): lines[(fn, 'LIB:' + (cfn or '?'), line)] += ir
                cob = None
                continue
            if ismain(ob):
                lines[(fn, fi or fl, line)] += ir
                if npos == 2: instrs[fn][addr] += ir
            continue
        if s.startswith('positions:'): npos = len(s.split()) - 1
        elif s.startswith('ob='): ob = nm(objs, s[3:])
        elif s.startswith('cob='): cob = nm(objs, s[4:])
        elif s.startswith('fl='): fl = nm(files, s[3:]); fi = None
        elif s.startswith(('fi=', 'fe=')): fi = nm(files, s[3:])
        elif s.startswith('fn='): fn = nm(names, s[3:]); fi = None
        elif s.startswith('cfn='): cfn = nm(names, s[4:])
        elif s.startswith(('cfi=', 'cfl=')): nm(files, s[4:])
        elif s.startswith('calls='): call = True; calls[cfn] += int(s[6:].split()[0])
    return lines, instrs, calls

lines, instrs, calls = read(out)
lines = collections.Counter({k: v for k, v in lines.items()
                             if not (k[1].startswith('LIB:') and k[0] in ('(below main)', 'main') or k[0] is None)})
total = sum(v for k, v in lines.items())

def L(a, b): return lambda ln: a <= ln <= b
ANY = lambda ln: True
MK, NB = r'moveKernel', r'collideNanbu.*lambda'
# (phase, operation, function, file, lines): the first rule that matches takes the cost. Line
# numbers are those of core/ at 4633588 (Move.cpp, Nanbu.cpp): re-check them after an edit there.
rules = [
  ('move', 'wall path (crossing time, impulse, re-evaluated step)', MK, r'WallContact|Collision\.hpp|Integrators', ANY),
  ('move', 'wall path (crossing time, impulse, re-evaluated step)', MK, r'Move\.cpp', L(176, 208)),
  ('move', 'wall path (crossing time, impulse, re-evaluated step)', MK, r'Move\.cpp', L(314, 316)),
  ('move', 'vector pass: drag law (Re, C_D Re by selects)', MK, r'Drag\.hpp', ANY),
  ('move', 'vector pass: Magnus and Saffman lift', MK, r'Lift\.hpp', ANY),
  ('move', 'vector pass: torque law', MK, r'Torque\.hpp', ANY),
  ('move', 'vector pass: Vec3 arithmetic (|u_R|, |w_R|, sums, Euler update)', MK, r'Vec3\.hpp', ANY),
  ('move', 'vector pass: force evaluation glue (LocalForces::eval)', MK, r'Move\.cpp', L(75, 106)),
  ('move', 'vector pass: loads, block stores, new positions', MK, r'Move\.cpp', L(297, 305)),
  ('move', 'scalar pass: force sums per cell (the force deposit, nearest weighting)', MK, r'Move\.cpp', L(309, 309)),
  ('move', 'scalar pass: wall test (y1 < ylo || y1 > yhi)', MK, r'Move\.cpp', L(174, 175)),
  ('move', 'scalar pass: state stores (y, z, v, w)', MK, r'Move\.cpp', L(214, 217)),
  ('move', 'scalar pass: finiteness accumulator', MK, r'Move\.cpp', L(220, 220)),
  ('move', 'scalar pass: classification for the sort (cell, departures, counts)', MK, r'CellIndex\.hpp', ANY),
  ('move', 'scalar pass: classification for the sort (cell, departures, counts)', MK, r'Move\.cpp', L(221, 223)),
  ('move', 'scalar pass: loop, block reloads', MK, r'Move\.cpp', L(307, 313)),
  ('move', 'per cell: gas-field gathers (u, curl, root shear), block set-up, force store', MK, r'Move\.cpp', L(60, 74)),
  ('move', 'per cell: gas-field gathers (u, curl, root shear), block set-up, force store', MK, r'Move\.cpp', L(280, 288)),
  ('move', 'per cell: gas-field gathers (u, curl, root shear), block set-up, force store', MK, r'Move\.cpp', L(318, 324)),
  ('move', 'std::exp (libm; exponential integrator only)', MK, r'LIB:.*exp', ANY),
  ('move', 'other (entry, injected tail; the whole unblocked path of exponential/cvode)', MK, r'.', ANY),
  ('move', 'zeroing the force sums and counts (particles::move)', r'particles::move\(|Simulation::moveParticles', r'.', ANY),
  ('collide', 'Philox4x32-10 draws (AVX2; one block per particle per sub-step, padded to 16)', r'philox', r'.', ANY),
  ('collide', "Nanbu's screen (uniform, candidate, partner's velocity, |g|, test)", r'nanbuScreen', r'.', ANY),
  ('collide', 'speed bound: cell mean (sequential sums, scalar)', r'relativeSpeedBound', r'Nanbu\.cpp|stl_vector', L(49, 50)),
  ('collide', 'speed bound: largest c^2 (bit-pattern max, vectorised), sqrt', r'relativeSpeedBound', r'.', ANY),
  ('collide', 'accepted pairs: contact normal (sqrt, 1/|g|, cross products)', NB, r'Contact\.hpp', ANY),
  ('collide', 'accepted pairs: sincos (libm)', r'collideNanbu', r'LIB:.*sincos', ANY),
  ('collide', 'accepted pairs: impulse, spin change', NB, r'Collision\.hpp|Vec3\.hpp', ANY),
  ('collide', 'accepted pairs: loads, |g|, pending push', NB, r'Nanbu\.cpp|stl_vector|vector\.tcc|stl_construct|new_allocator|stl_uninit', L(130, 142)),
  ('collide', 'hit loop over every particle (if (!hit[i]) continue)', NB, r'Nanbu\.cpp', L(128, 129)),
  ('collide', 'pending velocities written back', NB, r'Nanbu\.cpp', L(144, 147)),
  ('collide', 'per cell and sub-step set-up (resize, memset, sub-cycle count)', r'collideNanbu', r'.', ANY),
  ('sort', 'gather of the 8 arrays (d[q] = s[source[q]])', r'gatherSlots', r'.', ANY),
  ('sort', 'source-index pass (counting sort), cell index', r'particles::sortIntoCells|Simulation::sortIntoCells', r'.', ANY),
  ('gas', 'band solve of the pressure correction', r'solveBand', r'.', ANY),
  ('gas', 'factorisation (assembly, Eigen LLT)', r'assembleAndFactor|Eigen', r'.', ANY),
  ('gas', 'coefficients, momentum residual/Jacobi, continuity, cell fields', r'SimpleSolver|gas::advance|refreshCellFields', r'.', ANY),
  ('deposit', 'eps and F_p per cell', r'gas::deposit', r'.', ANY),
  ('inject', 'inlet', r'inject|Injection', r'.', ANY),
  ('other', 'step loop, clocks, buffer growth', r'.', r'.', ANY),
]
comp = [(ph, op, re.compile(f), re.compile(fl), pr) for ph, op, f, fl, pr in rules]
agg = collections.OrderedDict(((ph, op), 0) for ph, op, *_ in rules)
for (fn, fl, ln), ir in lines.items():
    for ph, op, f, flr, pr in comp:
        if f.search(fn) and flr.search(fl or '') and pr(ln):
            agg[(ph, op)] += ir
            break
phase = collections.Counter()
for (ph, _), v in agg.items(): phase[ph] += v
print(f'step: {total:,} instructions, {ps:,.0f} particle-steps: {total / ps:.1f} per particle-step')
print(f'{"":4s}{"Ir/ps":>8s} {"% step":>7s} {"% phase":>8s}')
for ph in ['move', 'collide', 'sort', 'gas', 'deposit', 'inject', 'other']:
    print(f'{ph:9s}{phase[ph] / ps:7.1f} {100 * phase[ph] / total:6.1f} %')
    for (p2, op), v in agg.items():
        if p2 == ph and v: print(f'    {v / ps:7.2f} {100 * v / total:6.2f} % {100 * v / phase[ph]:6.1f} %  {op}')

def count(pat): return sum(v for k, v in calls.items() if k and re.search(pat, k))
print(f'calls: Philox batches (cell-sub-steps) {count(r"philoxBatch"):,}, speed bounds (cells with N >= 2) '
      f'{count(r"relativeSpeedBound"):,}, sincos {count(r"sincos"):,}, exp {count(r"^exp|__exp"):,}, log {count(r"^log|__log"):,}')

if instrs:
    dis = {}
    for l in subprocess.run(['objdump', '-d', '--no-show-raw-insn', binary], capture_output=True, text=True).stdout.splitlines():
        m = re.match(r'\s+([0-9a-f]+):\s+(\S+)\s*(.*)', l)
        if m: dis[int(m.group(1), 16)] = (m.group(2), m.group(3))
    def klass(mn, ops):
        if '%zmm' in ops: return 'zmm'
        if '%ymm' in ops: return 'ymm'
        if '%xmm' in ops: return 'xmm packed' if re.search(r'(pd|ps)$', mn) or re.match(r'v?p[a-z]', mn) else 'scalar xmm'
        return 'integer/other'
    heavy = re.compile(r'div|sqrt|gather|vpmulld|vpmuludq')
    print('executed instructions by width (scalar xmm: scalar FP arithmetic, scalar loads/stores of doubles, vmovd/vmovq); long-latency ops per particle-step:')
    for label, pat in [('move kernel', MK), ("Nanbu's screen", 'nanbuScreen'), ('Philox (AVX2)', 'philoxAvx2'),
                       ('speed bound', 'relativeSpeedBound'), ('accepted pairs and set-up', NB),
                       ('sort gather', 'gatherSlots'), ('sort index pass', r'particles::sortIntoCells'),
                       ('gas', r'SimpleSolver|gas::')]:
        t, h = collections.Counter(), collections.Counter()
        for f, ac in instrs.items():
            if not (f and re.search(pat, f)): continue
            for a, ir in ac.items():
                mn, ops = dis.get(a, ('?', ''))
                t[klass(mn, ops)] += ir
                if heavy.search(mn): h[f'{mn} {"ymm" if "%ymm" in ops else "xmm" if "%xmm" in ops else ""}'.strip()] += ir
        s_ = sum(t.values())
        if not s_: continue
        print(f'  {label:26s} ' + '  '.join(f'{k} {100 * v / s_:4.1f} %' for k, v in sorted(t.items())))
        if h: print(f'  {"":26s} ' + ', '.join(f'{k} {v / ps:.2f}' for k, v in h.most_common(6)))
PYEOF
python3 "$OUT/profile_step.py" "$OUT/callgrind.out" "$PS" "$RISER"

if [ "${PROBE:-0}" = 1 ]; then
  SRC=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$BUILD/CMakeCache.txt")
  cat > "$OUT/probe.cpp" <<'CPPEOF'
// Per-step DSMC workload of a developed state: particles, collision cells with N >= 2, their
// sub-cycles (recomputed after each step from the sorted state with the collide phase's bound; the
// exact sub-cycled cell count from the run's counters beside it), sum N x sub, collisions performed.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>
#include <string>
#include <vector>
#include "core/dsmc/Collide.hpp"
#include "core/particles/CellIndex.hpp"
#include "core/run/Runner.hpp"
#include "core/run/Simulation.hpp"
using namespace riser;
int main(int argc, char** argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: probe CKPT STEPS [key=value]...\n"); return 2; }
  std::vector<std::string> sets = {"run.t_end=1000", "output.field_interval=0"};
  for (int a = 3; a < argc; ++a) sets.push_back(argv[a]);
  auto sim = simulationFromCheckpoint(argv[1], sets);
  const int steps = std::atoi(argv[2]);
  const Scene& s = sim->scene();
  const CellGrid g = cellGridOf(s.geometry);
  const double d = s.particles.diameter;
  const double base = s.numberDensityPerSimulated() * std::numbers::pi * d * d * s.numerics.dt;
  double sumP = 0, sumN = 0, sumNsub = 0, sumCells2 = 0, sumSubCells = 0, sumSub = 0, sumColl = 0, sumSubExact = 0;
  double expCollInSub = 0, boundOverMean = 0, sumPad = 0;
  double sumNinSub = 0, sumNsubInSub = 0, collInSubApprox = 0;
  int maxSub = 0, maxN = 0;
  std::map<int, long> subHist;
  for (int k = 0; k < steps; ++k) {
    const Counters c0 = sim->counters();
    sim->step();
    const Counters c1 = sim->counters();
    sumColl += c1.collisions - c0.collisions;
    sumSubExact += c1.subcycled_cells - c0.subcycled_cells;
    const ParticleStore& p = sim->particles();
    const std::size_t n = p.size();
    sumP += n;
    std::vector<int> count(g.cells() + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++count[cellOf(p.y[i], p.z[i], 1.0 / g.dy, 1.0 / g.dz, g.ny, g.nz)];
    int o = 0;
    for (int c = 0; c < g.cells(); ++c) {
      const int N = count[c];
      if (N >= 2) {
        const double gb = dsmc::relativeSpeedBound(p, o, N);
        const double worst = N * base * gb;
        const int sub = worst > 1.0 ? static_cast<int>(std::ceil(worst)) : 1;
        sumN += N, sumNsub += double(N) * sub, sumCells2 += 1, sumSub += sub;
        if (sub > 1) {
          sumSubCells += 1, sumNinSub += N, sumNsubInSub += double(N) * sub;
          // Mean |g| over the pairs (q, q+1): the cell's true collision probability per particle is
          // about N base <|g|>, so screened particle-sub-steps per expected collision = sub / (N base <|g|>).
          double gs = 0;
          for (int q = 0; q < N; ++q) {
            const int r = o + (q + 1) % N, a = o + q;
            const double gx = p.vx[a] - p.vx[r], gy = p.vy[a] - p.vy[r], gz = p.vz[a] - p.vz[r];
            gs += std::sqrt(gx * gx + gy * gy + gz * gz);
          }
          expCollInSub += double(N) * N * base * (gs / N);
          boundOverMean += gb / (gs / N);
        }
        sumPad += double((N + 15) & ~15) * sub;
        ++subHist[sub];
        if (sub > maxSub) maxSub = sub;
        if (N > maxN) maxN = N;
      }
      o += N;
    }
  }
  std::printf("steps %d, particles/step %.0f, cells N>=2/step %.1f, sum N/step %.0f\n", steps, sumP / steps, sumCells2 / steps, sumN / steps);
  std::printf("sub-cycled cells/step: %.2f (recomputed after the collisions), %.2f (the run's counter, exact)\n", sumSubCells / steps, sumSubExact / steps);
  std::printf("screen work sum N x sub per step %.0f = %.3f x particles; in sub-cycled cells: N %.0f, N x sub %.0f per step\n",
              sumNsub / steps, sumNsub / sumP, sumNinSub / steps, sumNsubInSub / steps);
  std::printf("cell sub-steps (Philox batches) per step %.1f; max sub %d; max N %d\n", sumSub / steps, maxSub, maxN);
  std::printf("collisions performed per step %.0f = %.4f per particle-step = %.4f per screened particle-sub-step\n",
              sumColl / steps, sumColl / sumP, sumColl / sumNsub);
  std::printf("sub-cycled cells: expected collisions %.0f per step (N^2 base <|g|>), screened particle-sub-steps per expected collision %.1f (elsewhere %.1f); mean g_bound / <|g|> %.2f\n",
              expCollInSub / steps, sumNsubInSub / std::max(expCollInSub, 1.0), (sumNsub - sumNsubInSub) / std::max(sumColl - expCollInSub, 1.0), boundOverMean / std::max(sumSubCells, 1.0));
  std::printf("Philox counters (padded to 16) per step %.0f = %.3f x sum N x sub\n", sumPad / steps, sumPad / sumNsub);
  std::printf("sub-cycle histogram (cell-steps): ");
  for (auto& [k, v] : subHist) std::printf("%d:%ld ", k, v);
  std::printf("\n");
}
CPPEOF
  # The program's link line without the layers above core/ (MPI, ensemble, analysis, adaptive).
  LIBS=$(tr ' ' '\n' < "$BUILD/app/CMakeFiles/riser.dir/link.txt" | grep -E '\.(so[.0-9]*|a)$|^-l|^-Wl' \
         | grep -v -E 'riser_(ensemble|analysis|adaptive)|mpi' | sed "s|^\.\./core/|$BUILD/core/|" | tr '\n' ' ')
  HDF5_INC=$(grep -o -- '-I[^ ]*hdf5[^ ]*' "$BUILD/core/CMakeFiles/riser_core.dir/flags.make" | head -1)
  nice -n 19 g++ -std=c++20 -O2 -DRISER_VERSION=\"probe\" -I"$SRC" $HDF5_INC -isystem /usr/include/eigen3 \
    "$OUT/probe.cpp" -o "$OUT/probe" $LIBS -lpthread
  CKPT=$(sed -n 's/^checkpoint: //p' "$OUT/bench.log")
  SETS=()
  while [ $# -gt 0 ]; do
    case $1 in --set) SETS+=("$2"); shift 2 ;; *) shift ;; esac
  done
  nice -n 19 "$OUT/probe" "$CKPT" "$STEPS" "${SETS[@]}"
fi
