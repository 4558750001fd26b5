#!/usr/bin/env python3
"""Adds the `outcome` and `t_end` columns (docs/TABLES.md) to a realizations.csv written before they
existed, in place, by the rule analysis/Study.cpp `outcomeOf` applies to a run's developed-state
verdict: developed; dense when the verdict failed on choking or accumulating; unresolved otherwise.
The verdict is read from the table's own `developed_reason` (its failures, "; "-joined, each
"kind: numbers"), t_end from `t_last` (the run's last snapshot). Used once on the committed tables
of docs/results whose HDF5 files are gone; a table from `riser analyze` has both columns already.

    python3 bench/add_outcome_columns.py docs/results/*/realizations.csv
"""
import csv
import io
import sys

DENSE = ("choking", "accumulating")


def outcome(row):
    if row["developed"] == "true":
        return "developed"
    kinds = [part.split(":", 1)[0].strip() for part in row["developed_reason"].split("; ") if part]
    if not kinds:
        raise SystemExit("a row not developed without a reason: %s" % row["id"])
    return "dense" if any(k in DENSE for k in kinds) else "unresolved"


def migrate(path):
    with open(path, newline="") as f:
        text = f.read()
    rows = list(csv.reader(io.StringIO(text)))
    head = rows[0]
    if "outcome" in head:
        print("%s: has outcome already" % path)
        return
    at = head.index("developed_reason") + 1
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(head[:at] + ["outcome", "t_end"] + head[at:])
    counts = {}
    for r in rows[1:]:
        d = dict(zip(head, r))
        o = outcome(d)
        counts[o] = counts.get(o, 0) + 1
        w.writerow(r[:at] + [o, d["t_last"]] + r[at:])
    with open(path + ".tmp", "w", newline="") as f:
        f.write(out.getvalue())
    import os
    os.replace(path + ".tmp", path)
    print("%s: %s" % (path, counts))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    for p in sys.argv[1:]:
        migrate(p)
