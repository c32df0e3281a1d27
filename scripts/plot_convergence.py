#!/usr/bin/env python3
"""p_jump against the number of samples, with its 95 % interval, for the grid points of a sampled
design (`random`, `lhs`, `sobol` or `saltelli`): how the estimate settles as samples are added in
their design order (run_index), and how fast its interval narrows. The interval is the one
`sweep summary` states: Wilson's with failed runs counted both ways, or with `replicates` R the
spread of the R randomizations (at every multiple of R samples); `--check` asserts that the
last point of each curve is `sweep summary`'s p_jump and interval. For a Saltelli design only
the rows of A and B count, as in the summary. Subset simulation and the surrogate have levels,
not a sequence of draws: `sweep summary` describes them.

Usage: plot_convergence.py OUT [-o FILE.png] [--grid-point G ...] [--check] [--sweep PATH], OUT
a sweep's output directory holding one sampled plan (`--plan NAME` where it holds several).
Dependencies: matplotlib, pyarrow (bash scripts/venv.sh).
"""
import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import pyarrow.compute as pc  # noqa: E402
import pyarrow.dataset as ds  # noqa: E402
from scipy.stats import t as student_t  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
Z95 = 1.959963984540054
MAX_POINTS = 6


def wilson(k, n):
    """Wilson's 95 % interval of k in n, its ends exactly 0 and 1 at k = 0 and k = n."""
    if n == 0:
        return 0.0, 1.0
    p, z2 = k / n, Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return (0.0 if k == 0 else max(centre - half, 0.0)), (1.0 if k == n else min(centre + half, 1.0))


def rqmc(reps):
    """The replicates' interval as `sweep summary` states it (`stats::rqmc_interval`):
    (jumps, failed, done) per replicate."""
    live = [r for r in reps if r[2] > 0]
    r = len(live)
    jumps, failed, done = (sum(x[i] for x in live) for i in range(3))
    if r < 2:
        return wilson(jumps, done)[0], wilson(jumps + failed, done)[1]
    lo = [j / d for j, f, d in live]
    hi = [(j + f) / d for j, f, d in live]
    m = max(d for _, _, d in live)

    def agree(v):
        return all(x == v[0] for x in v)

    if agree(lo) and agree(hi) and lo[0] in (0.0, 1.0) and hi[0] in (0.0, 1.0):
        return wilson(jumps, done)[0], wilson(jumps + failed, done)[1]
    tq = student_t.ppf(0.975, r - 1)

    def mean_sd(v):
        mu = sum(v) / r
        return mu, math.sqrt(sum((x - mu) ** 2 for x in v) / (r - 1))

    (ml, sl), (mh, sh) = mean_sd(lo), mean_sd(hi)

    def half(v, s):
        return 1.0 / m if agree(v) else tq * s / math.sqrt(r)

    return max(ml - half(lo, sl), 0.0), min(mh + half(hi, sh), 1.0)


