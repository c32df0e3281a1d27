"""wiperjump: where a windshield-wiper blade jumps off the glass, from Python.

The engine of the `sweep` command line (a two-link blade on an inclined glass, after Okura et
al.), with the same inputs, outputs and error messages:

    import wiperjump as wj
    wj.params()                                  # every parameter: unit, default, range
    s = wj.simulate(theta0_deg=10, h_d=0.005)    # one run's summary (= sweep simulate)
    t = wj.trace(theta0_deg=10, dt=1e-4)         # its trace as a pyarrow.Table
    wj.run({"name": "g", "axes": {...}}, "results/g", jobs=2)
    runs, study = wj.load("results/g")           # a polars DataFrame, each run once

Bad input raises ValueError with the CLI's message, a dataset or file problem WiperJumpError
(an OSError), Ctrl-C KeyboardInterrupt: a sweep first stores its runs in flight (a second Ctrl-C
stops waiting; a later `resume=True` finishes it), a single run returns at once and finishes in
the background. The engine runs with the GIL released.
"""
from __future__ import annotations

import json
import numbers
import os
import tempfile
import time
from pathlib import Path
from typing import Any, Optional, Union

from . import _wiperjump as _core
from ._wiperjump import RESULTS_VERSION, WiperJumpError, __version__

__all__ = ["params", "columns", "units", "simulate", "trace", "run", "boundary", "status", "summary", "report", "load",
           "WiperJumpError", "RESULTS_VERSION", "__version__"]

Spec = Union[dict, str, os.PathLike]


def params() -> list[dict[str, Any]]:
    """Every model parameter: name, unit, default (Table 1), range (min, max, whether each end
    is included, and as text), meaning. `polars.DataFrame(wiperjump.params())` is a table."""
    return json.loads(_core.params_json())


def columns() -> list[dict[str, str]]:
    """Every column of a runs dataset (what `load` returns): name, unit ("" where it has none),
    description and kind (f64, i64, bool, str or cat: a categorical). `polars.DataFrame(
    wiperjump.columns())` is a table; docs/output.md lists the same."""
    return [{"name": n, "unit": u, "description": d, "kind": k} for n, k, u, d in _core.runs_columns()]


def units() -> dict[str, str]:
    """Each runs column's unit by name ("" where it has none): `units()["t_jump"]` is "s"."""
    return {n: u for n, _, u, _ in _core.runs_columns()}


def _number(name: str, v) -> float:
    if isinstance(v, bool) or not hasattr(v, "__float__"):
        raise ValueError(f"parameter `{name}` must be a number, got {v!r}")
    return float(v)


def _sets(values: dict[str, Any]) -> list[str]:
    return [f"{k}={_number(k, v)!r}" for k, v in values.items()]


def _span(t_end, cycles):
    if t_end is not None and cycles is not None:
        raise ValueError("give t_end or cycles, not both")
    return (None if t_end is None else _number("t_end", t_end), None if cycles is None else _number("cycles", cycles))


def _jobs(jobs):
    if jobs is None:
        return None
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= 1024:
        raise ValueError(f"jobs must be a whole number between 1 and 1024, got {jobs!r}")
    return jobs


def _profile(profile) -> Optional[str]:
    if profile is None:
        return None
    return json.dumps({"points": [list(map(float, p)) for p in profile]})


def _solver(solver) -> list[str]:
    """A `solver` dict ({"h_max": 1e-4, "max_steps": 100000}, None for an unset option) as
    `--solver NAME=VALUE` texts."""
    if solver is None:
        return []
    if not isinstance(solver, dict):
        raise ValueError(f"solver must be a dict of solver options, got {solver!r}")
    def text(k, v):
        if v is None:
            return "none"
        if isinstance(v, str):
            return v
        if isinstance(v, numbers.Integral) and not isinstance(v, bool):
            return str(int(v))
        return repr(_number(f"solver.{k}", v))
    return [f"{k}={text(k, v)}" for k, v in solver.items()]


_LIP = ("stiffness", "damping_ratio", "exponent", "dissipation")


