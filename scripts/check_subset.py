#!/usr/bin/env python3
"""Subset simulation against the truth on the wiper model: cases where the exact probability of
a jump follows from a bisected onset (a jump is the parameter beyond its onset, so P(jump) =
P(X beyond the onset) under its distribution): θ0, h_d or the friction law's A normal, θ0
uniform, and θ0 and h_d normal together (`theta_hd`: P = E_h[P(θ0 beyond its onset at h_d =
h)], the onset bisected at 25 values of h_d over ±6 sd and splined, the mean of θ0 solved for
the target).
Before a case runs, the outcome is checked to change once along the parameter over ±6 sd of
its mean (13 runs), so that the onset is the boundary.

For each case: the onset bisected with `sweep simulate` (the cases' solver), the truth from it,
then `sweep run` of a subset design (`"method": "subset"`) for each seed and `sweep summary
--json`: the estimate, its 95 % interval, whether it covers the truth, the runs it took, and the
runs plain sampling needs for the same coefficient of variation ((1 − p)/(p δ²)) and for ±30 %
at 95 % (1.96² (1 − p)/(0.3² p)); the design point's β against the exact one ((onset − mean)/sd),
and importance sampling about it: its estimate, interval and whether that covers the truth.

With `--method kriging` the surrogate (directional simulation) runs instead, with its default
n of 2d + 2 initial directions (`--n` ignored); it has no levels and no importance sampling, and
its design point costs no runs.

Usage: check_subset.py [--sweep target/release/sweep] [--out DIR] [--n 1000] [--seeds 3]
                       [--cases theta:1e-2,theta:1e-4,theta:1e-6,h_d:1e-4] [--jobs 2]
                       [--method subset|kriging] [--first-seed 0]
       (cases: theta, h_d, A, theta_u (uniform, ±0.5°), theta_hd (two at a time))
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
    "A": ("A", 0.02, (0.4, 0.5), {"theta0_deg": 8.5, "h_d": 0.005}),
    "theta_u": ("theta0_deg", None, (8.0, 10.0), {"h_d": 0.005}),
    "theta_hd": ("theta0_deg", 0.2, (3.0, 14.0), {"h_d": 0.005}),
}
# theta_u: θ0 uniform over its mean ± this (°); theta_hd: h_d normal with this sd (m).
HALF_WIDTH = 0.5
HD_SD = 0.0002


def single_crossing(sweep, fixed, name, x0, side, lo, hi):
    """Exits unless the outcome changes once along the parameter over [lo, hi], at the onset."""
    for k in range(13):
        x = lo + (hi - lo) * k / 12
        if abs(x - x0) < 1e-9 * max(1.0, abs(x0)):
            continue
        want = (x - x0) * side > 0
        if jumps(sweep, fixed, name, x) != want:
            sys.exit(f"{name} = {x!r} at {fixed}: {'no ' if want else ''}jump, against the onset {x0!r}: "
                     "the onset is not the boundary here")


def two_at_a_time(sweep, p_target):
    """theta_hd: the onsets of θ0 at h_d = mean + x·sd for x from −6 to 6 in steps of ½ (where θ0
    up to the bracket's top does not jump, that h_d contributes nothing), a cubic spline through
    them, the mean of θ0 that puts p_target beyond them (Simpson's rule over x), the truth, and
    the spec's base and params."""
    from scipy.interpolate import CubicSpline
    from scipy.optimize import brentq

    name, sd, (lo, hi), fixed = CASES["theta_hd"]
    xs = [k / 2 for k in range(-12, 13)]
    onsets = []
    for x in xs:
        at = {"h_d": fixed["h_d"] + HD_SD * x}
        if not jumps(sweep, at, name, hi):
            onsets.append(None)
            continue
        o, side = onset(sweep, at, name, lo, hi, sd * 1e-6)
        if side != 1:
            sys.exit(f"theta_hd: at {at} the jump is below the onset")
        onsets.append(o)
    known = [(x, o) for x, o in zip(xs, onsets) if o is not None]
    if any(o is None for o in onsets[len(onsets) - len(known):]):
        sys.exit(f"theta_hd: the h_d without an onset below {hi}° are not all at its low end: {onsets}")
    spline = CubicSpline([x for x, _ in known], [o for _, o in known])
    x_lo = known[0][0]
    grid = [x_lo + (6 - x_lo) * i / 4000 for i in range(4001)]
    h = (6 - x_lo) / 4000
    simpson = [1 if i in (0, 4000) else 4 if i % 2 else 2 for i in range(4001)]

    def prob(m):
        return h / 3 * sum(c * norm.pdf(x) * norm.sf((spline(x) - m) / sd) for c, x in zip(simpson, grid))

    mean = brentq(lambda m: prob(m) - float(p_target), lo - 3, hi)
    for x, o in known[:: max(1, len(known) // 4)]:
        single_crossing(sweep, {"h_d": fixed["h_d"] + HD_SD * x}, name, o, 1, mean - 6 * sd, mean + 6 * sd)
    base = {"h_d": fixed["h_d"], name: float(mean)}
    params = {name: {"normal": {"sd": sd}}, "h_d": {"normal": {"sd": HD_SD}}}
    return min(o for _, o in known), float(mean), float(prob(mean)), base, params


def jumps(sweep, fixed, name, x):
    args = [sweep, "simulate", "--rtol", str(SOLVER["rtol"]), "--atol", str(SOLVER["atol"])]
    for k, v in {**fixed, name: x}.items():
        args += ["--set", f"{k}={float(v)!r}"]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(args)}: {r.stderr.strip()}")
    return json.loads(r.stdout)["jumped"]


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
    ap.add_argument("--method", default="subset", choices=["subset", "kriging"])
    ap.add_argument("--first-seed", type=int, default=0)
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, covered, total, is_covered = [], 0, 0, 0
    onsets = {}
    for case in a.cases.split(","):
        key, p_target = case.split(":")
        name, sd, (lo, hi), fixed = CASES[key]
        if key == "theta_hd":
            x0, mean, truth, base, params = two_at_a_time(a.sweep, p_target)
        else:
            if key not in onsets:
                onsets[key] = onset(a.sweep, fixed, name, lo, hi, (sd or HALF_WIDTH) * 1e-6)
            x0, side = onsets[key]
            if sd is None:
                # Uniform over mean ± w: p_target of it beyond the onset.
                w = HALF_WIDTH
                mean = x0 - side * w * (1 - 2 * float(p_target))
                truth = (side * (mean - x0) + w) / (2 * w)
                params = {name: {"uniform": [mean - w, mean + w]}}
                single_crossing(a.sweep, fixed, name, x0, side, mean - w, mean + w)
            else:
                # The mean that puts probability p_target beyond the onset.
                mean = x0 - side * sd * norm.isf(float(p_target))
                truth = norm.sf(side * (x0 - mean) / sd)
                params = {name: {"normal": {"sd": sd}}}
                single_crossing(a.sweep, fixed, name, x0, side, mean - 6 * sd, mean + 6 * sd)
            base = {**fixed, name: mean}
        for seed in range(a.first_seed, a.first_seed + a.seeds):
            n = a.n if a.method == "subset" else 2 * len(params) + 2
            spec = {
                "name": f"check_{a.method}_{key}_{p_target}_{seed}",
                "base": base,
                "solver": SOLVER,
                "sample": {"n": n, "method": a.method, "seed": seed, "params": params},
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
            p, lo_ci, hi_ci, runs = s["p_jump"], s["ci_low"], s["ci_high"], s["n"]
            cov = s["cov"] if s.get("cov") is not None else float("nan")
            ok = lo_ci <= truth <= hi_ci
            covered += ok
            total += 1
            beta = s.get("design_point", {}).get("beta", float("nan"))
            extra = s.get("design_point", {}).get("runs", 0) + (s.get("importance_sampling") or {}).get("runs", 0)
            runs -= extra
            imp = s.get("importance_sampling") or {"p_jump": float("nan"), "ci_low": float("nan"), "ci_high": float("nan")}
            is_ok = imp["ci_low"] <= truth <= imp["ci_high"]
            is_covered += is_ok
            plain_cov = (1 - truth) / (truth * cov**2) if cov else float("nan")
            plain_30 = 1.96**2 * (1 - truth) / (0.3**2 * truth)
            rows.append(
                f"| {key} | {x0:.9g} | {truth:.3e} | {seed} | {p:.3e} | [{lo_ci:.2e}, {hi_ci:.2e}] | "
                f"{'yes' if ok else 'no'} | {cov:.2f} | {len(s.get('levels', []))} | {runs} | {plain_cov:.3g} | "
                f"{plain_30:.3g} | {norm.isf(truth):.4f} | {beta:.4f} | {extra} | {imp['p_jump']:.3e} | "
                f"[{imp['ci_low']:.2e}, {imp['ci_high']:.2e}] | {'yes' if is_ok else 'no'} | {wall:.0f} |"
            )
            print(rows[-1], file=sys.stderr)
    print(
        "| parameter | onset | truth | seed | estimate | 95 % interval | covers | cov | levels | runs "
        "| plain, same cov | plain, ±30 % | Φ⁻¹(1 − truth) | β found | its runs and IS's | IS estimate | IS interval | IS covers | wall (s) |"
    )
    print("| --- " * 19 + "|")
    print("\n".join(rows))
    tail = binom.cdf(covered, total, 0.95)
    print(f"\n{covered} of {total} intervals cover the truth (P(≤ {covered} | 95 %) = {tail:.3f}); importance sampling: {is_covered}")
    return 1 if tail < 0.01 else 0


if __name__ == "__main__":
    sys.exit(main())
