#!/usr/bin/env python3
"""θ, φ and the normal force N against time for one run of `sweep simulate --trace FILE`, laid
out like the paper's Figures 7 and 8: angles above, normal force below, the whole run on the
left and, when the blade jumps, a close-up of the last 40 ms before the jump on the right.

Dependencies: polars, pyarrow, matplotlib (bash scripts/venv.sh).
"""
import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import polars as pl  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trace", type=Path, help="trace file written by sweep simulate --trace")
    ap.add_argument("--zoom", type=float, default=0.04, help="width of the close-up before the jump (s)")
    ap.add_argument("-o", "--output", type=Path, help="PNG to write (default: next to the trace)")
    a = ap.parse_args()

    df = pl.read_parquet(a.trace)
    meta = pq.ParquetFile(a.trace).metadata.metadata or {}
    summary = json.loads(meta.get(b"wiper_jump.summary", b"{}"))
    t_jump = summary.get("t_jump")
    cols = 2 if t_jump is not None else 1
    fig, axes = plt.subplots(2, cols, figsize=(6 * cols, 6), dpi=110, sharex="col", squeeze=False)
    windows = [(df["t"].min(), df["t"].max())]
    if t_jump is not None:
        windows.append((t_jump - a.zoom, t_jump + 0.1 * a.zoom))
    for c, (lo, hi) in enumerate(windows):
        w = df.filter((pl.col("t") >= lo) & (pl.col("t") <= hi))
        ax1, ax2 = axes[0][c], axes[1][c]
        ax1.plot(w["t"], w["theta_deg"], lw=0.8, label="θ (first link)")
        ax1.plot(w["t"], w["phi_deg"], lw=0.8, label="φ (second link)")
        ax1.axhline(0, color="k", lw=0.4)
        ax1.set_ylabel("angle (deg)")
        ax2.plot(w["t"], w["n"], lw=0.8, color="tab:green")
        ax2.axhline(0, color="k", lw=0.4)
        ax2.set_ylabel("normal force N (N)")
        ax2.set_xlabel("time (s)")
        if t_jump is not None:
            for ax in (ax1, ax2):
                ax.axvline(t_jump, color="crimson", lw=1, ls="--", label=f"jump, t = {t_jump:.4f} s")
        ax1.legend(fontsize=8, loc="upper left")
        ax2.legend(fontsize=8, loc="upper left") if t_jump is not None else None
    th0 = summary.get("theta0_deg", "?")
    fig.suptitle(f"θ0 = {th0}°: {summary.get('status', '?')}" + (f" at {t_jump:.4f} s" if t_jump else ""), fontsize=11)
    fig.tight_layout()
    out = a.output or a.trace.with_suffix(".png")
    fig.savefig(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
