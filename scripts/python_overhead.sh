#!/usr/bin/env bash
# The cost of a sweep from Python against the CLI: one 10,000-run grid (100 × 100 over θ0 and
# h_d, 0.02 s spans) run by `wiperjump.run` and by `sweep run` of the same build profile (dev:
# our crates optimised), alternately, fastest of ROUNDS (default 3). Prints the times and their
# ratio, and checks that both datasets hold the same runs. Needs `bash scripts/venv.sh --package`.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${ROUNDS:-3}
cargo build -q -p sweep
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/grid.json" <<'JSON'
{"name": "overhead", "span": {"seconds": 0.02},
 "axes": {"theta0_deg": {"linspace": {"start": 0, "stop": 12, "num": 100}},
          "h_d": {"linspace": {"start": 0.003, "stop": 0.007, "num": 100}}}}
JSON
.venv/bin/python - "$tmp" "$rounds" <<'PY'
import subprocess, sys, time, shutil
from pathlib import Path
import polars as pl
import wiperjump as wj
tmp, rounds = Path(sys.argv[1]), int(sys.argv[2])
best = {"cli": float("inf"), "python": float("inf")}
for r in range(rounds):
    for how in ("cli", "python"):
        out = tmp / f"{how}{r}"
        t0 = time.perf_counter()
        if how == "cli":
            subprocess.run(["target/debug/sweep", "run", str(tmp / "grid.json"), "--out", str(out), "--quiet"], check=True)
        else:
            wj.run(str(tmp / "grid.json"), out)
        best[how] = min(best[how], time.perf_counter() - t0)
a = pl.read_parquet(tmp / "cli0" / "runs").sort("run_id").drop("run_index")
b = pl.read_parquet(tmp / "python0" / "runs").sort("run_id").drop("run_index")
assert a.height == 10_000 and a.equals(b), "the two datasets differ"
print(f"10,000 runs, fastest of {rounds}: sweep run {best['cli']:.2f} s, wiperjump.run {best['python']:.2f} s, "
      f"ratio {best['python'] / best['cli']:.3f}; the datasets hold the same runs")
PY
