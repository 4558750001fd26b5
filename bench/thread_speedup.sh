#!/bin/bash
# Speed-up of threads inside one realization (docs/PERFORMANCE.md, "Threads inside one
# realization"): `riser bench reference --threads T` against `--threads 1`, interleaved in pairs
# in the same minutes, on the developed reference state. Prints every pair and, per thread
# count, the fastest and the median ns per particle-step with their ratios. Target:
# >= 1.7x on 2 threads on an idle 2-core machine.
# Why pairs and the fastest run: on a shared virtual machine the host's other tenants slow
# single runs by up to 40 %, and a threaded run more (both its cores must be free); the fastest
# of several runs is the one least disturbed, and interleaving gives both counts the same minutes.
# Not part of the default test suite. Run only on an otherwise idle machine (no study running).
#   usage: bench/thread_speedup.sh [RISER] [PAIRS] [THREADS] [STEPS]   (defaults: build/bin/riser, 6, 2, 1000)
set -euo pipefail
RISER=${1:-${RISER:-build/bin/riser}}
PAIRS=${2:-6}
THREADS=${3:-2}
STEPS=${4:-1000}
. "$(dirname "$0")/common.sh"
bench_preamble "$RISER"
work=$(mktemp -d /tmp/riser-threads.XXXXXX)
trap 'rm -rf "$work"' EXIT
run() {  # $1 = threads; prints ns per particle-step, then the breakdown
  local out
  out=$("$RISER" bench reference --steps "$STEPS" --variants false --threads "$1" 2>&1) ||
    { echo "$out" >&2; exit 1; }
  echo "$out" | awk '/^ns per particle-step/ {print $NF}'
  echo "$out" | grep '^breakdown' | sed 's/.*step\]: //; s/, output.*//' > "$work/breakdown-$1-$2"
}
echo "pair  1 thread  $THREADS threads  speed-up   [ns per particle-step]"
for p in $(seq "$PAIRS"); do
  a=$(run 1 "$p" | head -1)
  b=$(run "$THREADS" "$p" | head -1)
  echo "$a" >> "$work/t1"
  echo "$b" >> "$work/tN"
  awk -v p="$p" -v a="$a" -v b="$b" 'BEGIN{printf "%4d  %8.2f  %9.2f  %7.2fx\n", p, a, b, a / b}'
done
stat() { sort -n "$1" | awk '{v[NR]=$1} END {m = NR % 2 ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2; printf "%.2f %.2f", v[1], m}'; }
read -r min1 med1 <<< "$(stat "$work/t1")"
read -r minN medN <<< "$(stat "$work/tN")"
fast1=$(grep -n "" "$work/t1" | sort -t: -k2 -n | head -1 | cut -d: -f1)
fastN=$(grep -n "" "$work/tN" | sort -t: -k2 -n | head -1 | cut -d: -f1)
awk -v a="$min1" -v b="$minN" -v c="$med1" -v d="$medN" -v t="$THREADS" 'BEGIN{
  printf "fastest: %.2f (1 thread)  %.2f (%d threads)  speed-up %.2fx\n", a, b, t, a / b
  printf "median:  %.2f (1 thread)  %.2f (%d threads)  speed-up %.2fx\n", c, d, t, c / d}'
echo "breakdown of the fastest runs [ns per particle-step]:"
echo "  1 thread:  $(cat "$work/breakdown-1-$fast1")"
echo "  $THREADS threads: $(cat "$work/breakdown-$THREADS-$fastN")"
