#!/usr/bin/env python3
"""The error of the progress line's ETA on a sweep: runs SPEC (default sweeps/default.json) into a
temporary directory with a progress line every 0.25 s, and compares each ETA from 10% done on with
the time the sweep then really took. Usage: scripts/eta_error.py [SPEC] [--sweep BIN]."""
import argparse, os, re, shutil, subprocess, sys, tempfile, time
ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("spec", nargs="?", default="sweeps/default.json")
ap.add_argument("--sweep", default="target/release/sweep")
a = ap.parse_args()
out = tempfile.mkdtemp()
env = dict(os.environ, WIPER_JUMP_PROGRESS_EVERY="0.25")
t0 = time.time()
p = subprocess.Popen([a.sweep, "run", a.spec, "--out", out, "--jobs", "2"],
                     stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, env=env)
lines = []
for l in p.stderr:
    lines.append((time.time() - t0, l.strip()))
p.wait()
end = time.time() - t0
shutil.rmtree(out, ignore_errors=True)
def secs(s):
    g = re.match(r"(\d+) h (\d+) min", s)
    if g: return int(g[1]) * 3600 + int(g[2]) * 60
    g = re.match(r"(\d+) min (\d+) s", s)
    if g: return int(g[1]) * 60 + int(g[2])
    g = re.match(r"([\d.]+) s", s)
    return float(g[1]) if g else None
worst = 0
for t, l in lines:
    m = re.search(r"(\d+)/(\d+) \((\d+)%\).*ETA ([^,]+),", l)
    if not m: continue
    done, total = int(m[1]), int(m[2])
    if done < total / 10: continue
    eta, actual = secs(m[4]), end - t
    if actual < 1: continue
    err = (eta - actual) / actual
    worst = max(worst, abs(err))
    print(f"{done:4d}/{total} at {t:5.1f} s: ETA {eta:5.1f} s, actual {actual:5.1f} s, error {err:+.0%}")
print(f"total {end:.1f} s; worst |error| from 10% done (while >= 1 s left): {worst:.0%}")
