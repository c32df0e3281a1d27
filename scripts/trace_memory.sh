#!/usr/bin/env bash
# Peak memory and file size of `sweep simulate --trace` against the trace interval: the trace
# streams to disk in row groups, so memory stays flat as the trace grows. Writes into a
# temporary directory and removes it. Usage: bash scripts/trace_memory.sh [DT ...]
# (default 1e-4 1e-5 1e-6 1e-7; 1e-7 writes about 2.9 GB for a round trip and takes ~30 s).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p sweep
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-8s %12s %14s %12s %10s\n' dt points "file (MB)" "peak (MB)" "time (s)"
for dt in "${@:-1e-4 1e-5 1e-6 1e-7}"; do
  for d in $dt; do
    /usr/bin/time -f "%M %e" -o "$tmp/time" target/release/sweep simulate --set theta0_deg=5 \
      --trace "$tmp/t.parquet" --dt "$d" > /dev/null
    read -r kb secs < "$tmp/time"
    bytes=$(stat -c %s "$tmp/t.parquet")
    points=$(python3 -c "print(round(2.5 / $d))")
    printf '%-8s %12s %14.1f %12.1f %10s\n' "$d" "$points" "$(python3 -c "print($bytes / 1e6)")" \
      "$(python3 -c "print($kb / 1024)")" "$secs"
    rm -f "$tmp/t.parquet"
  done
done
