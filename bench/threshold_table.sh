#!/bin/bash
# `riser threshold` on a 1000-row realizations.csv (docs/PERFORMANCE.md, "riser threshold"):
# fig4's committed 78-row table repeated with new ids (seed indices shifted, so every row is a
# seed of its own) to 1014 rows, timed 5 times; the 78-row table itself is the baseline.
# usage: bench/threshold_table.sh RISER
set -euo pipefail
. "$(dirname "$0")/common.sh"
RISER=${1:?usage: bench/threshold_table.sh RISER}
bench_preamble "$RISER"
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
table=$here/docs/results/fig4_velocity/realizations.csv
python3 - "$table" "$work/big.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
with open(sys.argv[2], "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=rows[0].keys())
    w.writeheader()
    for k in range(13):
        for r in rows:
            r = dict(r)
            r["id"] = "%02d%s" % (k, r["id"][2:])
            r["seed_index"] = str(int(r["seed_index"]) + 100 * k)
            w.writerow(r)
PY
time_one() {  # median wall seconds of 5 runs of riser threshold on $1
  python3 - "$RISER" "$here/studies/fig4_velocity.json" "$1" "$work/out" <<'PY'
import subprocess, sys, time
t = []
for _ in range(5):
    s = time.perf_counter()
    subprocess.run([sys.argv[1], "threshold", sys.argv[2], sys.argv[3], "--out", sys.argv[4]],
                   check=True, stdout=subprocess.DEVNULL)
    t.append(time.perf_counter() - s)
print("%.3f" % sorted(t)[2])
PY
}
rows_big=$(($(wc -l < "$work/big.csv") - 1))
rows_small=$(($(wc -l < "$table") - 1))
echo "riser threshold, $rows_big rows: $(time_one "$work/big.csv") s (median of 5)"
echo "riser threshold, $rows_small rows (baseline): $(time_one "$table") s (median of 5)"
