#!/usr/bin/env python3
"""Checks the Sobol indices of `sweep summary` against SALib on the same runs: for every grid
point of every Saltelli plan of a dataset, the runs are put in plan order (row j of grid point g
is the run with run_index g·n(d+2) + j, SALib's order for calc_second_order=False: per base
point A, AB_1..AB_d, B), and SALib.analyze.sobol.analyze (1000 bootstrap resamples, 95 %) is run
on the outputs jumped (0/1) and jump_margin. The point estimates S1 and ST must agree to 1e-9
(same estimator, same data); the interval half-widths, both random bootstraps, to within 35 % of
each other. Base points with a failed run or a null output are left out, as the summary leaves
them out; an output constant over A and B has no indices (null in the summary, 0 in SALib).

Usage: check_salib.py OUT [--plan NAME] [--sweep target/release/sweep | --summary FILE] [--tol 1e-9]
                        [--conf-rel 0.35]
Prints a table per grid point; exits 1 on a disagreement, 2 when the runs do not make a complete
design (a missing or doubled plan index) or the dataset has no Saltelli plan.
Dependencies: polars, numpy, SALib (bash scripts/venv.sh).
"""
import argparse
import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow.parquet as pq
from SALib.analyze import sobol

ROOT = Path(__file__).resolve().parent.parent
OUTPUTS = ["jumped", "jump_margin"]


def sweep_binary(path):
    """The sweep binary: the one given, or the debug build when the default release one is absent."""
    p = Path(path)
    if not p.is_absolute() and not p.exists():
        p = ROOT / p
    if not p.exists() and Path(path) == Path("target/release/sweep"):
        p = ROOT / "target/debug/sweep"
    if not p.exists():
        raise SystemExit(f"no sweep binary at {path} (nor target/debug/sweep): build it or pass --sweep")
    return p


def plan_runs(runs_dir, plans, name):
    """The stored runs of plan `name`: every part when the dataset holds one plan, else the parts
    whose metadata carries that plan's spec alone (a compacted part of several plans cannot be split)."""
    files = sorted(runs_dir.glob("*.parquet"))
    if len(plans) > 1:
        keep = []
        for f in files:
            spec = json.loads(pq.ParquetFile(f).metadata.metadata.get(b"wiper_jump.spec", b"null"))
            if isinstance(spec, dict) and spec.get("name") == name:
                keep.append(f)
            elif not isinstance(spec, dict):
                print(f"{f.name} carries several plans: the runs of {name} cannot be told apart", file=sys.stderr)
                sys.exit(2)
        files = keep
    return pl.concat([pl.read_parquet(f) for f in files], how="diagonal_relaxed") if files else None


