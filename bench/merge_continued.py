#!/usr/bin/env python3
"""Replace a committed realizations.csv's rows by the rows of the same realizations continued.

usage: bench/merge_continued.py COMMITTED.csv CONTINUED.csv OUT.csv OUT.md

CONTINUED.csv is `riser analyze`'s table of a results folder where only the committed table's
undeveloped realizations were run again (`riser study exec --id`, with developed.extend_to): a
realization is a pure function of (scene, seed), so the developed rows of the committed table are
what a full rerun would give, and the others are replaced by their continued selves. OUT.md lists
every replaced row: its outcome and order parameter at run.t_end and at the end it stopped at.
Refuses (exit 2) a continued row that is not in the committed table, or a committed undeveloped
row without its continued one.
"""
import csv
import sys


def main(committed, continued, out_csv, out_md):
    old = list(csv.DictReader(open(committed)))
    new = {r["id"]: r for r in csv.DictReader(open(continued)) if r.get("status", "done") == "done" and r["outcome"]}
    ids = {r["id"] for r in old}
    stray = sorted(set(new) - ids)
    if stray:
        sys.exit(f"{continued}: rows not in {committed}: {', '.join(stray)}")
    missing = [r["id"] for r in old if r["outcome"] != "developed" and r["id"] not in new]
    if missing:
        print(f"{continued}: the undeveloped rows {', '.join(missing)} of {committed} were not continued", file=sys.stderr)
        sys.exit(2)
    fields = list(csv.DictReader(open(committed)).fieldnames)
    with open(out_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in old:
            w.writerow(new.get(r["id"], r))
    lines = ["| id | U [m/s] | seed | at run.t_end | order parameter | continued to [s] | outcome | order parameter |",
             "|---|---|---|---|---|---|---|---|"]
    for r in old:
        if r["id"] not in new:
            continue
        n = new[r["id"]]
        lines.append(f"| {r['id']} | {r['velocity']} | {r['seed_index']} | {r['outcome']} | "
                     f"{float(r['order_parameter']):.3g} | {float(n['t_end']):g} | {n['outcome']} | "
                     f"{float(n['order_parameter']):.3g} |")
    with open(out_md, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
