#!/usr/bin/env python3
"""Sobol indices of a Saltelli design: for each output (jumped, jump_margin, and any further
--output of `sweep summary`), grouped bars of the first-order index S1 and the total index ST of
every sampled parameter, with the half-widths of their 95 % bootstrap intervals as error bars;
one panel per output and grid point (at most 6 grid points; choose with --grid-point G). Indices
that do not exist (an output constant over the design: null in the table) are marked n/a; error
bars reaching past the axis are clipped and their half-width written at the edge.

Reads OUT/sensitivity.parquet (from `sweep summary OUT`), where OUT is the sweep's output
directory (results/<name>). Dependencies: polars, pyarrow, matplotlib (bash scripts/venv.sh).
"""
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import polars as pl  # noqa: E402

from plot_map import UNITS, label  # noqa: E402

MAX_POINTS = 6
BARS = [("s1", "first order S1", "#1f77b4"), ("st", "total ST", "#ff7f0e")]


def panel(ax, rows, params, ylim):
    """Grouped S1/ST bars of one output at one grid point, error bars clipped to ylim."""
    x = np.arange(len(params))
    w = 0.38
    by = {r["param"]: r for r in rows.iter_rows(named=True)}
    if all(by[p][col] is None or np.isnan(by[p][col]) for p in params for col in ("s1", "st")):
        ax.text(0.5, 0.5, "no indices: the output is constant over A and B", transform=ax.transAxes,
                ha="center", va="center", fontsize=8, color="#555555")
        ax.set_xticks(x, params, fontsize=8)
        ax.set_xlim(-0.6, len(params) - 0.4)
        ax.set_ylim(*ylim)
        return
    for k, (col, name, color) in enumerate(BARS):
        off = (k - 0.5) * w
        v = np.array([np.nan if by[p][col] is None else by[p][col] for p in params], dtype=float)
        c = np.array([np.nan if by[p][col + "_conf"] is None else by[p][col + "_conf"] for p in params], dtype=float)
        ax.bar(x + off, np.nan_to_num(v), w, color=color, label=name, yerr=np.where(np.isfinite(c), c, 0),
               capsize=3, error_kw={"lw": 1, "ecolor": "#333333"})
        pad = 0.02 * (ylim[1] - ylim[0])
        for i in range(len(params)):
            if not np.isfinite(v[i]):
                ax.text(x[i] + off, pad, "n/a", ha="center", va="bottom", fontsize=7, rotation=90, color="#555555")
                continue
            clipped = not ylim[0] <= v[i] <= ylim[1]
            if clipped or (np.isfinite(c[i]) and (v[i] + c[i] > ylim[1] or v[i] - c[i] < ylim[0])):
                top = v[i] + (c[i] if np.isfinite(c[i]) else 0) > ylim[1]
                text = (f"{v[i]:.3g} " if clipped else "") + (f"±{c[i]:.3g}" if np.isfinite(c[i]) else "")
                ax.text(x[i] + off, ylim[1] - pad if top else ylim[0] + pad, text, ha="center",
                        va="top" if top else "bottom", fontsize=7, rotation=90, color="#222222",
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.axhline(0, color="black", lw=0.8)
    ax.set_xticks(x, params, fontsize=8)
    ax.set_ylim(*ylim)
    ax.grid(axis="y", alpha=0.3)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="sweep output directory of a Saltelli design, e.g. results/tol")
    ap.add_argument("--grid-point", type=int, action="append", metavar="G",
                    help="draw only this grid point (repeatable; default the first 6)")
    ap.add_argument("--plan", help="draw only this plan (default every Saltelli plan of the dataset)")
    ap.add_argument("-o", "--out", "--output", dest="output", type=Path, metavar="PNG",
                    help="PNG to write (default OUT/sensitivity.png)")
    a = ap.parse_args()

    sfile = a.out / "sensitivity.parquet"
    if not sfile.exists():
        raise SystemExit(f"{sfile}: no such file (it is written by `sweep summary {a.out}` for a Saltelli design)")
    t = pl.read_parquet(sfile)
    if a.plan:
        t = t.filter(pl.col("plan") == a.plan)
    if a.grid_point:
        t = t.filter(pl.col("grid_point").is_in(a.grid_point))
    if t.is_empty():
        raise SystemExit(f"{sfile}: no indices for this plan / grid point")
    axes_cols = t.columns[t.columns.index("grid_point") + 1:t.columns.index("output")]
    points = t.select(["plan", "grid_point"]).unique(maintain_order=True).rows()
    if len(points) > MAX_POINTS:
        print(f"note: {len(points)} grid points; drawing the first {MAX_POINTS} (choose with --grid-point G)")
        points = points[:MAX_POINTS]
    outputs = t["output"].unique(maintain_order=True).to_list()
    lo = min(-0.1, (t["s1"].drop_nans().min() or 0) - 0.05, (t["st"].drop_nans().min() or 0) - 0.05)
    hi = max(1.1, (t["s1"].drop_nans().max() or 0) + 0.05, (t["st"].drop_nans().max() or 0) + 0.05)
    ylim = (max(lo, -1.5), min(hi, 2.0))
    nrow, ncol = len(points), len(outputs)
    fig, axes = plt.subplots(nrow, ncol, figsize=(max(5.0, 4.6 * ncol), 3.6 * nrow), dpi=110, squeeze=False)
    for r, (plan, g) in enumerate(points):
        rows = t.filter((pl.col("plan") == plan) & (pl.col("grid_point") == g))
        params = rows["param"].unique(maintain_order=True).to_list()
        where = ", ".join(f"{c} = {label(c)[0] * v:g}{UNITS.get(c, '')}"
                          for c, v in (rows.select(axes_cols).row(0, named=True) if axes_cols else {}).items()
                          if v is not None)
        for k, out in enumerate(outputs):
            ax = axes[r][k]
            part = rows.filter(pl.col("output") == out)
            if part.is_empty():
                ax.set_visible(False)
                continue
            panel(ax, part, params, ylim)
            ax.set_title(f"{out}: {plan} grid point {g}{' (' + where + ')' if where else ''}, "
                         f"{part['sobol_n'][0]} base points", fontsize=9)
            if k == 0:
                ax.set_ylabel("Sobol index")
    fig.suptitle(f"{a.out.name}: Sobol indices per parameter (Saltelli design, error bars ± 95% bootstrap)",
                 fontsize=10)
    fig.tight_layout()
    handles = [plt.Rectangle((0, 0), 1, 1, color=color) for _, _, color in BARS]
    fig.legend(handles, [name for _, name, _ in BARS], loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2,
               fontsize=8, frameon=False)
    out = a.output or (a.out / "sensitivity.png")
    fig.savefig(out, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
