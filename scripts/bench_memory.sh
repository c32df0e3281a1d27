#!/usr/bin/env bash
# Peak memory (max RSS) of `sweep run` for 200 and for 2,000 short runs (0.3 s spans), side by
# side, to show that memory stays flat however many runs a sweep has. Needs /usr/bin/time
# (Debian package `time`). Usage: bash scripts/bench_memory.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p sweep
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for n in 200 2000; do
  printf '{"name":"mem%s","axes":{"theta0_deg":{"linspace":{"start":0,"stop":20,"num":%s}}},"span":{"seconds":0.3}}\n' "$n" "$n" > "$tmp/s$n.json"
  /usr/bin/time -f "%M %e" -o "$tmp/t$n" target/release/sweep run "$tmp/s$n.json" --out "$tmp/o$n" --quiet 2> /dev/null
  read -r kb secs < "$tmp/t$n"
  echo "$n runs: max RSS ${kb} KiB, ${secs} s"
  eval "kb$n=$kb"
done
awk -v a="$kb200" -v b="$kb2000" 'BEGIN { printf "memory ratio 2000/200 runs: %.2f\n", b / a }'
