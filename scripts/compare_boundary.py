#!/usr/bin/env python3
"""Boundary-only searches by the coarse scan of every line (`scan_every = 1`) and by
continuation (the default `scan_every`), side by side on the shipped specs at one tolerance:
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
            cont, runs_c, _, sec_c = search(a.sweep, spec, a.tol, None, d2)
        outer = [c for c in scan.columns if c not in CONT_COLS]
        key = outer + ["transition"]
        j = scan.join(cont, on=key, how="full", suffix="_c", coalesce=True)
        both = j.drop_nulls(["critical", "critical_c"])
        diff = (both["critical"] - both["critical_c"]).abs()
        same = both.filter(pl.col("direction") == pl.col("direction_c")).height
        print(f"{spec} at tol {a.tol}: {len(scan)} transitions by scanning every line, {len(cont)} by continuation"
              f" ({same} matched in order and direction)")
        print(f"  runs: {runs_s} scanning ({runs_s / lines:.1f} per line, {sec_s:.1f} s), {runs_c} by continuation"
              f" ({runs_c / lines:.1f} per line, {sec_c:.1f} s): {runs_c / runs_s:.2f} of the runs")
        print(f"  critical values: {(diff <= a.tol).sum()} of {both.height} within the tolerance, largest difference"
              f" {diff.max():.4g}")
        for r in both.filter((pl.col("critical") - pl.col("critical_c")).abs() > a.tol).iter_rows(named=True):
            where = ", ".join(f"{c} = {r[c]}" for c in outer)
            print(f"    {where}: scan [{r['lo']:.6f}, {r['hi']:.6f}], continuation [{r['lo_c']:.6f}, {r['hi_c']:.6f}]")


CONT_COLS = {"critical", "lo", "hi", "width", "t_jump", "y_jump", "stroke_jump", "axis", "direction", "status",
             "outer_index", "transition", "bisection_runs", "outer_runs", "dir_jump", "search"}

if __name__ == "__main__":
    main()
