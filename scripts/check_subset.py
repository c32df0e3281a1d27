#!/usr/bin/env python3
"""Subset simulation against the truth on the wiper model: cases where the exact probability of
a jump follows from a bisected onset, one uncertain parameter at a time (a jump is the
parameter beyond its onset, so P(jump) = P(X beyond the onset) under its normal distribution).

For each case: the onset bisected with `sweep simulate` (the cases' solver), the truth from it,
then `sweep run` of a subset design (`"method": "subset"`) for each seed and `sweep summary
--json`: the estimate, its 95 % interval, whether it covers the truth, the runs it took, and the
runs plain sampling needs for the same coefficient of variation ((1 − p)/(p δ²)) and for ±30 %
at 95 % (1.96² (1 − p)/(0.3² p)); the design point's β against the exact one ((onset − mean)/sd),
and importance sampling about it: its estimate, interval and whether that covers the truth.

Usage: check_subset.py [--sweep target/release/sweep] [--out DIR] [--n 1000] [--seeds 3]
                       [--cases theta:1e-2,theta:1e-4,theta:1e-6,h_d:1e-4] [--jobs 2]
Prints a Markdown table; exits 1 if fewer intervals cover the truth than 95 % coverage makes
plausible (a binomial tail below 1 %).
Dependencies: scipy (bash scripts/venv.sh).
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from scipy.stats import binom, norm

ROOT = Path(__file__).resolve().parent.parent
# The solver of the cases: the defaults. (At rtol 1e-6 a stick-slip cascade at the end of the
# round trip gives a false jump at θ0 = 8.5°, h_d = 5.8346 mm, which plain sampling and subset
# simulation both find: the engine's P(jump) is then not the onset's.)
SOLVER = {"rtol": 1e-8, "atol": 1e-9}
# The uncertain parameter of each case, its standard deviation, where the bisection looks for
# its onset, and the other parameters (Table 1 otherwise).
CASES = {
    "theta": ("theta0_deg", 0.2, (8.0, 10.0), {"h_d": 0.005}),
    "h_d": ("h_d", 0.0002, (0.003, 0.007), {"theta0_deg": 8.5}),
}


def jumps(sweep, fixed, name, x):
    args = [sweep, "simulate", "--rtol", str(SOLVER["rtol"]), "--atol", str(SOLVER["atol"])]
    for k, v in {**fixed, name: x}.items():
        args += ["--set", f"{k}={v!r}"]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return json.loads(out)["jumped"]


def onset(sweep, fixed, name, lo, hi, tol):
    """The onset between lo and hi, and the side that jumps (+1: above it)."""
    a, b = jumps(sweep, fixed, name, lo), jumps(sweep, fixed, name, hi)
    if a == b:
        sys.exit(f"{name}: no onset in [{lo}, {hi}] at {fixed}")
    side = 1 if b else -1
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if jumps(sweep, fixed, name, mid) == b:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi), side


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sweep", default=str(ROOT / "target/release/sweep"))
    ap.add_argument("--out", default="results/check_subset")
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--cases", default="theta:1e-2,theta:1e-4,theta:1e-6,h_d:1e-4")
    ap.add_argument("--jobs", default="2")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, covered, total, is_covered = [], 0, 0, 0
    onsets = {}
    for case in a.cases.split(","):
        key, p_target = case.split(":")
        name, sd, (lo, hi), fixed = CASES[key]
        if key not in onsets:
            onsets[key] = onset(a.sweep, fixed, name, lo, hi, sd * 1e-6)
        x0, side = onsets[key]
        # The mean that puts probability p_target beyond the onset.
        mean = x0 - side * sd * norm.isf(float(p_target))
        truth = norm.sf(side * (x0 - mean) / sd)
        for seed in range(a.seeds):
            spec = {
                "name": f"check_{key}_{p_target}_{seed}",
                "base": {**fixed, name: mean},
                "solver": SOLVER,
                "sample": {"n": a.n, "method": "subset", "seed": seed, "params": {name: {"normal": {"sd": sd}}}},
            }
            d = out / spec["name"]
            path = out / f"{spec['name']}.json"
            path.write_text(json.dumps(spec))
            t0 = time.time()
            subprocess.run(
                [a.sweep, "run", str(path), "--out", str(d), "--quiet", "--resume", "--jobs", a.jobs],
                check=True,
                capture_output=True,
            )
            wall = time.time() - t0
            s = json.loads(
                subprocess.run([a.sweep, "summary", str(d), "--json"], check=True, capture_output=True).stdout
            )[0]
            p, lo_ci, hi_ci, runs, cov = s["p_jump"], s["ci_low"], s["ci_high"], s["n"], s["cov"]
            ok = lo_ci <= truth <= hi_ci
            covered += ok
            total += 1
            beta = s.get("design_point", {}).get("beta", float("nan"))
            extra = s.get("design_point", {}).get("runs", 0) + (s.get("importance_sampling") or {}).get("runs", 0)
            runs -= extra
            imp = s.get("importance_sampling") or {"p_jump": float("nan"), "ci_low": float("nan"), "ci_high": float("nan")}
            is_ok = imp["ci_low"] <= truth <= imp["ci_high"]
            is_covered += is_ok
            plain_cov = (1 - truth) / (truth * cov**2)
            plain_30 = 1.96**2 * (1 - truth) / (0.3**2 * truth)
            rows.append(
                f"| {name} | {x0:.9g} | {truth:.3e} | {seed} | {p:.3e} | [{lo_ci:.2e}, {hi_ci:.2e}] | "
                f"{'yes' if ok else 'no'} | {cov:.2f} | {len(s['levels'])} | {runs} | {plain_cov:.3g} | "
                f"{plain_30:.3g} | {norm.isf(truth):.4f} | {beta:.4f} | {extra} | {imp['p_jump']:.3e} | "
                f"[{imp['ci_low']:.2e}, {imp['ci_high']:.2e}] | {'yes' if is_ok else 'no'} | {wall:.0f} |"
            )
            print(rows[-1], file=sys.stderr)
    print(
        "| parameter | onset | truth | seed | estimate | 95 % interval | covers | cov | levels | runs "
        "| plain, same cov | plain, ±30 % | β exact | β found | its runs and IS's | IS estimate | IS interval | IS covers | wall (s) |"
    )
    print("| --- " * 19 + "|")
    print("\n".join(rows))
    tail = binom.cdf(covered, total, 0.95)
    print(f"\n{covered} of {total} intervals cover the truth (P(≤ {covered} | 95 %) = {tail:.3f}); importance sampling: {is_covered}")
    return 1 if tail < 0.01 else 0


if __name__ == "__main__":
    sys.exit(main())