def curve(status, replicates):
    """(n, p_jump, low, high) after each sample of one grid point (status in design order; None
    where a run is not stored, which ends the curve)."""
    out, jumps, failed, done = [], 0, 0, 0
    reps = [[0, 0, 0] for _ in range(replicates)]
    for j, s in enumerate(status):
        if s is None:
            break
        done += 1
        jumps += s == "jumped"
        failed += s == "failed"
        r = reps[j % replicates]
        r[0] += s == "jumped"
        r[1] += s == "failed"
        r[2] += 1
        fine = done - failed
        p = jumps / fine if fine else float("nan")
        if replicates > 1:
            if done % replicates:
                continue
            lo, hi = rqmc([tuple(x) for x in reps])
        else:
            lo, hi = wilson(jumps, done)[0], wilson(jumps + failed, done)[1]
        out.append((done, p, lo, hi))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("-o", "--output", default=None)
    ap.add_argument("--plan", default=None)
    ap.add_argument("--grid-point", type=int, nargs="*", default=None)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--sweep", default=str(ROOT / "target/release/sweep"))
    a = ap.parse_args()
    out = Path(a.out)
    study = json.loads((out / "runs.state" / "study.json").read_text())
    spec = lambda p: p["spec"] if isinstance(p["spec"], dict) else json.loads(p["spec"])  # noqa: E731
    plans = [p for p in study["plans"] if p["command"] == "run" and "sample" in spec(p)]
    if a.plan is not None:
        plans = [p for p in plans if p["name"] == a.plan]
    if len(plans) != 1:
        names = sorted({p["name"] for p in plans})
        sys.exit(f"{out}: holds {len(plans)} sampled plans{' (' + ', '.join(names) + ')' if names else ''}: "
                 "give --plan NAME of one (the runs of two plans share run indices)")
    plan = plans[0]
    sample = spec(plan)["sample"]
    method = sample.get("method", "sobol")
    if method in ("subset", "kriging"):
        sys.exit(f"{method}: its runs are levels, not a sequence of draws; `sweep summary {out}` gives its estimate")
    d = len(sample["params"])
    rows = sample["n"] * (d + 2) if method == "saltelli" else sample["n"]
    replicates = sample.get("replicates", 1)
    t = ds.dataset(out / "runs", format="parquet").to_table(columns=["run_index", "status", "origin"])
    t = t.filter(pc.equal(t["origin"].cast("string"), "plan"))
    status = {}
    for i, s in zip(t["run_index"].to_pylist(), t["status"].cast("string").to_pylist()):
        status[i] = s
    grid = (max(status) // rows + 1) if status else 0
    points = a.grid_point if a.grid_point else list(range(min(grid, MAX_POINTS)))

    def counted(j):
        return method != "saltelli" or j % (d + 2) in (0, d + 1)

    curves = {g: curve([status.get(g * rows + j) for j in range(rows) if counted(j)], replicates) for g in points}
    if a.check:
        o = subprocess.run([a.sweep, "summary", str(out), "--json"], capture_output=True, text=True)
        if o.returncode not in (0, 1):
            sys.exit(o.stderr.strip())
        summary = {p["grid_point"]: p for p in json.loads(o.stdout) if p["plan"] == plan["name"]}
        for g, c in curves.items():
            n, p, lo, hi = c[-1]
            s = summary[g]
            want = (s["p_jump"], s["ci_low"], s["ci_high"])
            got = (p, lo, hi)
            assert all(abs(x - y) < 1e-12 for x, y in zip(got, want)), (g, got, want)
            assert n == s["n"] - s["missing"], (g, n, s["n"], s["missing"])
        print(f"convergence ok: the last point of {len(curves)} curve(s) is sweep summary's p_jump and interval")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for g, c in curves.items():
        if not c:
            continue
        n = [x[0] for x in c]
        line, = axes[0].plot(n, [x[1] for x in c], label=f"grid point {g}")
        axes[0].fill_between(n, [x[2] for x in c], [x[3] for x in c], color=line.get_color(), alpha=0.2)
        axes[1].loglog(n, [(x[3] - x[2]) / 2 for x in c], color=line.get_color())
    nmax = max((c[-1][0] for c in curves.values() if c), default=1)
    ref = [k for k in (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096) if k <= nmax] or [1]
    axes[1].loglog(ref, [Z95 * 0.5 / math.sqrt(k) for k in ref], "k:", label="1.96·0.5/√n (independent draws at p = ½)")
    axes[0].set_xscale("log")
    for ax in axes:
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes[0].set_xlabel("samples n (design order)")
    axes[0].set_ylabel("p_jump, 95 % interval shaded")
    axes[1].set_xlabel("samples n")
    axes[1].set_ylabel("half-width of the 95 % interval")
    how = f"{replicates} randomizations' spread" if replicates > 1 else "Wilson, failed runs both ways"
    fig.suptitle(f"{plan['name']}: {method}, {sample['n']} samples per grid point ({how})")
    axes[0].legend(fontsize=8)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    dest = a.output or str(out / "convergence.png")
    fig.savefig(dest, dpi=110)
    print(dest)


if __name__ == "__main__":
    main()
