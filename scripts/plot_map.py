#!/usr/bin/env python3
"""Jump map of a sweep: jump / no jump over two swept parameters, each grid run coloured by its
jump time (or by where in the stroke it jumps, or, for a sweep with `after_jump: continue`, by
what it did after the lift-off: lift-offs, time off the glass, gap, landing speed, chatter rate),
with the boundary curves of boundary.parquet (from `sweep boundary`) drawn on top. When the sweep varies further parameters, the map has one
panel per combination of them (or select one with --where NAME=VALUE).

For a sampled design, `--color p_jump` draws instead the probability map of OUT/summary.parquet
(from `sweep summary OUT`): each grid point's cell coloured by p_jump, annotated with p_jump and
the half-width of its 95 % interval when the grid has at most 60 cells, with the nominal boundary
of a sweep without sampling drawn on top (--onset DIR: that sweep's output directory).

Reads OUT/runs/*.parquet (or OUT/summary.parquet) and, if present, the boundary.parquet of OUT
(or of --onset DIR), where OUT is the sweep's output directory (results/<name>).
Dependencies: polars, pyarrow, matplotlib (bash scripts/venv.sh).
"""
import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import polars as pl  # noqa: E402
from matplotlib.colors import ListedColormap, LogNorm, Normalize  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

SCALE = {"h_d": (1e3, "h_d (mm)"), "theta0_deg": (1.0, "attack angle θ0 (deg)"), "theta_c_deg": (1.0, "θ_c (deg)"),
         "B": (1.0, "B (s/m)"), "theta0_swing_deg": (1.0, "attack-angle swing over the stroke (deg)")}
UNITS = {"h_d": " mm", "theta0_deg": "°", "theta_c_deg": "°", "B": " s/m", "omega": " rad/s", "amplitude": " m"}
MAX_PANELS = 12
ANNOTATE_CELLS = 60  # p_jump maps with at most this many cells per panel have each cell annotated
# What --color can show: the column, its colour-bar label, and whether on a log scale.
COLORS = {
    "t_jump": ("time of the jump (s)", False),
    "stroke_jump": ("stroke position at the jump, y/(2a)", False),
    "lift_offs": ("lift-offs in the run (after_jump: continue)", True),
    "airborne_fraction": ("fraction of the run off the glass", False),
    "max_gap": ("largest gap between tip and glass (m)", True),
    "max_landing_speed": ("largest landing speed (m/s)", True),
    "chatter_rate": ("chatter rate: lift-offs per second in repeated episodes (1/s)", True),
    "p_jump": ("probability of a jump", False),  # a sampled design's summary.parquet: see p_jump_map
}


def label(name):
    return SCALE.get(name, (1.0, name))


def edges(v, log=False):
    """Cell edges around sorted centres v (midpoints, ends extended by half a spacing)."""
    if log:
        return np.exp(edges(np.log(v)))
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def swept(df):
    """The parameter columns (between run_index and method) that take more than one value."""
    cols = df.columns
    params = cols[cols.index("run_index") + 1:cols.index("method")]
    return [c for c in params if df[c].n_unique() > 1]


def panel(ax, a, grid, bound, cmap_range):
    """One map: cells of the grid runs, boundary curves on top. Returns the colour mesh, if any."""
    (xs, _), (ys, _) = label(a.x), label(a.y)
    xv = sorted(grid[a.x].unique().to_list())
    yv = sorted(grid[a.y].unique().to_list())
    counts = {s: len(grid.filter(pl.col("status") == st)) for s, st in [("no jump", "no_jump"), ("jump", "jumped"), ("failed", "failed")]}
    if len(grid) < 0.9 * len(xv) * len(yv):  # not a grid (e.g. bisection runs): one point per run
        mappable = None
        for st, color in [("no_jump", "#9e9e9e"), ("jumped", None), ("failed", "#e41a1c")]:
            part = grid.filter(pl.col("status") == st)
            if not len(part):
                continue
            if color is None:
                kw = {"c": part[a.color], "cmap": "viridis", "norm": norm(a, cmap_range)}
            else:
                kw = {"c": color}
            sc = ax.scatter(part[a.x] * xs, part[a.y] * ys, s=14, **kw)
            mappable = sc if color is None else mappable
        draw_boundary(ax, a, bound)
        if a.logy:
            ax.set_yscale("log")
        return mappable, counts
    xi = {v: i for i, v in enumerate(xv)}
    yi = {v: i for i, v in enumerate(yv)}
    nan = float("nan")
    z = np.full((len(yv), len(xv)), nan)  # colour of jumped cells
    state = np.full((len(yv), len(xv)), -1.0)  # -1 not run, 0 no jump, 1 jump, 2 failed
    for r in grid.select([a.x, a.y, "status", a.color]).iter_rows(named=True):
        i, j = yi[r[a.y]], xi[r[a.x]]
        state[i, j] = {"no_jump": 0, "jumped": 1, "failed": 2}[r["status"]]
        if r["status"] == "jumped" and r[a.color] is not None and (r[a.color] > 0 or not COLORS[a.color][1]):
            z[i, j] = r[a.color]
    ex, ey = edges(np.array(xv) * xs), edges(np.array(yv) * ys, log=a.logy)
    ax.pcolormesh(ex, ey, np.where(state == 0, 0.0, nan), cmap=ListedColormap(["#dcdcdc"]), vmin=0, vmax=1)
    mesh = None
    if (state == 1).any():
        mesh = ax.pcolormesh(ex, ey, z, cmap="viridis", norm=norm(a, cmap_range))
    if (state == 2).any():
        ax.pcolormesh(ex, ey, np.where(state == 2, 1.0, nan), cmap=ListedColormap(["#e41a1c"]), vmin=0, vmax=1)
    draw_boundary(ax, a, bound)
    if a.logy:
        ax.set_yscale("log")
    return mesh, counts