def _contact(contact, values: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """A `contact` as a spec's (a law's name, or {"law": ..., "stiffness": ..., ...}) as the
    law's name and `values` with the lip's parameters it sets (contact_stiffness, ...)."""
    if contact is None:
        return "rigid", values
    if isinstance(contact, str):
        return contact, values
    if not isinstance(contact, dict):
        raise ValueError(f"contact must be a law's name or a dict with `law`, got {contact!r}")
    extra = sorted(set(contact) - {"law", *_LIP})
    if extra:
        raise ValueError(f"contact.{extra[0]} is not a known key (allowed: law, {', '.join(_LIP)})")
    if "law" not in contact:
        raise ValueError("contact.law is required")
    values = dict(values)
    for k in _LIP:
        if k in contact:
            if f"contact_{k}" in values:
                raise ValueError(f"contact.{k} and contact_{k} both set contact_{k}: give it once")
            values[f"contact_{k}"] = contact[k]
    return contact["law"], values


def simulate(*, t_end: Optional[float] = None, cycles: Optional[float] = None, after_jump: str = "stop",
             method: Optional[str] = None, rtol: Optional[float] = None, atol: Optional[float] = None,
             profile=None, solver: Optional[dict[str, Any]] = None, contact=None, **values: float) -> dict[str, Any]:
    """One run from the static equilibrium; its summary as `sweep simulate` prints it.

    `values` are parameters by name (theta0_deg=10, h_d=0.005, ...; the rest Table 1); the span
    is `t_end` seconds or `cycles` round trips (default one); `after_jump` is "stop" (the
    paper's mode) or "continue"; `profile` an attack-angle table [[s, dtheta0_deg], ...];
    `solver` any solver options by name ({"h_max": 1e-4}: docs/spec.md), over method, rtol, atol;
    `contact` a law's name ("rigid", the default, "stiff_limit", "kelvin_voigt" or "compliant",
    "hunt_crossley") or, as a spec's, {"law": ..., "stiffness": ..., ...}."""
    t_end, cycles = _span(t_end, cycles)
    law, values = _contact(contact, values)
    text, _ = _core.simulate(_sets(values), _profile(profile), t_end, cycles, after_jump, method, rtol, atol,
                             None, 1e-3, _solver(solver), False, law)
    return json.loads(text)


def trace(*, dt: float = 1e-3, t_end: Optional[float] = None, cycles: Optional[float] = None,
          after_jump: str = "stop", method: Optional[str] = None, rtol: Optional[float] = None,
          atol: Optional[float] = None, profile=None, solver: Optional[dict[str, Any]] = None, contact=None,
          **values: float):
    """One run's trace (a point every `dt` seconds and at every event) as a `pyarrow.Table`,
    with the run's summary in `table.schema.metadata[b"wiper_jump.summary"]` and each column's
    unit in its field metadata. The record batches are handed over through the Arrow C stream
    interface, without a copy; arguments as `simulate`."""
    import pyarrow as pa

    t_end, cycles = _span(t_end, cycles)
    law, values = _contact(contact, values)
    _, capsule = _core.simulate(_sets(values), _profile(profile), t_end, cycles, after_jump, method, rtol, atol,
                                None, dt, _solver(solver), True, law)
    return pa.RecordBatchReader.from_stream(_ArrowStream(capsule)).read_all()


class _ArrowStream:
    """An Arrow C stream (the Arrow PyCapsule interface), read once."""

    def __init__(self, capsule):
        self._capsule = capsule

    def __arrow_c_stream__(self, requested_schema=None):
        return self._capsule


def _plain(v, path="spec"):
    """`v` with numpy scalars as Python numbers; a NaN or infinity is refused naming its path."""
    if isinstance(v, dict):
        return {k: _plain(x, f"{path}.{k}") for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x, f"{path}[{i}]") for i, x in enumerate(v)]
    if hasattr(v, "item") and not isinstance(v, (str, bytes)):
        v = v.item()
    if isinstance(v, float) and v != v or v in (float("inf"), float("-inf")):
        raise ValueError(f"sweep spec: {path} must be a finite number, got {v}")
    return v


def _spec_path(spec: Spec, d: str) -> str:
    if isinstance(spec, dict):
        # A fixed file name: the spec's name is checked by the engine, never used as a path.
        # An unnamed spec is named `sweep`, after the file.
        path = Path(d) / "sweep.json"
        path.write_text(json.dumps(_plain(spec), allow_nan=False))
        return str(path)
    return os.fspath(spec)


def run(spec: Spec, out: Union[str, os.PathLike, None] = None, *, jobs: Optional[int] = None,
        shard: Optional[str] = None, resume: Optional[bool] = None, force: bool = False) -> str:
    """`sweep run`: the spec (a dict or a path to its JSON) into `out` (default results/<name>);
    `shard` as "K/N". Returns the report line. `resume` None (the default) resumes where `out`
    holds a dataset already, so a notebook cell run again stores the same runs and computes only
    what is missing; True always resumes, False refuses a dataset that holds any of the runs."""
    return _write("run", spec, out, jobs, shard, resume, force)


