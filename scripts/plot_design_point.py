#!/usr/bin/env python3
"""The most likely way to jump: for each grid point of a subset simulation (`"method": "subset"`),
the design point's coordinates in standard normal space (how many standard deviations each
tolerance moves from its nominal, signed) as bars, labelled with the parameter's value there and
its importance α², with β and the estimates of P(jump) (subset simulation and importance
sampling, with their 95 % intervals) in the title. One panel per grid point (at most 6; choose
with --grid-point G).

Reads `sweep summary OUT --json` (run with --sweep, default target/release/sweep), where OUT is
the sweep's output directory. Usage: plot_design_point.py OUT [-o FILE.png] [--grid-point G].
Dependencies: matplotlib (bash scripts/venv.sh).
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_map import label  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MAX_POINTS = 6


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("-o", "--output", default=None)
    ap.add_argument("--grid-point", type=int, default=None)
    ap.add_argument("--sweep", default=str(ROOT / "target/release/sweep"))
    a = ap.parse_args()
    o = subprocess.run([a.sweep, "summary", a.out, "--json"], capture_output=True, text=True)
    if o.returncode not in (0, 1):
        sys.exit(o.stderr.strip())
    points = [p for p in json.loads(o.stdout) if p.get("design_point")]
    if a.grid_point is not None:
        points = [p for p in points if p["grid_point"] == a.grid_point]
    if not points:
        sys.exit(f"{a.out}: no grid point with a design point (a finished subset simulation with a jump)")
    points = points[:MAX_POINTS]
    fig, axes = plt.subplots(len(points), 1, figsize=(7, 2.6 * len(points)), squeeze=False)
    for ax, p in zip(axes[:, 0], points):
        dp = p["design_point"]
        names = list(dp["z"])
        z = [dp["z"][n] for n in names]
        bars = ax.barh(range(len(names)), z, color=["#d62728" if v > 0 else "#1f77b4" for v in z])
        for b, n in zip(bars, names):
            scale, _ = label(n)
            ax.annotate(f"{dp['params'][n] * scale:.6g}, α² {dp['importance'][n]:.2f}",
                        (b.get_width(), b.get_y() + b.get_height() / 2), xytext=(4 if b.get_width() >= 0 else -4, 0),
                        textcoords="offset points", ha="left" if b.get_width() >= 0 else "right", va="center", fontsize=8)
        ax.set_yticks(range(len(names)), [label(n)[1] for n in names], fontsize=8)
        ax.axvline(0, color="#555555", lw=0.8)
        lim = max(1.0, max(abs(v) for v in z)) * 1.9
        ax.set_xlim(-lim, lim)
        ax.set_xlabel("shift from the nominal at the design point (standard deviations, z)", fontsize=8)
        at = ", ".join(f"{k}={v:g}" for k, v in p["point"].items()) or "base"
        is_ = p.get("importance_sampling")
        is_text = f"; IS {is_['p_jump']:.2e} [{is_['ci_low']:.1e}, {is_['ci_high']:.1e}]" if is_ else ""
        ax.set_title(f"{p['plan']} ({at}): the most likely way to jump, β = {dp['beta']:.3f}\n"
                     f"P(jump) {p['p_jump']:.2e} [{p['ci_low']:.1e}, {p['ci_high']:.1e}]{is_text}", fontsize=9)
    fig.tight_layout()
    out = a.output or str(Path(a.out) / "design_point.png")
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main()