def salib_indices(params, rows, y):
    """SALib's indices of output y (one value per row of the grid point, in plan order)."""
    problem = {"num_vars": len(params), "names": params,
               "bounds": [[float(rows[p].min()), float(rows[p].max()) + (rows[p].min() == rows[p].max())]
                          for p in params]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sobol.analyze(problem, y, calc_second_order=False, num_resamples=1000, conf_level=0.95, seed=1)


def raw_s1(y, d):
    """The first-order estimator on y as given (not standardised): mean(B (AB_i - A)) / var(A, B)."""
    m = y.reshape(-1, d + 2)
    a, b = m[:, 0], m[:, d + 1]
    return [np.mean(b * (m[:, 1 + i] - a)) / np.var(np.r_[a, b]) for i in range(d)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="dataset directory of a Saltelli plan, e.g. results/tol")
    ap.add_argument("--plan", help="the plan to check (default every Saltelli plan)")
    ap.add_argument("--sweep", default="target/release/sweep",
                    help="sweep binary (default target/release/sweep, else target/debug/sweep)")
    ap.add_argument("--tol", type=float, default=1e-9, help="largest difference of S1 and ST (default 1e-9)")
    ap.add_argument("--conf-rel", type=float, default=0.35,
                    help="largest relative difference of the interval half-widths (default 0.35)")
    ap.add_argument("--summary", type=Path, help="read the summary JSON from this file instead of running sweep summary")
    a = ap.parse_args()

    runs_dir = a.out / "runs"
    study = json.loads((a.out / "runs.state" / "study.json").read_text())
    run_plans = [p for p in study["plans"] if p["command"] == "run"]
    plans = [p for p in run_plans if (p["spec"].get("sample") or {}).get("method") == "saltelli"
             and (a.plan is None or p["name"] == a.plan)]
    if not plans:
        print(f"{a.out}: no Saltelli plan{' named ' + a.plan if a.plan else ''}", file=sys.stderr)
        sys.exit(2)
    if a.summary:
        text = a.summary.read_text()
    else:
        text = subprocess.run([str(sweep_binary(a.sweep)), "summary", str(a.out), "--json"], check=True,
                              capture_output=True, text=True).stdout
    summary = {(s["plan"], s["grid_point"]): s for s in json.loads(text)}

    bad, broken = 0, False
    for plan in plans:
        name, sample = plan["name"], plan["spec"]["sample"]
        params = list(sample["params"])
        n, d = sample["n"], len(sample["params"])
        rpp = n * (d + 2)
        points = sorted(g for (p, g) in summary if p == name)
        runs = plan_runs(runs_dir, run_plans, name)
        if runs is None or not points:
            print(f"{name}: no runs or no summary", file=sys.stderr)
            sys.exit(2)
        runs = runs.unique("run_id", keep="first", maintain_order=True)  # the same run stored twice
        runs = runs.filter(pl.col("run_index") < len(points) * rpp).with_columns(
            (pl.col("run_index") // rpp).alias("_g"), (pl.col("run_index") % rpp).alias("_j"))
        doubled = runs.group_by("run_index").len().filter(pl.col("len") > 1)
        if len(doubled):
            print(f"{name}: {len(doubled)} plan indices held by more than one run, e.g. "
                  f"{doubled['run_index'].sort().head(5).to_list()}", file=sys.stderr)
            broken = True
        missing = sorted(set(range(len(points) * rpp)) - set(runs["run_index"].to_list()))
        if missing:
            print(f"{name}: {len(missing)} of {len(points) * rpp} plan indices missing, e.g. {missing[:10]}",
                  file=sys.stderr)
            broken = True
        if broken:
            continue
        print(f"plan {name}: saltelli n={n}, d={d} ({', '.join(params)}), {rpp} runs per grid point, "
              f"{len(points)} grid point(s); tolerance {a.tol:g} on S1/ST, {a.conf_rel:.0%} on conf")
        for g in points:
            s = summary[(name, g)]
            rows = runs.filter(pl.col("_g") == g).sort("_j")
            ok_rows = (rows["status"] != "failed").to_numpy().reshape(n, d + 2).all(axis=1)
            where = ", ".join(f"{k}={v:g}" for k, v in s["point"].items()) or "base"
            print(f"\ngrid point {g} ({where}): sobol_n {s.get('sobol_n')} in the summary, "
                  f"{int(ok_rows.sum())} base points without a failed run")
            print(f"  {'output':<12}{'param':<12}{'':>4}{'rust':>13}{'SALib':>13}{'diff':>11}"
                  f"{'rust conf':>12}{'SALib conf':>12}{'rel':>7}  verdict")
            for out in OUTPUTS:
                y = rows[out].cast(pl.Float64).fill_null(np.nan).to_numpy().reshape(n, d + 2)
                use = ok_rows & np.isfinite(y).all(axis=1)
                ym = y[use].ravel()
                rust = (s.get("sobol") or {}).get(out)
                if use.sum() < 2:
                    print(f"  {out:<12}fewer than 2 usable base points; summary has "
                          f"{'no' if rust is None else 'an'} entry")
                    bad += rust is not None
                    continue
                if rust is None:
                    print(f"  {out:<12}missing from the summary's sobol")
                    bad += 1
                    continue
                ab = y[use][:, [0, d + 1]]
                if np.var(ab) == 0:  # constant over A and B: undefined indices
                    nulls = all(v is None for p in params for v in rust[p].values())
                    print(f"  {out:<12}constant over A and B ({ab.flat[0]:g}): summary "
                          f"{'null (ok)' if nulls else 'not null (BAD)'}, SALib gives 0")
                    bad += not nulls
                    continue
                si = salib_indices(params, rows, ym)
                raw = raw_s1(ym, d)
                for i, p in enumerate(params):
                    for key, pos in (("S1", 0), ("ST", 1)):
                        r, sv = rust[p][key], float(si[key][i])
                        rc, sc = rust[p][key + "_conf"], float(si[key + "_conf"][i])
                        diff = abs(r - sv) if r is not None else float("inf")
                        good = diff <= a.tol * max(1.0, abs(sv))
                        rel = (abs(rc - sc) / max(abs(rc), abs(sc)) if max(abs(rc), abs(sc)) > 0 else 0.0) \
                            if rc is not None else float("inf")
                        cgood = rel <= a.conf_rel
                        verdict = "ok" if good and cgood else ", ".join(
                            x for x in ["estimate differs" if not good else "", "conf differs" if not cgood else ""] if x)
                        if not good and key == "S1" and r is not None and abs(r - raw[i]) <= a.tol * max(1.0, abs(r)):
                            verdict += f" (rust = unstandardised S1 {raw[i]:.6g}: SALib standardises Y first)"
                        bad += not (good and cgood)
                        fmt = lambda v: "null" if v is None else f"{v:.6g}"  # noqa: E731
                        print(f"  {out if pos == 0 and i == 0 else '':<12}{p if pos == 0 else '':<12}{key:>4}"
                              f"{fmt(r):>13}{sv:>13.6g}{diff:>11.2e}{fmt(rc):>12}{sc:>12.4g}{rel:>7.0%}  {verdict}")
    if broken:
        sys.exit(2)
    print(f"\n{'all indices agree' if not bad else f'{bad} disagreement(s)'}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