def boundary(spec: Spec, out: Union[str, os.PathLike, None] = None, *, jobs: Optional[int] = None,
             shard: Optional[str] = None, resume: Optional[bool] = None, force: bool = False) -> str:
    """`sweep boundary`: the spec's boundary search into `out`. Returns the report. `resume` as
    for `run`."""
    return _write("boundary", spec, out, jobs, shard, resume, force)


def _write(command: str, spec: Spec, out, jobs, shard, resume, force) -> str:
    """`sweep run` or `sweep boundary` (`command`) of the spec into `out`: the report."""
    with tempfile.TemporaryDirectory() as d:
        return _core.write(command, _spec_path(spec, d), None if out is None else os.fspath(out), _jobs(jobs), shard,
                           resume, force)


def status(out: Union[str, os.PathLike]) -> dict[str, Any]:
    """`sweep status --json`, with the CLI's exit code as `exit_code`."""
    text, code = _core.status_json(os.fspath(out))
    s = json.loads(text)
    s["exit_code"] = code
    return s


def summary(out: Union[str, os.PathLike], outputs: Union[str, tuple[str, ...]] = ()) -> list[dict[str, Any]]:
    """`sweep summary --json`: one object per grid point of every sampled plan."""
    if isinstance(outputs, str):
        outputs = (outputs,)
    return json.loads(_core.summary_json(os.fspath(out), list(outputs)))


def report(out: Union[str, os.PathLike], to: Union[str, os.PathLike, None] = None) -> str:
    """`sweep report`: writes the study's self-contained HTML page (default `out/report.html`)
    and returns its path; a dataset not complete or not verified still gets its page, which
    says so (in a notebook: `IPython.display.IFrame(wiperjump.report(out), 1000, 800)`)."""
    text, _code = _core.report(os.fspath(out), None if to is None else os.fspath(to))
    return text.split("report written: ", 1)[1].split(" (", 1)[0]


def load(out: Union[str, os.PathLike], *, frame: str = "polars"):
    """The runs of a dataset (`out` or `out/runs`) as a polars DataFrame, each run once, every
    part verified first as `sweep status` verifies it, sorted by run_index, and the study
    (`runs.state/study.json`: results version, span, solver, fixed parameters, plans) as a dict.

    `frame="pandas"` returns a pandas DataFrame instead, with each column's unit in
    `df.attrs["units"]` and its description in `df.attrs["descriptions"]` (polars frames carry
    no metadata: `units()` and `columns()` give the same by name)."""
    if frame not in ("polars", "pandas"):
        raise ValueError(f"frame must be \"polars\" or \"pandas\", got {frame!r}")
    df, study = _load(out)
    if frame == "polars":
        return df, study
    pdf = df.to_pandas()
    cols = {c["name"]: c for c in columns()}
    pdf.attrs["units"] = {n: cols[n]["unit"] for n in pdf.columns if n in cols}
    pdf.attrs["descriptions"] = {n: cols[n]["description"] for n in pdf.columns if n in cols}
    return pdf, study


def _load(out):
    import polars as pl

    runs, _, study = _core.study(str(out))
    runs, study = Path(runs), json.loads(study)
    kinds = {"f64": pl.Float64, "i64": pl.Int64, "bool": pl.Boolean, "str": pl.Utf8, "cat": pl.Categorical}
    schema = {name: kinds[k] for name, k, _, _ in _core.runs_columns()}
    # Every part verified as `sweep status` verifies it (its seal covers every byte); a part that
    # vanishes meanwhile (a compaction replaced it) makes the read start again.
    for attempt in range(50):
        parts = sorted(runs.glob("part-*.parquet"))
        bad, vanished = _core.unverified_parts(str(out), [p.name for p in parts])
        if bad:
            raise WiperJumpError(
                f"{len(bad)} part(s) fail verification, so nothing was loaded: " + "; ".join(bad)
                + " (resume the plan with resume=True, or `sweep run SPEC --resume`, to set them aside and compute their runs again)"
            )
        if not parts:
            return pl.DataFrame(schema=schema), study
        try:
            df = pl.read_parquet([str(p) for p in parts])
        except Exception as e:
            if all(p.exists() for p in parts):
                raise WiperJumpError(f"{runs}: its parts cannot be read together ({e}): `sweep status` names what is wrong") from e
            vanished = True
        if not vanished:
            break
        time.sleep(0.02)
    else:
        raise WiperJumpError(f"{runs}: its parts kept changing under 50 reads (compactions running?): read it again later")
    return df.unique(subset="run_id", keep="first", maintain_order=True).sort("run_index"), study
