#!/bin/bash
# Two builds of riser on the same developed reference state, interleaved in pairs in the same
# minutes: `riser bench reference` per phase (inject, move, sort, collide, deposit, gas solve) for
# the baseline and the candidate, at 1 thread and at THREADS threads, then the median of each phase
# over the pairs and the candidate's change against the baseline (negative: faster). The 2-thread
# speed-up of each build from the same runs. Both builds read the same cached state (same version
# and checkpoint format), so the particles are the same.
# Not part of the default test suite. Run only on an otherwise idle machine (no build, no study).
#   usage: bench/compare_builds.sh BASELINE_RISER CANDIDATE_RISER [PAIRS] [THREADS] [STEPS]
#          (defaults: 6 pairs, 2 threads, 1000 steps)
set -euo pipefail
BASE=${1:?usage: bench/compare_builds.sh BASELINE_RISER CANDIDATE_RISER [PAIRS] [THREADS] [STEPS]}
CAND=${2:?usage: bench/compare_builds.sh BASELINE_RISER CANDIDATE_RISER [PAIRS] [THREADS] [STEPS]}
PAIRS=${3:-6}
THREADS=${4:-2}
STEPS=${5:-1000}
. "$(dirname "$0")/common.sh"
bench_preamble "$BASE"
bench_preamble "$CAND"
work=$(mktemp -d /tmp/riser-compare.XXXXXX)
trap 'rm -rf "$work"' EXIT
phases="step inject move sort collide deposit gas"
run() {  # $1 = executable, $2 = label, $3 = threads: appends one line per phase to $work/<label>-<threads>-<phase>
  local out
  out=$("$1" bench reference --steps "$STEPS" --variants false --threads "$3" 2>&1) || { echo "$out" >&2; exit 1; }
  echo "$out" | awk '/^ns per particle-step/ {print $NF}' >> "$work/$2-$3-step"
  echo "$out" | grep '^breakdown' | sed 's/.*step\]: //' | tr ',' '\n' | awk -v w="$work/$2-$3-" '
    { name = $1; v = (name == "gas") ? $3 : $2 }  # "gas solve X": the value is the third field
    name ~ /^(inject|move|sort|collide|deposit|gas)$/ { print v >> (w name) }'
}
median() { sort -n "$1" | awk '{v[NR]=$1} END {printf "%.3f", NR % 2 ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2}'; }
for p in $(seq "$PAIRS"); do
  for t in 1 "$THREADS"; do
    run "$BASE" base "$t"
    run "$CAND" cand "$t"
  done
  echo "pair $p of $PAIRS done" >&2
done
for t in 1 "$THREADS"; do
  echo "$t thread(s), median of $PAIRS interleaved pairs [ns per particle-step]:"
  printf "  %-8s %10s %10s %8s\n" phase baseline candidate change
  for ph in $phases; do
    a=$(median "$work/base-$t-$ph")
    b=$(median "$work/cand-$t-$ph")
    awk -v n="$ph" -v a="$a" -v b="$b" 'BEGIN{printf "  %-8s %10.3f %10.3f %+7.1f %%\n", n, a, b, (a > 0 ? 100 * (b - a) / a : 0)}'
  done
done
awk -v a1="$(median "$work/base-1-step")" -v aN="$(median "$work/base-$THREADS-step")" \
    -v b1="$(median "$work/cand-1-step")" -v bN="$(median "$work/cand-$THREADS-step")" -v t="$THREADS" 'BEGIN{
  printf "speed-up %d threads against 1 (medians): baseline %.2fx, candidate %.2fx\n", t, a1 / aN, b1 / bN}'
