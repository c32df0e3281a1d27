"""The wiperjump package against the sweep CLI on the same inputs (pytest).

Run: .venv/bin/python -m pytest crates/wiper-py/tests (after `bash scripts/venv.sh`, which builds
and installs the package); SWEEP names the CLI binary (default target/release/sweep).
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import wiperjump as wj

ROOT = Path(__file__).resolve().parents[3]
SWEEP = os.environ.get("SWEEP", str(ROOT / "target" / "release" / "sweep"))
SWEEP = str(Path(SWEEP).resolve()) if os.sep in SWEEP else SWEEP  # tests change directory


def cli(*args, check=True):
    r = subprocess.run([SWEEP, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"sweep {args}: {r.stderr}")
    return r


def test_params_are_the_clis():
    p = wj.params()
    # The table of parameters, then (after a blank line) the contact laws, which are no parameter.
    table, laws = cli("params").stdout.split("\n\n")
    names = [line.split()[0] for line in table.splitlines()[1:]]
    assert "kelvin_voigt" in laws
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
    # Any solver option, as the CLI's --solver: numpy numbers, None for the default.
    got = wj.simulate(theta0_deg=10, after_jump=after_jump,
                      solver={"h_max": np.float64(2e-5), "max_events": np.int64(100000), "method": "dp5"})
    want = json.loads(cli("simulate", "--set", "theta0_deg=10", "--after-jump", after_jump, "--solver", "h_max=2e-5",
                          "--solver", "max_events=100000", "--solver", "method=dp5").stdout)
    assert got == want and (got["h_max"], got["max_events"], got["method"]) == (2e-5, 100000, "dp5")
    assert wj.simulate(theta0_deg=10, solver={"h_max": None}) == wj.simulate(theta0_deg=10)


def test_trace_is_a_pyarrow_table_of_the_clis_trace(tmp_path):
    t = wj.trace(theta0_deg=10, dt=1e-3)
    cli("simulate", "--set", "theta0_deg=10", "--trace", tmp_path / "t.parquet", "--dt", "1e-3")
    want = pq.read_table(tmp_path / "t.parquet")
    assert t.column_names == want.column_names and t.num_rows == want.num_rows
    assert t.column("n").to_pylist() == want.column("n").to_pylist()
    assert pl.from_arrow(t).height == t.num_rows and len(t.to_pandas()) == t.num_rows
    assert json.loads(t.schema.metadata[b"wiper_jump.summary"])["status"] == "jumped"
    for c in t.column_names:
        assert t.column(c).to_pylist() == want.column(c).to_pylist(), c
    assert t.schema.field("n").metadata[b"unit"] == b"N"
    assert pa.types.is_dictionary(t.schema.field("state").type)


def test_the_contact_is_the_clis():
    lip = ["--contact", "kelvin_voigt", "--set", "contact_stiffness=1e6", "--method", "rodas4", "--t-end", "0.3"]
    want = json.loads(cli("simulate", *lip).stdout)
    got = wj.simulate(contact={"law": "kelvin_voigt", "stiffness": 1e6}, method="rodas4", t_end=0.3)
    assert got == want and got["contact"] == "kelvin_voigt" and got["max_penetration"] > 0
    assert wj.simulate(contact="compliant", contact_stiffness=1e6, method="rodas4", t_end=0.3) == want
    t = wj.trace(contact="kelvin_voigt", contact_stiffness=1e6, method="rodas4", t_end=0.3)
    assert max(t.column("penetration").to_pylist()) <= got["max_penetration"]
    assert t.schema.field("penetration").metadata[b"unit"] == b"m"
    assert set(wj.trace(t_end=0.3).column("penetration").to_pylist()) == {0.0}
    with pytest.raises(ValueError, match="contact must be one of rigid, stiff_limit, kelvin_voigt, hunt_crossley"):
        wj.simulate(contact="soft")
    with pytest.raises(ValueError, match="--set contact_stiffness acts only on a compliant lip"):
        wj.simulate(contact_stiffness=1e6)
    with pytest.raises(ValueError, match="contact.stiffness and contact_stiffness both set"):
        wj.simulate(contact={"law": "kelvin_voigt", "stiffness": 1e6}, contact_stiffness=1e7)


def test_trace_is_handed_over_without_a_copy():
    before = pa.total_allocated_bytes()
    t = wj.trace(theta0_deg=10, dt=1e-6)
    assert t.nbytes > 5_000_000, t.nbytes
    assert pa.total_allocated_bytes() - before < 100_000, "pyarrow allocated the trace again"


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
    with pytest.raises(ValueError, match=r"no solver option `hmax`"):
        wj.simulate(solver={"hmax": 1e-4})
    with pytest.raises(ValueError, match=r"`h_max` = -1 is outside its allowed range \(0, inf\) s"):
        wj.trace(solver={"h_max": -1})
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


def test_report_writes_the_clis_page(tmp_path):
    spec = {"name": "r", "axes": {"theta0_deg": {"values": [0, 10]}}, "span": {"seconds": 0.3}}
    wj.run(spec, tmp_path / "o")
    page = wj.report(tmp_path / "o")
    assert page == str(tmp_path / "o" / "report.html")
    html = open(page).read()
    assert 'id="fig-map"' in html and "2 of the 2 stored runs have timings" in html
    other = wj.report(tmp_path / "o", tmp_path / "p.html")
    assert other == str(tmp_path / "p.html") and os.path.exists(other)


def test_ctrl_c_stops_a_sweep_that_resume_finishes(tmp_path):
    spec = {"name": "long", "axes": {"theta0_deg": {"linspace": {"start": 0, "stop": 5, "num": 40}}}}
    code = (f"import wiperjump as wj\nwj.run({spec!r}, {str(tmp_path / 'o')!r}, jobs=1)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    state = tmp_path / "o" / "runs.state"
    deadline = time.time() + 60
    while time.time() < deadline and not any(state.glob("journal-*")):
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
    empty = tmp_path / "e" / "runs.state"
    empty.mkdir(parents=True)
    (empty / "study.json").write_text((tmp_path / "a" / "runs.state" / "study.json").read_text())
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


def test_directory_reads_see_exactly_the_stored_runs(tmp_path):
    """pandas, polars and DuckDB read runs/ as a directory, also while an interrupted writer's
    journals and locks wait in runs.state/: they see every stored run once and nothing else."""
    import duckdb
    import pandas as pd

    out = tmp_path / "o"
    small = {"name": "d", "span": {"seconds": 0.05}, "axes": {"theta0_deg": {"values": [1, 2, 3]}}}
    wj.run(small, out)
    big = dict(small, axes={"theta0_deg": {"linspace": {"start": 4, "stop": 8, "num": 400}}})
    spec = tmp_path / "big.json"
    spec.write_text(json.dumps(big))
    p = subprocess.Popen([SWEEP, "run", str(spec), "--out", str(out), "--jobs", "1", "--quiet"])
    state = out / "runs.state"
    deadline = time.time() + 60
    while time.time() < deadline and not any(j.stat().st_size > 0 for j in state.glob("journal-*")):
        time.sleep(0.02)
    p.kill()
    p.wait()
    assert any(state.glob("journal-*")) and any(state.glob("writer-*.lock")), sorted(os.listdir(state))
    runs = out / "runs"
    assert all(n.startswith("part-") and n.endswith(".parquet") for n in os.listdir(runs)), os.listdir(runs)
    stored = sorted(pl.concat([pl.read_parquet(f, columns=["run_id"]) for f in runs.iterdir()])["run_id"].to_list())
    assert len(stored) >= 3 and len(set(stored)) == len(stored)
    assert sorted(pl.read_parquet(runs)["run_id"].to_list()) == stored
    assert sorted(pd.read_parquet(runs)["run_id"].to_list()) == stored
    got = duckdb.execute(f"select run_id from read_parquet('{runs}/*') order by run_id").fetchall()
    assert [r[0] for r in got] == stored
    # --resume recovers the journals; the readers then see every run.
    cli("run", spec, "--out", out, "--resume", "--quiet")
    assert pl.read_parquet(runs).height == 403 == len(duckdb.execute(f"select * from read_parquet('{runs}/*')").fetchall())


def readme_blocks(lang):
    text = (ROOT / "README.md").read_text()
    return [b.split("\n", 1)[1] for b in text.split("```")[1::2] if b.startswith(lang + "\n")]


def test_readme_snippets_run_literally(tmp_path, monkeypatch):
    """The README's Python and SQL blocks, as printed, in a directory holding the main job's
    dataset layout (the smoke sweep and its boundary under results/default)."""
    import duckdb

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    (tmp_path / "sweeps").symlink_to(ROOT / "sweeps")
    cli("run", "sweeps/smoke.json", "--out", "results/default", "--quiet")
    cli("boundary", "sweeps/smoke.json", "--out", "results/default", "--quiet")
    python, sql = readme_blocks("python"), readme_blocks("sql")
    assert len(python) == 2 and len(sql) == 1, (len(python), len(sql))
    exec(compile(python[0], "README: Loading the results", "exec"), {})
    assert duckdb.execute(sql[0]).fetchall()
    scope = {}
    exec(compile(python[1], "README: From Python", "exec"), scope)
    assert scope["runs"].height == 3 and scope["study"]["plans"]
    assert (tmp_path / "results" / "p" / "runs").is_dir() and (tmp_path / "results" / "smoke" / "boundary.parquet").exists()
    assert (tmp_path / "results" / "n.png").stat().st_size > 10_000


def test_parts_are_self_describing_and_enum_columns_categorical(tmp_path):
    import pandas as pd
    import pyarrow as pa

    spec = {"name": "s", "span": {"cycles": 1}, "axes": {"theta0_deg": {"values": [2, 12]}}}
    wj.run(spec, tmp_path / "o")
    runs = tmp_path / "o" / "runs"
    t = pq.read_table(runs)
    for name, unit in (("h_d", b"m"), ("t_jump", b"s"), ("theta0_deg", b"deg")):
        fm = t.schema.field(name).metadata
        assert fm[b"unit"] == unit and fm[b"description"], (name, fm)
    meta = t.schema.metadata
    assert json.loads(meta[b"wiper_jump.spec"])["name"] == "s" and meta[b"wiper_jump.study"]
    cats = {c["name"] for c in wj.columns() if c["kind"] == "cat"}
    assert cats == {"origin", "contact", "method", "after_jump", "status", "error_kind"}
    for c in cats:
        assert pa.types.is_dictionary(t.schema.field(c).type), (c, t.schema.field(c).type)
    assert sorted(t.column("status").to_pylist()) == ["jumped", "no_jump"]
    df = pd.read_parquet(runs)
    assert isinstance(df["status"].dtype, pd.CategoricalDtype) and set(df["status"]) == {"jumped", "no_jump"}
    p = pl.read_parquet(runs)
    assert p.schema["status"] == pl.Categorical and p.filter(pl.col("status") == "jumped").height == 1
    assert wj.load(tmp_path / "o")[0].schema["status"] == pl.Categorical


def test_a_cell_run_again_returns_the_same_runs_and_messages_name_python_keywords(tmp_path):
    spec = {"name": "again", "span": {"seconds": 0.05}, "axes": {"theta0_deg": {"values": [1, 2, 3]}}}
    wj.run(spec, tmp_path / "g", jobs=2)
    first, _ = wj.load(tmp_path / "g")
    again = wj.run(spec, tmp_path / "g", jobs=2)
    assert "3 already stored, 0 run now" in again, again
    second, _ = wj.load(tmp_path / "g")
    assert first.equals(second)
    with pytest.raises(wj.WiperJumpError, match="resume=True") as e:
        wj.run(spec, tmp_path / "g", resume=False)
    assert "--resume" not in str(e.value)


def test_the_stubs_name_every_parameter_with_its_unit():
    from wiperjump import _stubs

    shipped = (Path(wj.__file__).parent / "__init__.pyi").read_text()
    source = ROOT / "crates/wiper-py/python/wiperjump/__init__.pyi"
    assert source.read_text() == _stubs.render(wj.params()), (
        "the stubs are stale: python -m wiperjump._stubs > crates/wiper-py/python/wiperjump/__init__.pyi")
    assert shipped == source.read_text()
    for p in wj.params():
        assert f"             {p['name']}: float = ...," in shipped or f"{p['name']}: float = ...)" in shipped
        assert f"    {p['name']}: {p['unit'] or '-'}; " in shipped


def test_columns_and_units_reach_pandas_and_polars(tmp_path):
    cols = wj.columns()
    by = {c["name"]: c for c in cols}
    assert (by["t_jump"]["unit"], by["t_jump"]["kind"]) == ("s", "f64")
    assert by["status"]["kind"] == "cat" and by["run_id"]["unit"] == ""
    assert wj.units()["h_d"] == "m" and wj.units()["theta0_deg"] == "deg"
    # Every column of a stored part, with the unit its Arrow field metadata carries.
    out = tmp_path / "u"
    wj.run({"name": "u", "axes": {"theta0_deg": {"values": [8, 10]}}}, out, jobs=1)
    part = next((out / "runs").glob("part-*.parquet"))
    schema = pq.read_schema(part)
    assert [c["name"] for c in cols] == schema.names
    for f in schema:
        meta = {k.decode(): v.decode() for k, v in (f.metadata or {}).items()}
        assert meta.get("unit", "") == by[f.name]["unit"], (f.name, meta)
    df, _ = wj.load(out, frame="pandas")
    assert df.attrs["units"]["t_jump"] == "s" and df.attrs["units"]["h_d"] == "m"
    assert set(df.attrs["descriptions"]) == set(df.columns)
    pdf, _ = wj.load(out)
    assert isinstance(pdf, pl.DataFrame) and pdf.height == len(df) == 2
    with pytest.raises(ValueError, match="frame"):
        wj.load(out, frame="arrow")