def norm(a, cmap_range):
    """The colour scale of the jumped cells: linear, or logarithmic for counts and sizes."""
    lo, hi = cmap_range
    if COLORS[a.color][1] and lo > 0:
        return LogNorm(vmin=lo, vmax=max(hi, lo * 1.0001))
    return Normalize(vmin=lo, vmax=hi)


def draw_boundary(ax, a, bound):
    """The boundary curves: critical value against the y parameter, one line per transition."""
    if bound is None or not len(bound):
        return
    (xs, _), (ys, _) = label(a.x), label(a.y)
    for (direction, k), part in bound.sort(a.y).group_by(["direction", "transition"], maintain_order=True):
        style = "-" if direction == "onset" else "--"
        ax.plot(part["critical"] * xs, part[a.y] * ys, style, color="crimson", lw=1.6, marker="o", ms=2.5,
                label=f"boundary ({direction}{'' if k == 0 else ' ' + str(k + 1)})")


def read_boundary(a):
    """The boundary table to draw: boundary.parquet of --onset DIR, else of OUT; None when absent or
    not over --x against --y."""
    bfile = (a.onset or a.out) / "boundary.parquet"
    if a.onset is not None and not bfile.exists():
        print(f"note: {bfile} does not exist, no boundary drawn")
    bound = pl.read_parquet(bfile) if bfile.exists() else None
    if bound is not None and (not len(bound) or bound["axis"][0] != a.x or a.y not in bound.columns):
        if a.onset is not None:
            print(f"note: {bfile} is not a boundary in {a.x} along {a.y}, not drawn")
        bound = None
    return bound


def p_jump_panel(ax, a, points, bound):
    """One probability map: a cell per grid point coloured by p_jump (annotated when the grid is
    small), the boundary curves on top. Returns the colour mesh, the number of grid points without
    a finished sample, and whether the cells were annotated."""
    (xs, _), (ys, _) = label(a.x), label(a.y)
    xv = sorted(points[a.x].unique().to_list())
    yv = sorted(points[a.y].unique().to_list())
    xi = {v: i for i, v in enumerate(xv)}
    yi = {v: i for i, v in enumerate(yv)}
    nan = float("nan")
    z = np.full((len(yv), len(xv)), nan)
    none = np.full((len(yv), len(xv)), nan)  # grid points without a finished sample
    ex, ey = edges(np.array(xv) * xs), edges(np.array(yv) * ys, log=a.logy)
    cells = []
    for r in points.select([a.x, a.y, "p_jump", "ci_low", "ci_high", "failed"]).iter_rows(named=True):
        i, j = yi[r[a.y]], xi[r[a.x]]
        if r["p_jump"] is None:
            none[i, j] = 1.0
        else:
            z[i, j] = r["p_jump"]
        cells.append((i, j, r))
    mesh = ax.pcolormesh(ex, ey, z, cmap="viridis", norm=Normalize(vmin=0, vmax=1))
    if not np.isnan(none).all():
        ax.pcolormesh(ex, ey, none, cmap=ListedColormap(["#e41a1c"]), vmin=0, vmax=1)
    annotate = len(xv) * len(yv) <= ANNOTATE_CELLS
    if annotate:
        for i, j, r in cells:
            cx = (ex[j] + ex[j + 1]) / 2
            cy = math.sqrt(ey[i] * ey[i + 1]) if a.logy else (ey[i] + ey[i + 1]) / 2
            if r["p_jump"] is None:
                text, color = "no finished\nsample", "white"
            else:
                text = f"{r['p_jump']:.2f}\n±{(r['ci_high'] - r['ci_low']) / 2:.2f}"
                text += f"\n{r['failed']} failed" if r["failed"] else ""
                color = "white" if r["p_jump"] < 0.6 else "black"
            ax.text(cx, cy, text, ha="center", va="center", fontsize=7, color=color)
    draw_boundary(ax, a, bound)
    if a.logy:
        ax.set_yscale("log")
    return mesh, int(np.isfinite(none).sum()), annotate


