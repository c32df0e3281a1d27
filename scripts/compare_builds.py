#!/usr/bin/env python3
"""Two builds of `sweep` side by side on one spec: the grid (`sweep run`) and the boundary
search (`sweep boundary`) of each, timed end to end, alternating old and new so that both see
the same machine load; then whether their results agree: run statuses, t_jump, and every
transition's bracket at the given tolerance.

Usage: compare_builds.py --old OLD/sweep --new NEW/sweep [--spec sweeps/default.json]
                         [--tol 0.001] [--jobs 2] [--rounds 2]
Build the old one from a worktree, e.g.
  git worktree add ../base <commit> && (cd ../base && CARGO_TARGET_DIR=../base-target cargo build --release -p sweep)
Each search starts from an empty dataset in a temporary directory. Dependencies: polars.
"""
import argparse
import json
import subprocess
import tempfile
import time
from pathlib import Path

import polars as pl


def run_once(sweep, spec, tol, jobs, out):
    d = json.loads(Path(spec).read_text())
    d["boundary"]["tol"] = tol
    path = Path(out) / "spec.json"
    path.write_text(json.dumps(d))
    ds = Path(out) / "ds"
    times = {}
    for cmd in ("run", "boundary"):
        t = time.perf_counter()
        subprocess.run([sweep, cmd, str(path), "--out", str(ds), "--jobs", str(jobs), "--quiet"], check=True,
                       capture_output=True, text=True)
        times[cmd] = time.perf_counter() - t
    runs = pl.read_parquet(ds / "runs" / "*.parquet")
    table = pl.read_parquet(ds / "boundary.parquet")
    return times, runs, table


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--old", required=True)
    ap.add_argument("--new", required=True)
    ap.add_argument("--spec", default="sweeps/default.json")
    ap.add_argument("--tol", type=float, default=0.001)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args()
    best = {"old": {}, "new": {}}
    result = {}
    for r in range(a.rounds):
        for which in ("old", "new"):
            with tempfile.TemporaryDirectory() as tmp:
                times, runs, table = run_once(getattr(a, which), a.spec, a.tol, a.jobs, tmp)
            for k, v in times.items():
                best[which][k] = min(best[which].get(k, v), v)
            result[which] = (runs, table)
            print(f"round {r + 1} {which}: run {times['run']:.2f} s, boundary {times['boundary']:.2f} s", flush=True)
    print(f"\n{a.spec}, tol {a.tol}, --jobs {a.jobs}, fastest of {a.rounds} (s):")
    print("| step | old | new | new/old |\n| --- | --- | --- | --- |")
    for k in ("run", "boundary"):
        o, n = best["old"][k], best["new"][k]
        print(f"| {k} | {o:.2f} | {n:.2f} | {n / o:.3f} |")
    o, n = sum(best["old"].values()), sum(best["new"].values())
    print(f"| both | {o:.2f} | {n:.2f} | {n / o:.3f} (speed-up {o / n:.2f}x) |")

    (ro, to), (rn, tn) = result["old"], result["new"]
    # A run is told apart by the spec's axes and the searched axis (the parameters that vary).
    spec = json.loads(Path(a.spec).read_text())
    searched = spec.get("boundary", {}).get("axis", "theta0_deg")
    key = [c for c in dict.fromkeys([*spec.get("axes", {}), searched]) if c in ro.columns]
    # Runs both builds made (a boundary search's bisection runs may differ where brackets do).
    j = ro.select(key + ["status", "t_jump"]).join(rn.select(key + ["status", "t_jump"]), on=key, suffix="_new")
    changed = j.filter(pl.col("status") != pl.col("status_new"))
    dt = j.filter(pl.col("t_jump").is_not_null() & pl.col("t_jump_new").is_not_null()).select(
        (pl.col("t_jump") - pl.col("t_jump_new")).abs().alias("d"))
    print(f"\nruns: {ro.height} old, {rn.height} new, {j.height} common; status changed in {changed.height}; "
          f"|dt_jump| max {dt['d'].max():.2e} s, median {dt['d'].median():.2e} s over {dt.height} jumps")
    if changed.height:
        print(changed)
    outer = [c for c in to.columns if c in key and c != to["axis"][0]]
    cols = outer + ["transition", "direction", "lo", "hi", "critical"]
    b = to.select(cols).join(tn.select(cols), on=outer + ["transition"], how="full", suffix="_new", coalesce=True)
    missing = b.filter(pl.col("critical").is_null() | pl.col("critical_new").is_null())
    same = b.filter((pl.col("lo") == pl.col("lo_new")) & (pl.col("hi") == pl.col("hi_new")))
    moved = b.select((pl.col("critical") - pl.col("critical_new")).abs().alias("d"))["d"].max()
    print(f"transitions: {to.height} old, {tn.height} new; {same.height} with identical brackets; "
          f"{missing.height} found by one build only; largest move of a critical value {moved:.2e}")
    if missing.height or same.height != b.height:
        print(b.filter((pl.col("lo") != pl.col("lo_new")) | (pl.col("hi") != pl.col("hi_new"))
                       | pl.col("lo").is_null() | pl.col("lo_new").is_null()))


if __name__ == "__main__":
    main()
