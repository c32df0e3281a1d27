#!/usr/bin/env python3
"""Boundary-only searches by the coarse scan of every line (`scan_every = 1`) and by
continuation (`scan_every = 16`, the default where the coarse scan is not the spec's own
axis), side by side on the shipped specs at one tolerance:
runs per line, the transitions found, and how far their critical values differ.

Usage: compare_boundary.py [--tol 0.001] [--spec sweeps/default.json ...] [--sweep target/release/sweep]
Each search starts from an empty dataset in a temporary directory. Dependencies: polars.
"""
import argparse
import json
import re
import subprocess
import tempfile
import time
from pathlib import Path

import polars as pl


def search(sweep, spec, tol, scan_every, out):
    d = json.loads(Path(spec).read_text())
    d["boundary"]["tol"] = tol
    if scan_every is not None:
        d["boundary"]["scan_every"] = scan_every
    path = Path(out) / "spec.json"
    path.write_text(json.dumps(d))
    t = time.perf_counter()
    done = subprocess.run([sweep, "boundary", str(path), "--out", str(Path(out) / "ds"), "--quiet"], check=True,
                          capture_output=True, text=True)
    seconds = time.perf_counter() - t
    lines = int(re.search(r"over (\d+) outer point", done.stdout + done.stderr).group(1))
    table = pl.read_parquet(Path(out) / "ds" / "boundary.parquet")
    runs = pl.read_parquet(Path(out) / "ds" / "runs" / "*.parquet").height
    return table, runs, lines, seconds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tol", type=float, default=0.001)
    ap.add_argument("--spec", action="append")
    ap.add_argument("--sweep", default="target/release/sweep")
    a = ap.parse_args()
    for spec in a.spec or ["sweeps/default.json", "sweeps/friction.json"]:
        with tempfile.TemporaryDirectory() as d1, tempfile.TemporaryDirectory() as d2:
            scan, runs_s, lines, sec_s = search(a.sweep, spec, a.tol, 1, d1)
            cont, runs_c, _, sec_c = search(a.sweep, spec, a.tol, 16, d2)
        outer = [c for c in scan.columns if c not in CONT_COLS]
        # A transition found both ways has the same coarse cell: pair them by line, direction and
        # the cell (the bracket's ends rounded to the coarse grid would do; the brackets are equal).
        key = outer + ["direction", "lo", "hi"]
        j = scan.join(cont, on=key, how="full", suffix="_c", coalesce=True)
        both = j.drop_nulls(["critical", "critical_c"])
        diff = (both["critical"] - both["critical_c"]).abs()
        print(f"{spec} at tol {a.tol}: {len(scan)} transitions by scanning every line, {len(cont)} by continuation"
              f" ({both.height} with the same bracket)")
        for r in j.filter(pl.col("critical_c").is_null()).iter_rows(named=True):
            where = ", ".join(f"{c} = {r[c]}" for c in outer)
            print(f"    only by the scan: {where}: {r['direction']} [{r['lo']:.6f}, {r['hi']:.6f}]")
        for r in j.filter(pl.col("critical").is_null()).iter_rows(named=True):
            where = ", ".join(f"{c} = {r[c]}" for c in outer)
            print(f"    only by continuation: {where}: {r['direction']} [{r['lo']:.6f}, {r['hi']:.6f}]")
        print(f"  runs: {runs_s} scanning ({runs_s / lines:.1f} per line, {sec_s:.1f} s), {runs_c} by continuation"
              f" ({runs_c / lines:.1f} per line, {sec_c:.1f} s): {runs_c / runs_s:.2f} of the runs")
        print(f"  critical values of those: largest difference {diff.max() if both.height else float('nan'):.4g}")


CONT_COLS = {"critical", "lo", "hi", "width", "t_jump", "y_jump", "stroke_jump", "axis", "direction", "status",
             "outer_index", "transition", "bisection_runs", "outer_runs", "dir_jump", "search"}

if __name__ == "__main__":
    main()