def p_jump_map(a):
    """--color p_jump: the probability map of a sampled design from OUT/summary.parquet."""
    sfile = a.out / "summary.parquet"
    if not sfile.exists():
        raise SystemExit(f"{sfile}: no such file (--color p_jump needs a sampled design's summary: "
                         f"run `sweep summary {a.out}` first)")
    points = pl.read_parquet(sfile)
    axes_cols = points.columns[points.columns.index("grid_point") + 1:points.columns.index("method")]
    if a.x not in axes_cols or a.y not in axes_cols:
        raise SystemExit(f"{sfile}: --x {a.x} and --y {a.y} must both be grid axes of the sampled plan; "
                         f"its axes are {axes_cols or 'none'}")
    bound = read_boundary(a)
    for w in a.where:
        name, value = w.split("=", 1)
        if name not in axes_cols:
            raise SystemExit(f"--where {w}: {name} is not a grid axis of {sfile} ({axes_cols})")
        keep = (pl.col(name) - float(value)).abs() <= 1e-12 * max(1.0, abs(float(value)))
        points = points.filter(keep)
        if bound is not None and name in bound.columns:
            bound = bound.filter(keep)
    points = points.filter(pl.col(a.x).is_not_null() & pl.col(a.y).is_not_null())
    if points.is_empty():
        raise SystemExit(f"{sfile}: no grid points to plot")
    extra = ["plan"] if points["plan"].n_unique() > 1 else []
    extra += [c for c in axes_cols if c not in (a.x, a.y) and points[c].n_unique() > 1]
    combos = points.select(extra).unique().sort(extra).rows(named=True) if extra else [{}]
    if len(combos) > MAX_PANELS:
        raise SystemExit(f"{len(combos)} combinations of {extra}: choose some with --where NAME=VALUE")
    ncol = min(3, len(combos))
    nrow = math.ceil(len(combos) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(8 if ncol == 1 else 5.2 * ncol, 5.5 if nrow == 1 else 4.2 * nrow),
                             dpi=110, squeeze=False)
    mesh, empty, annotated = None, 0, False
    for k, combo in enumerate(combos):
        ax = axes[k // ncol][k % ncol]
        sel = pl.all_horizontal([pl.col(c) == v for c, v in combo.items()]) if combo else pl.lit(True)
        cols = [c for c in combo if c != "plan"]
        b = bound.filter(pl.all_horizontal([pl.col(c) == combo[c] for c in cols])) \
            if bound is not None and cols and all(c in bound.columns for c in cols) else bound
        mesh, e, ann = p_jump_panel(ax, a, points.filter(sel), b)
        empty, annotated = empty + e, annotated or ann
        if combo:
            ax.set_title(", ".join(f"{c} = {v}" if c == "plan" else f"{c} = {label(c)[0] * v:g}{UNITS.get(c, '')}"
                                   for c, v in combo.items()), fontsize=9)
        ax.set_xlabel(label(a.x)[1])
        ax.set_ylabel(label(a.y)[1])
    for k in range(len(combos), nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    cb = fig.colorbar(mesh, ax=axes.ravel().tolist())
    cb.set_label(COLORS["p_jump"][0])
    handles = [Patch(color="#e41a1c", label=f"no finished sample ({empty})")] if empty else []
    lines, labels = axes[0][0].get_legend_handles_labels()
    seen = dict(zip(labels, lines))
    if handles or seen:
        axes[0][0].legend(handles + list(seen.values()), [h.get_label() for h in handles] + list(seen.keys()),
                          loc="upper left", fontsize=8, framealpha=0.9)
    methods = ", ".join(sorted(points["method"].unique().to_list()))
    ns = sorted(points["n"].unique().to_list())
    title = f"{a.out.name}: probability of a jump ({methods}, n = {'/'.join(map(str, ns))} per grid point"
    title += ", ± half-width of the 95% Wilson interval)" if annotated else ")"
    if bound is not None:
        title += f"\nnominal boundary from {(a.onset or a.out).name} (bracket ≤ {bound['width'].max():.3g} {a.x})"
    fig.suptitle(title, fontsize=10)
    out = a.output or (a.out / "map.png")
    fig.savefig(out, bbox_inches="tight")
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="sweep output directory, e.g. results/default")
    ap.add_argument("--x", default="theta0_deg", help="parameter on the x axis (default theta0_deg)")
    ap.add_argument("--y", default="h_d", help="parameter on the y axis (default h_d)")
    ap.add_argument("--color", default="t_jump", choices=list(COLORS),
                    help="colour of jumped runs: t_jump (default), stroke_jump, or after a lift-off (a sweep with "
                         "after_jump: continue) lift_offs, airborne_fraction, max_gap, max_landing_speed, chatter_rate; "
                         "or p_jump: a sampled design's probability of a jump per grid point (OUT/summary.parquet)")
    ap.add_argument("--where", action="append", default=[], metavar="NAME=VALUE",
                    help="keep only runs with this parameter value (repeatable)")
    ap.add_argument("--logy", action="store_true", help="log scale on the y axis (for logspace axes)")
    ap.add_argument("--onset", type=Path, metavar="DIR",
                    help="draw the boundary.parquet of DIR (e.g. a nominal sweep's output directory) instead of OUT's")
    ap.add_argument("-o", "--output", type=Path, help="PNG to write (default OUT/map.png)")
    a = ap.parse_args()
    if a.color == "p_jump":
        return p_jump_map(a)

    runs = pl.read_parquet(str(a.out / "runs" / "*.parquet"))
    bound = read_boundary(a)
    for w in a.where:
        name, value = w.split("=", 1)
        keep = (pl.col(name) - float(value)).abs() <= 1e-12 * max(1.0, abs(float(value)))
        runs = runs.filter(keep)
        if bound is not None and name in bound.columns:
            bound = bound.filter(keep)
    # The runs a boundary search added are not grid cells (datasets before results version 12
    # have no `origin`: all their runs are drawn).
    grid = runs.filter(pl.col("origin") == "plan") if "origin" in runs.columns else runs
    if grid.is_empty():  # a boundary search without a grid: use all its runs
        grid = runs
    if grid.is_empty():
        raise SystemExit(f"{a.out}: no runs to plot")
    extra = [c for c in swept(grid) if c not in (a.x, a.y)]
    combos = grid.select(extra).unique().sort(extra).rows(named=True) if extra else [{}]
    if len(combos) > MAX_PANELS:
        raise SystemExit(f"{len(combos)} combinations of {extra}: choose some with --where NAME=VALUE")

    if a.color not in grid.columns or (a.color in ("lift_offs",) and grid[a.color].null_count() == len(grid)):
        raise SystemExit(f"{a.out}: no {a.color} column with values (--color {a.color} needs a sweep with "
                         "span.after_jump: continue)")
    jumped = grid.filter(pl.col("status") == "jumped")[a.color].drop_nulls()
    if COLORS[a.color][1]:
        jumped = jumped.filter(jumped > 0)
    cmap_range = (jumped.min(), jumped.max()) if len(jumped) else (0, 1)
    ncol = min(3, len(combos))
    nrow = math.ceil(len(combos) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(8 if ncol == 1 else 5.2 * ncol, 5.5 if nrow == 1 else 4.2 * nrow),
                             dpi=110, squeeze=False)
    mesh, totals = None, {"no jump": 0, "jump": 0, "failed": 0}
    for k, combo in enumerate(combos):
        ax = axes[k // ncol][k % ncol]
        sel = pl.all_horizontal([pl.col(c) == v for c, v in combo.items()]) if combo else pl.lit(True)
        b = bound.filter(sel) if bound is not None and all(c in bound.columns for c in combo) else bound
        m, counts = panel(ax, a, grid.filter(sel), b, cmap_range)
        mesh = mesh or m
        for s, n in counts.items():
            totals[s] += n
        if combo:
            ax.set_title(", ".join(f"{c} = {label(c)[0] * v:g}{UNITS.get(c, '')}" for c, v in combo.items()), fontsize=9)
        ax.set_xlabel(label(a.x)[1])
        ax.set_ylabel(label(a.y)[1])
    for k in range(len(combos), nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    if mesh is not None:
        cb = fig.colorbar(mesh, ax=axes.ravel().tolist())
        cb.set_label(COLORS[a.color][0])
    handles = [Patch(color="#dcdcdc", label=f"no jump ({totals['no jump']})")]
    if totals["jump"]:
        handles.append(Patch(color=plt.get_cmap("viridis")(0.6), label=f"jump ({totals['jump']})"))
    if totals["failed"]:
        handles.append(Patch(color="#e41a1c", label=f"failed ({totals['failed']})"))
    lines, labels = axes[0][0].get_legend_handles_labels()
    seen = dict(zip(labels, lines))
    axes[0][0].legend(handles + list(seen.values()), [h.get_label() for h in handles] + list(seen.keys()),
                      loc="upper left", fontsize=8, framealpha=0.9)
    title = f"{a.out.name}: jump map"
    if bound is not None:
        title += f" and boundary (bracket ≤ {bound['width'].max():.3g} {a.x})"
    fig.suptitle(title, fontsize=10)
    out = a.output or (a.out / "map.png")
    fig.savefig(out, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
