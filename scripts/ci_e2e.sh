#!/usr/bin/env bash
# End-to-end check for CI: the smoke sweep and its boundary search through the real binary (the
# release build the tests made), the results read by pandas and polars, the plots drawn headless.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
# SWEEP names a binary already built (CI passes the one its test step built); else build it.
if [ -n "${SWEEP:-}" ]; then
  sweep=$SWEEP
else
  cargo build --release -p sweep
  sweep=target/release/sweep
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$sweep" params > /dev/null
"$sweep" plan sweeps/smoke.json
"$sweep" run sweeps/smoke.json --out "$out/smoke" --jobs 2
"$PY" scripts/check_results.py "$out/smoke" --expect 6
# 1,000 single-bit flips of a part: none passes verification with changed data or metadata.
"$PY" scripts/check_flips.py "$out/smoke" --random 1000
"$sweep" boundary sweeps/smoke.json --out "$out/smoke"
"$PY" scripts/check_results.py "$out/smoke"
"$sweep" status "$out/smoke"
"$sweep" compact "$out/smoke"
"$sweep" status "$out/smoke" > /dev/null
"$PY" scripts/check_results.py "$out/smoke"
# The study report (after the compaction, which carries the parts' timings over), opened in
# headless Chromium: no console error, every figure drawn, no external request.
"$sweep" report "$out/smoke"
if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then
  python3 scripts/check_report.py "$out/smoke/report.html"
else
  echo "Chromium not installed (apt-get install chromium chromium-driver): the report's browser check is skipped"
fi
"$PY" -c "
import polars as pl, sys
b = pl.read_parquet('$out/smoke/boundary.parquet')
assert len(b) == 2 and (b['status'] == 'resolved').all() and (b['width'] <= 0.05).all(), b
print('boundary ok:', b.select(['h_d', 'critical', 'direction']).to_dicts())"
"$PY" scripts/plot_map.py "$out/smoke" -o "$out/map.png"
# The README's DuckDB query on the runs.
"$PY" -c "
import duckdb
r = duckdb.sql(\"SELECT h_d, min(theta0_deg) AS first_jump, avg(t_jump) FROM read_parquet('$out/smoke/runs/*') WHERE jumped GROUP BY h_d ORDER BY h_d\").fetchall()
assert r, r
print('duckdb ok:', r)"
# A boundary search without a grid (coarse scan from min/max): its runs are drawn as points.
printf '{"name":"bo","axes":{"h_d":{"values":[0.004,0.005]}},"boundary":{"axis":"theta0_deg","min":4,"max":12,"coarse":5,"tol":0.1}}\n' > "$out/bo.json"
"$sweep" boundary "$out/bo.json" --out "$out/bo" --quiet
"$PY" scripts/plot_map.py "$out/bo" -o "$out/bo.png"
"$sweep" simulate --set theta0_deg=10 --trace "$out/trace.parquet" --dt 1e-4 > "$out/summary.json"
"$PY" scripts/plot_trace.py "$out/trace.parquet" -o "$out/trace.png"
# After the lift-off: a continued run's trace (flights shaded) and a small continued grid's
# chatter map, read back from polars with its flight columns.
"$sweep" simulate --set theta0_deg=10 --after-jump continue --trace "$out/flight.parquet" --dt 1e-4 > "$out/flight.json"
"$PY" scripts/plot_trace.py "$out/flight.parquet" -o "$out/flight.png"
printf '{"name":"chat","axes":{"h_d":{"values":[0.004,0.005]},"theta0_deg":{"values":[6,9,12]}},"span":{"cycles":1,"after_jump":"continue"}}\n' > "$out/chat.json"
"$sweep" run "$out/chat.json" --out "$out/chat" --jobs 2 --quiet
"$PY" -c "
import polars as pl
d = pl.read_parquet('$out/chat/runs')
assert len(d) == 6 and (d['after_jump'] == 'continue').all(), d
j = d.filter(pl.col('status') == 'jumped')
assert len(j) >= 3 and (j['lift_offs'] >= 1).all() and (j['airborne_time'] > 0).all(), j.select(['theta0_deg', 'h_d', 'lift_offs'])
print('chatter ok:', j.select(['theta0_deg', 'h_d', 'lift_offs', 'chatter_rate']).to_dicts())"
"$PY" scripts/plot_map.py "$out/chat" --color lift_offs -o "$out/chat.png"
# Sampled designs: a probability map (Sobol samples at a grid) and a Saltelli design whose
# indices are checked against SALib on the same runs.
printf '{"name":"tol","axes":{"h_d":{"values":[0.004,0.005]},"theta0_deg":{"values":[7,9,11]}},"sample":{"n":16,"method":"sobol","seed":1,"params":{"h_d":{"normal":{"sd":0.0002}},"theta0_deg":{"uniform":{"offset":[-0.5,0.5]}},"B":{"uniform":[3,7]}}}}\n' > "$out/tol.json"
"$sweep" run "$out/tol.json" --out "$out/tol" --jobs 2 --quiet
"$sweep" summary "$out/tol"
"$PY" scripts/plot_map.py "$out/tol" --color p_jump --onset "$out/smoke" -o "$out/tol.png"
"$PY" scripts/plot_convergence.py "$out/tol" --check --sweep "$sweep" -o "$out/conv.png"
printf '{"name":"sal","axes":{"h_d":{"values":[0.004,0.005]}},"base":{"theta0_deg":8},"sample":{"n":32,"method":"saltelli","seed":2,"params":{"theta0_deg":{"uniform":{"offset":[-1,1]}},"k2":{"normal":{"sd":0.00014}},"B":{"uniform":[3,7]}}}}\n' > "$out/sal.json"
"$sweep" run "$out/sal.json" --out "$out/sal" --jobs 2 --quiet
"$PY" scripts/check_salib.py "$out/sal" --sweep "$sweep"
"$PY" scripts/plot_sensitivity.py "$out/sal" --out "$out/sens.png"
for png in "$out/map.png" "$out/bo.png" "$out/trace.png" "$out/flight.png" "$out/chat.png" "$out/tol.png" "$out/conv.png" "$out/sens.png"; do
  size=$(stat -c %s "$png")
  "$PY" -c "
import matplotlib.image as m, sys
img = m.imread('$png'); h, w = img.shape[:2]
distinct = len({tuple(p) for p in img.reshape(-1, img.shape[2])[::97].tolist()})
assert w >= 600 and h >= 400 and distinct > 20, ('$png', w, h, distinct)
print('$png', w, 'x', h, 'px,', $size, 'bytes,', distinct, 'distinct sampled colours')"
done
echo "e2e ok"
