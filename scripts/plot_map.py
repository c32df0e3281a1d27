#!/usr/bin/env python3
"""Jump map of a sweep: jump / no jump over two swept parameters, each grid run coloured by its
jump time (or by where in the stroke it jumps), with the boundary curves of boundary.parquet
(from `sweep boundary`) drawn on top.

Reads OUT/runs/*.parquet and, if present, OUT/boundary.parquet, where OUT is the sweep's output
directory (results/<name>). Dependencies: polars, pyarrow, matplotlib (bash scripts/venv.sh).
"""
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import polars as pl  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

GRID_INDEX_LIMIT = 1 << 40  # runs at or above this index are bisection runs, not grid points
SCALE = {"h_d": (1e3, "h_d (mm)"), "theta0_deg": (1.0, "attack angle θ0 (deg)"), "theta_c_deg": (1.0, "θ_c (deg)")}


def edges(v):
    """Cell edges around sorted centres v (midpoints, ends extended by half a spacing)."""
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def label(name):
    return SCALE.get(name, (1.0, name))


def draw_boundary(ax, a, xs, ys):
    """Boundary curves from OUT/boundary.parquet, if it exists and matches the axes."""
    bfile = a.out / "boundary.parquet"
    if not bfile.exists():
        return
    b = pl.read_parquet(bfile)
    if not len(b) or b["axis"][0] != a.x or a.y not in b.columns:
        return
    for (direction, k), part in b.sort(a.y).group_by(["direction", "transition"], maintain_order=True):
        style = "-" if direction == "onset" else "--"
        ax.plot(part["critical"] * xs, part[a.y] * ys, style, color="crimson", lw=1.6, marker="o", ms=2.5,
                label=f"boundary ({direction}{'' if k == 0 else ' ' + str(k + 1)})")


def scatter_map(a, runs, xs, xl, ys, yl):
    """The map as one point per run (when the runs are not on a grid)."""
    fig, ax = plt.subplots(figsize=(8, 5.5), dpi=110)
    for status, color in [("no_jump", "#9e9e9e"), ("jumped", "#1b9e77"), ("failed", "#e41a1c")]:
        part = runs.filter(pl.col("status") == status)
        if len(part):
            ax.scatter(part[a.x] * xs, part[a.y] * ys, s=12, c=color, label=f"{status} ({len(part)})")
    draw_boundary(ax, a, xs, ys)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.set_title(f"{a.out.name}: runs of the boundary search", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    out = a.output or (a.out / "map.png")
    fig.savefig(out)
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="sweep output directory, e.g. results/default")
    ap.add_argument("--x", default="theta0_deg", help="parameter on the x axis (default theta0_deg)")
    ap.add_argument("--y", default="h_d", help="parameter on the y axis (default h_d)")
    ap.add_argument("--color", default="t_jump", choices=["t_jump", "stroke_jump"], help="colour of jumped runs")
    ap.add_argument("-o", "--output", type=Path, help="PNG to write (default OUT/map.png)")
    a = ap.parse_args()

    runs = pl.read_parquet(str(a.out / "runs" / "*.parquet"))
    grid = runs.filter(pl.col("run_index") < GRID_INDEX_LIMIT)
    (xs, xl), (ys, yl) = label(a.x), label(a.y)
    if grid.is_empty():  # a boundary search without a grid: draw its runs as points
        return scatter_map(a, runs, xs, xl, ys, yl)
    xv = sorted(grid[a.x].unique().to_list())
    yv = sorted(grid[a.y].unique().to_list())
    xi = {v: i for i, v in enumerate(xv)}
    yi = {v: i for i, v in enumerate(yv)}
    nan = float("nan")
    z = np.full((len(yv), len(xv)), nan)  # colour of jumped cells
    state = np.zeros((len(yv), len(xv)))  # 0 no jump, 1 jump, 2 failed
    for r in grid.select([a.x, a.y, "status", a.color]).iter_rows(named=True):
        i, j = yi[r[a.y]], xi[r[a.x]]
        if r["status"] == "jumped":
            z[i, j], state[i, j] = r[a.color], 1
        elif r["status"] == "failed":
            state[i, j] = 2

    fig, ax = plt.subplots(figsize=(8, 5.5), dpi=110)
    ex, ey = edges(np.array(xv) * xs), edges(np.array(yv) * ys)
    ax.pcolormesh(ex, ey, np.where(state == 0, 0.0, nan), cmap=ListedColormap(["#dcdcdc"]), vmin=0, vmax=1)
    handles = [Patch(color="#dcdcdc", label=f"no jump ({int((state == 0).sum())})")]
    if (state == 1).any():
        mesh = ax.pcolormesh(ex, ey, z, cmap="viridis")
        cb = fig.colorbar(mesh, ax=ax)
        cb.set_label("time of the jump (s)" if a.color == "t_jump" else "stroke position at the jump, y/(2a)")
        handles.append(Patch(color=plt.get_cmap("viridis")(0.6), label=f"jump ({int((state == 1).sum())})"))
    if (state == 2).any():
        ax.pcolormesh(ex, ey, np.where(state == 2, 1.0, nan), cmap=ListedColormap(["#e41a1c"]), vmin=0, vmax=1)
        handles.append(Patch(color="#e41a1c", label=f"failed ({int((state == 2).sum())})"))

    draw_boundary(ax, a, xs, ys)
    bfile = a.out / "boundary.parquet"
    if bfile.exists():
        tol = pl.read_parquet(bfile)["width"].max()
        ax.set_title(f"{a.out.name}: jump map and boundary (bracket ≤ {tol:.3g} {a.x})", fontsize=10)
    else:
        ax.set_title(f"{a.out.name}: jump map", fontsize=10)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    lines, labels = ax.get_legend_handles_labels()
    seen = dict(zip(labels, lines))
    ax.legend(handles + list(seen.values()), [h.get_label() for h in handles] + list(seen.keys()),
              loc="upper left", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    out = a.output or (a.out / "map.png")
    fig.savefig(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
