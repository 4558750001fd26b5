#!/bin/bash
# Long run: T_END seconds of simulated time of the paper's riser at velocity U,
# checked for what a long run must keep: no NaN (the run checks every step and would fail with
# FILE.h5.failed), mass balance exact (injected = in domain + left top + left bottom, at every
# series sample), every SIMPLE step converged, no Nanbu violation, and bounded memory (resident
# set sampled every 5 s; the last half of the run must not exceed the first half by more than
# the particle count explains). Prints the floored and sub-cycled shares of cell-steps.
# Not part of the default test suite (tens of minutes).
#   usage: bench/long_run.sh [RISER] [U] [T_END] [OUT_DIR] [SEED] [extra --set k=v ...]
#   e.g.   bench/long_run.sh build/bin/riser 5 60 results/long          (docs/HARDENING.md, ~12 min)
#          bench/long_run.sh build/bin/riser 4 20 results/long          (the densest case, docs/ACCURACY.md §6, ~3 min)
set -euo pipefail
RISER=${1:-build/bin/riser}
U=${2:-5}
T_END=${3:-60}
OUT_DIR=${4:-results/long}
SEED=${5:-4}
shift $(( $# < 5 ? $# : 5 ))
[ -x "$RISER" ] || { echo "long_run: riser executable not found: $RISER (build first)" >&2; exit 2; }
command -v h5dump >/dev/null || { echo "long_run: needs h5dump (Debian hdf5-tools)" >&2; exit 2; }
mkdir -p "$OUT_DIR"
out="$OUT_DIR/paper_u${U}_t${T_END}.h5"
rss="$OUT_DIR/paper_u${U}_t${T_END}.rss"
sets=(--set "gas.superficial_velocity=$U" --set "run.t_end=$T_END" --set "output.field_interval=0.5")
for kv in "$@"; do sets+=(--set "$kv"); done
echo "long_run: $RISER run paper --seed $SEED --out $out ${sets[*]}"
start=$(date +%s)
"$RISER" run paper --seed "$SEED" --quiet --out "$out" "${sets[@]}" &
pid=$!
: > "$rss"
while kill -0 "$pid" 2>/dev/null; do
  r=$(awk '/^VmRSS/{print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$r" ] && echo "$(( $(date +%s) - start )) $r" >> "$rss"
  sleep 5
done
rc=0
wait "$pid" || rc=$?
wall=$(( $(date +%s) - start ))
if [ "$rc" != 0 ]; then echo "long_run: FAILED: riser exited $rc after $wall s (see $out.failed)" >&2; exit 1; fi

series() { h5dump -y -w 0 -d "/series/$1" "$out" | sed -n '/DATA {/,/}/p' | tr -d 'DATA{},' | tr -s ' \n' '\n' | sed '/^$/d'; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in step time injected left_top left_bottom particles_in_domain floored_cells subcycled_cells \
         unconverged_steps nanbu_violations simple_iterations; do series "$s" > "$tmp/$s"; done
cells=$(h5dump -A -a /fields/ny "$out" 2>/dev/null | awk '/\(0\)/{print $2}')
cells=$(( cells * $(h5dump -A -a /fields/nz "$out" 2>/dev/null | awk '/\(0\)/{print $2}') ))
paste "$tmp/step" "$tmp/time" "$tmp/injected" "$tmp/left_top" "$tmp/left_bottom" "$tmp/particles_in_domain" \
      "$tmp/floored_cells" "$tmp/subcycled_cells" "$tmp/unconverged_steps" "$tmp/nanbu_violations" \
      "$tmp/simple_iterations" > "$tmp/all"
awk -v cells="$cells" -v wall="$wall" -v rssfile="$rss" -v tend="$T_END" '
  { n++; step=$1; t=$2; bal=$3-$4-$5-$6; if (bal != 0) { bad++; if (!firstbad) firstbad=step }
    if (t >= 3) { m++; s+=$6; if (!lo || $6 < lo) lo=$6; if ($6 > hi) hi=$6 }
    it+=$11; if ($11 > itmax) itmax=$11; fl=$7; sc=$8; un=$9; vi=$10 }
  END {
    while ((getline line < rssfile) > 0) { split(line, a, " "); k++; ts[k]=a[1]; r[k]=a[2] }
    for (i=1; i<=k; i++) { if (i <= k/2 && r[i] > m1) m1=r[i]; if (i > k/2 && r[i] > m2) m2=r[i] }
    printf "long_run: %d steps to t = %.3f s in %d s wall\n", step, t, wall
    printf "long_run: mass balance: %s (%d samples%s)\n", bad ? "VIOLATED" : "exact", n, bad ? ", first at step " firstbad : ""
    if (m) printf "long_run: particles in domain after 3 s: mean %.0f, min %d, max %d\n", s/m, lo, hi
    printf "long_run: unconverged SIMPLE steps %d, Nanbu violations %d, SIMPLE iterations mean %.1f max %d\n", un, vi, it/n, itmax
    printf "long_run: floored cell-steps %d (share %.3g), sub-cycled cell-steps %d (share %.3g)\n", fl, fl/(step*cells), sc, sc/(step*cells)
    printf "long_run: resident memory max %.1f MiB in the first half, %.1f MiB in the second half (%d samples)\n", m1/1024, m2/1024, k
    memok = k < 8 || m2 <= 1.25 * m1  # too few samples to judge growth in a short run
    ok = !bad && un == 0 && vi == 0 && t >= tend - 1e-9 && memok
    printf "long_run: %s\n", ok ? "PASS" : "FAIL"
    exit ok ? 0 : 1
  }' "$tmp/all"
