#!/usr/bin/env python3
"""θ, φ and the normal force N against time for one run of `sweep simulate --trace FILE`, laid
out like the paper's Figures 7 and 8: angles above, normal force below, the whole run on the
left and, when the blade jumps, a close-up of the last 40 ms before the jump on the right. A run
continued after the jump (`--after-jump continue`) has its flights shaded, the gap between tip and
glass in a third row, and the close-up from just before the first lift-off on.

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


def flights(w, state):
    """The flight episodes (start, end) among the trace points of `w` (a polars frame in time order)."""
    out, start = [], None
    for t, s in zip(w["t"], w[state]):
        if s == "flight" and start is None:
            start = t
        elif s != "flight" and start is not None:
            out.append((start, t))
            start = None
    if start is not None:
        out.append((start, w["t"][-1]))
    return out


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
    state = "state" if "state" in df.columns else "friction"
    flying = (df[state] == "flight").any()
    cols = 2 if t_jump is not None else 1
    rows = 3 if flying else 2
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3 * rows), dpi=110, sharex="col", squeeze=False)
    windows = [(df["t"].min(), df["t"].max())]
    if t_jump is not None:
        windows.append((t_jump - 0.25 * a.zoom, t_jump + a.zoom) if flying else (t_jump - a.zoom, t_jump + 0.1 * a.zoom))
    for c, (lo, hi) in enumerate(windows):
        w = df.filter((pl.col("t") >= lo) & (pl.col("t") <= hi))
        ax1, ax2 = axes[0][c], axes[1][c]
        if flying:
            ax3 = axes[2][c]
            ax3.plot(w["t"], w["gap"] * 1e6, lw=0.8, color="tab:purple")
            ax3.set_ylabel("gap tip-glass (µm)")
            ax3.set_xlabel("time (s)")
            for lo_f, hi_f in flights(w, state):
                for ax in axes[:, c]:
                    ax.axvspan(lo_f, hi_f, color="tab:orange", alpha=0.25, lw=0)
        ax1.plot(w["t"], w["theta_deg"], lw=0.8, label="θ (first link)")
        ax1.plot(w["t"], w["phi_deg"], lw=0.8, label="φ (second link)")
        ax1.axhline(0, color="k", lw=0.4)
        ax1.set_ylabel("angle (deg)")
        ax2.plot(w["t"], w["n"], lw=0.8, color="tab:green")
        ax2.axhline(0, color="k", lw=0.4)
        ax2.set_ylabel("normal force N (N)")
        if not flying:
            ax2.set_xlabel("time (s)")
        if t_jump is not None:
            for ax in (ax1, ax2):
                ax.axvline(t_jump, color="crimson", lw=1, ls="--", label=f"{'first ' if flying else ''}jump, t = {t_jump:.4f} s")
        ax1.legend(fontsize=8, loc="upper left")
        ax2.legend(fontsize=8, loc="upper left") if t_jump is not None else None
    th0 = summary.get("theta0_deg", "?")
    title = f"θ0 = {th0}°: {summary.get('status', '?')}" + (f" at {t_jump:.4f} s" if t_jump else "")
    if flying:
        title += (f"; {summary.get('lift_offs')} lift-offs, {100 * summary.get('airborne_fraction', 0):.1f}% of the run "
                  "off the glass (shaded)")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    out = a.output or a.trace.with_suffix(".png")
    fig.savefig(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
