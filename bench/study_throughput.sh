#!/bin/bash
# Throughput of the local process pool: wall time of a 2N-realization study with --jobs 2 vs --jobs 1.
# Target: on a 2-core machine, jobs 2 takes <= 0.55x the wall time of jobs 1.
# Not part of the default test suite. Run only on an otherwise idle machine (load < 1).
#   usage: bench/study_throughput.sh [RISER] [N] [T_END]      (defaults: build/bin/riser, 4, 0.4)
set -euo pipefail
RISER=${1:-${RISER:-build/bin/riser}}
N=${2:-4}
T_END=${3:-0.4}
. "$(dirname "$0")/common.sh"
bench_preamble "$RISER"
work=$(mktemp -d /tmp/riser-throughput.XXXXXX)
trap 'rm -rf "$work"' EXIT
seeds=$N
# 2 grid points x N seeds = 2N realizations of the paper's riser (full 20 x 100 grid, SIMPLE gas).
cat > "$work/bench.json" <<JSON
{"name": "throughput", "scene": "paper",
 "set": {"run.t_end": $T_END, "output.field_interval": 0.1},
 "grid": {"gas.superficial_velocity": [5.0, 6.0]},
 "seeds": {"count": $seeds, "root": 1}}
JSON
timeit() {  # $1 = jobs, $2 = results dir
  local t0 t1
  t0=$(date +%s.%N)
  "$RISER" study run "$work/bench.json" --results "$2" --jobs "$1" --quiet
  t1=$(date +%s.%N)
  awk "BEGIN{printf \"%.3f\", $t1 - $t0}"
}
t1=$(timeit 1 "$work/j1")
t2=$(timeit 2 "$work/j2")
ratio=$(awk "BEGIN{printf \"%.3f\", $t2 / $t1}")
echo "realizations: $((2 * N)), t_end: $T_END s, cores: $(nproc), load before: $load"
echo "jobs 1: ${t1} s   jobs 2: ${t2} s   ratio: ${ratio}   (target <= 0.55)"
awk "BEGIN{exit !($ratio <= 0.55)}" && echo "PASS" || { echo "FAIL"; exit 1; }
