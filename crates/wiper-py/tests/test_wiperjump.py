"""The wiperjump package against the sweep CLI on the same inputs (pytest).

Run: .venv/bin/python -m pytest crates/wiper-py/tests (after `bash scripts/venv.sh`, which builds
and installs the package); SWEEP names the CLI binary (default target/debug/sweep).
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import polars as pl
import pyarrow.parquet as pq
import pytest

import wiperjump as wj

ROOT = Path(__file__).resolve().parents[3]
SWEEP = os.environ.get("SWEEP", str(ROOT / "target" / "debug" / "sweep"))


def cli(*args, check=True):
    r = subprocess.run([SWEEP, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"sweep {args}: {r.stderr}")
    return r


def test_params_are_the_clis():
    p = wj.params()
    names = [line.split()[0] for line in cli("params").stdout.splitlines()[1:]]
    assert [x["name"] for x in p] == names
    h = next(x for x in p if x["name"] == "h_d")
    assert (h["unit"], h["default"], h["min"], h["max"]) == ("m", 0.005, 1e-5, 0.5)
    assert pl.DataFrame(p).height == len(names)


@pytest.mark.parametrize("after_jump", ["stop", "continue"])
def test_simulate_is_sweep_simulate(after_jump):
    got = wj.simulate(theta0_deg=10, h_d=0.005, after_jump=after_jump)
    want = json.loads(cli("simulate", "--set", "theta0_deg=10", "--set", "h_d=0.005",
                          "--after-jump", after_jump).stdout)
    assert got == want
    assert got["status"] == "jumped"


def test_trace_is_a_pyarrow_table_of_the_clis_trace(tmp_path):
    t = wj.trace(theta0_deg=10, dt=1e-3)
    cli("simulate", "--set", "theta0_deg=10", "--trace", tmp_path / "t.parquet", "--dt", "1e-3")
    want = pq.read_table(tmp_path / "t.parquet")
    assert t.column_names == want.column_names and t.num_rows == want.num_rows
    assert t.column("n").to_pylist() == want.column("n").to_pylist()
    assert pl.from_arrow(t).height == t.num_rows and len(t.to_pandas()) == t.num_rows
    assert json.loads(t.schema.metadata[b"wiper_jump.summary"])["status"] == "jumped"


def test_run_load_and_status_match_the_cli(tmp_path):
    spec = {"name": "g", "axes": {"theta0_deg": {"values": [6, 9, 12]}, "h_d": {"values": [0.004, 0.006]}},
            "span": {"seconds": 0.3}}
    report = wj.run(spec, tmp_path / "py", jobs=2)
    assert "6 run now" in report
    (tmp_path / "g.json").write_text(json.dumps(spec))
    cli("run", tmp_path / "g.json", "--out", tmp_path / "cli", "--quiet")
    df, study = wj.load(tmp_path / "py")
    want = pl.read_parquet(str(tmp_path / "cli" / "runs" / "*.parquet")).sort("run_index")
    assert df.shape == want.shape == (6, want.width)
    assert df.equals(want)
    assert study["results_version"] == wj.RESULTS_VERSION
    st = wj.status(tmp_path / "py")
    assert st["exit_code"] == 0 and st["total"]["missing"] == 0 and st["total"]["stored"] == 6


def test_bad_input_raises_valueerror_with_the_clis_message(tmp_path):
    spec = {"name": "bad", "axes": {"h_d": {"linspace": {"start": 0.004, "stop": 0.006, "num": 0}}}}
    (tmp_path / "bad.json").write_text(json.dumps(spec))
    msg = cli("run", tmp_path / "bad.json", "--out", tmp_path / "o", check=False).stderr.strip()
    with pytest.raises(ValueError) as e:
        wj.run(spec, tmp_path / "o")
    assert msg == f"error: {e.value}"
    with pytest.raises(ValueError, match="theta0_deg"):
        wj.simulate(theta0_deg=95)
    with pytest.raises(ValueError, match="after_jump"):
        wj.simulate(after_jump="fly")
    with pytest.raises(wj.WiperJumpError):
        wj.status(tmp_path / "nowhere")
    assert not (tmp_path / "o").exists()


def test_summary_is_the_clis(tmp_path):
    spec = {"name": "s", "base": {"h_d": 0.005}, "span": {"seconds": 0.3},
            "sample": {"n": 8, "method": "sobol", "seed": 1, "params": {"theta0_deg": {"uniform": [8, 10]}}}}
    wj.run(spec, tmp_path / "o")
    got = wj.summary(tmp_path / "o")
    assert got == json.loads(cli("summary", tmp_path / "o", "--json").stdout)
    assert got[0]["n"] == 8


def test_ctrl_c_stops_a_sweep_that_resume_finishes(tmp_path):
    spec = {"name": "long", "axes": {"theta0_deg": {"linspace": {"start": 0, "stop": 5, "num": 40}}}}
    code = (f"import wiperjump as wj\nwj.run({spec!r}, {str(tmp_path / 'o')!r}, jobs=1)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    runs = tmp_path / "o" / "runs"
    deadline = time.time() + 60
    while time.time() < deadline and not any(runs.glob(".journal-*")):
        time.sleep(0.05)
    time.sleep(0.3)
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    assert time.time() - t0 < 5, "stopped within the run in flight"
    assert wj.status(tmp_path / "o")["exit_code"] == 1
    wj.run(spec, tmp_path / "o", resume=True)
    st = wj.status(tmp_path / "o")
    assert st["exit_code"] == 0, st


def test_notebook_mistakes_get_clear_errors(tmp_path, monkeypatch):
    import numpy as np

    monkeypatch.chdir(tmp_path)
    # A spec's name is never a path: nothing is written outside, the engine names the field.
    with pytest.raises(ValueError, match="name"):
        wj.run({"name": "../escaped", "axes": {}}, tmp_path / "o")
    assert not (tmp_path / "escaped.json").exists() and not (tmp_path.parent / "escaped.json").exists()
    with pytest.raises(ValueError, match="t_end or cycles"):
        wj.simulate(t_end=0.05, cycles=1)
    with pytest.raises(ValueError, match="jobs"):
        wj.run({"name": "j"}, tmp_path / "j", jobs=-1)
    with pytest.raises(ValueError, match="theta0_deg"):
        wj.simulate(theta0_deg=None)
    with pytest.raises(ValueError, match=r"axes\.h_d\.values\[1\]"):
        wj.run({"name": "n", "axes": {"h_d": {"values": [0.004, float("nan")]}}}, tmp_path / "n")
    # numpy values, as np.arange gives them, are numbers.
    spec = {"name": "np", "span": {"seconds": 0.05}, "axes": {"theta0_deg": {"values": list(np.arange(3))}}}
    assert "3 run now" in wj.run(spec, tmp_path / "np")
    df, _ = wj.load(tmp_path / "np")
    assert df["theta0_deg"].to_list() == [0.0, 1.0, 2.0]
    # One output by name, not its letters.
    with pytest.raises(wj.WiperJumpError, match="no sampled plan"):
        wj.summary(tmp_path / "np", "jumped")


def test_load_refuses_foreign_parts_and_types_an_empty_dataset(tmp_path):
    a = {"name": "a", "span": {"seconds": 0.05}, "axes": {"theta0_deg": {"values": [1, 2]}}}
    b = {"name": "b", "span": {"seconds": 0.06}, "axes": {"theta0_deg": {"values": [1]}}}
    wj.run(a, tmp_path / "a")
    wj.run(b, tmp_path / "b")
    empty = tmp_path / "e" / "runs"
    empty.mkdir(parents=True)
    (empty / "_study.json").write_text((tmp_path / "a" / "runs" / "_study.json").read_text())
    df, _ = wj.load(tmp_path / "e")
    assert df.height == 0 and "run_id" in df.columns and df.schema["t_jump"] == pl.Float64
    part = next((tmp_path / "b" / "runs").glob("part-*.parquet"))
    (tmp_path / "a" / "runs" / f"part-zz-{part.name}").write_bytes(part.read_bytes())
    with pytest.raises(wj.WiperJumpError, match="another study"):
        wj.load(tmp_path / "a")


def test_ctrl_c_returns_from_a_long_single_run_at_once():
    code = "import wiperjump as wj, sys\nprint('ready', flush=True)\nwj.simulate(cycles=400)\n"
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    assert "KeyboardInterrupt" in err, err
    assert time.time() - t0 < 2.0, f"took {time.time() - t0:.1f} s"
