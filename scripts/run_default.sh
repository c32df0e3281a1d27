#!/usr/bin/env bash
# The main job: builds the tool, runs the default sweep (a theta0 x h_d grid), finds the jump
# boundary along theta0 for every h_d, and draws the map. Outputs in results/default/:
# runs/part-*.parquet, boundary.parquet and map.png. Re-running resumes where it stopped.
# Each step says what it does and about how long it takes (measured on a 2-core machine: see
# README.md); nothing runs for a minute without a line.
# Usage: bash scripts/run_default.sh [extra arguments for sweep run/boundary, e.g. --jobs 2]
set -euo pipefail
cd "$(dirname "$0")/.."
step() { echo "== [$(date +%H:%M:%S)] $*"; }
if [ -x target/release/sweep ]; then
  step "building the release binary (up to date: seconds)"
else
  step "building the release binary (the first time about 3-6 min on 2 cores)"
fi
cargo build --release -p sweep
sweep=target/release/sweep
step "the default sweep: 533 runs (about 15-25 s on 2 cores; a progress bar follows)"
"$sweep" run sweeps/default.json --resume "$@"
step "the jump boundary along theta0 for every h_d (about 66 more runs)"
"$sweep" boundary sweeps/default.json --resume "$@"
"$sweep" status results/default
if [ -x .venv/bin/python ]; then
  step "checking the Python environment (.venv)"
else
  step "creating the Python environment in .venv (about 1-2 min the first time, from PyPI; about 1 GB)"
fi
bash scripts/venv.sh
step "checking the results and drawing the map"
.venv/bin/python scripts/check_results.py results/default
.venv/bin/python scripts/plot_map.py results/default -o results/default/map.png
step "done: results/default/map.png"
