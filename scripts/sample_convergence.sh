#!/usr/bin/env bash
# The convergence of a sampled p_jump: θ0 ~ U[8°, 10°] at Table 1 and h_d = 5 mm, where the
# exact p_jump is (10 − onset)/2 with the onset bisected from single runs (8.898003°, the test
# tests/it/sampled.rs). For n = 64 … 4096 samples by `random` and by `sobol`, prints p_jump, its
# error, and the half-width of its Wilson interval: the interval shrinks as 1/√n for both; the
# Sobol error falls faster. The smaller designs are prefixes of the larger (the points depend
# on the index only), so their runs are reused: 8192 runs in all, about 3 minutes on 2 cores.
# Usage: bash scripts/sample_convergence.sh [OUT]   (default results/convergence)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-results/convergence}
SWEEP=target/release/sweep
[ -x "$SWEEP" ] || cargo build --release -q
ONSET=8.898003
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for method in sobol random; do
  for n in 4096 2048 1024 512 256 128 64; do
    cat > "$tmp/$method-$n.json" <<JSON
{"name": "$method-$n", "base": {"h_d": 0.005},
 "sample": {"n": $n, "method": "$method", "seed": 1, "params": {"theta0_deg": {"uniform": [8, 10]}}}}
JSON
    "$SWEEP" run "$tmp/$method-$n.json" --out "$OUT" --resume --quiet
  done
done
"$SWEEP" summary "$OUT" --json | python3 -c "
import json, sys
exact = (10 - $ONSET) / 2
rows = {p['plan']: p for p in json.load(sys.stdin)}
print(f'exact p_jump = {exact:.5f} (onset $ONSET deg)')
print(f'{\"n\":>5} | {\"random p\":>9} {\"error\":>8} {\"half-width\":>10} {\"hw*sqrt(n)\":>10} | {\"sobol p\":>9} {\"error\":>8} {\"half-width\":>10}')
for n in [64, 128, 256, 512, 1024, 2048, 4096]:
    r, s = rows[f'random-{n}'], rows[f'sobol-{n}']
    hw = lambda p: (p['ci_high'] - p['ci_low']) / 2
    print(f'{n:>5} | {r[\"p_jump\"]:>9.5f} {abs(r[\"p_jump\"] - exact):>8.5f} {hw(r):>10.5f} {hw(r) * n ** 0.5:>10.3f} | {s[\"p_jump\"]:>9.5f} {abs(s[\"p_jump\"] - exact):>8.5f} {hw(s):>10.5f}')
"
