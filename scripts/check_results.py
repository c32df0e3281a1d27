#!/usr/bin/env python3
"""Checks a runs dataset (OUT/runs/) from both pandas and polars: the schema has every column
with the documented type, the row count is as expected, run ids are unique, and the nulls are
where they belong (t_jump null exactly when there is no jump, error null exactly when the run
did not fail), and every part file carries the spec, solver options, tool version and commit in
its metadata. Exits non-zero on the first failure.

Dependencies: pandas, pyarrow, polars (bash scripts/venv.sh).
"""
import argparse
import json
import sys
from pathlib import Path

import pandas as pd
import polars as pl
import pyarrow.parquet as pq

TYPES = {"run_id": pl.String, "run_index": pl.Int64, "status": pl.Categorical, "method": pl.Categorical,
         "after_jump": pl.Categorical, "error_kind": pl.Categorical, "jumped": pl.Boolean,
         "error": pl.String, "t_jump": pl.Float64, "dir_jump": pl.Int64, "theta0_deg": pl.Float64,
         "h_d": pl.Float64, "A": pl.Float64, "B": pl.Float64, "E": pl.Float64, "n_min": pl.Float64,
         "slip_to_stick": pl.Int64, "stick_fraction": pl.Float64, "rhs_evals": pl.Int64}


def fail(msg):
    sys.exit(f"check_results: FAIL: {msg}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path, help="sweep output directory (holding runs/)")
    ap.add_argument("--expect", type=int, help="expected number of runs")
    a = ap.parse_args()
    runs = a.out / "runs"

    df = pl.read_parquet(runs)
    pdf = pd.read_parquet(runs, dtype_backend="numpy_nullable")
    if len(df) != len(pdf):
        fail(f"polars reads {len(df)} rows, pandas {len(pdf)}")
    if a.expect is not None and len(df) != a.expect:
        fail(f"expected {a.expect} runs, found {len(df)}")
    for name, t in TYPES.items():
        if name not in df.columns:
            fail(f"column {name} missing")
        if df.schema[name] != t:
            fail(f"column {name} is {df.schema[name]}, expected {t}")
    if list(df.columns) != list(pdf.columns):
        fail("pandas and polars disagree on the columns")
    if df["run_id"].n_unique() != len(df):
        fail("duplicate run ids")
    jumped = df["status"] == "jumped"
    if not (df["jumped"] == jumped).all():
        fail("jumped disagrees with status")
    if not (df["t_jump"].is_null() == ~jumped).all():
        fail("t_jump must be null exactly when there is no jump")
    failed = df["status"] == "failed"
    if not (df["error"].is_null() == ~failed).all():
        fail("error must be null exactly when the run did not fail")
    if not df["status"].is_in(["no_jump", "jumped", "failed"]).all():
        fail(f"unknown status values {df['status'].unique().to_list()}")
    ok = df.filter(~failed)
    if len(ok) and (ok["max_event_residual"] > 1e-10).any():
        fail("an event was located with |R|/scale > 1e-10")
    if pdf["t_jump"].dtype != "Float64" or pdf["dir_jump"].dtype != "Int64" or pdf["status"].dtype != "category":
        fail(f"pandas nullable types lost: t_jump {pdf['t_jump'].dtype}, dir_jump {pdf['dir_jump'].dtype}")
    for part in sorted(runs.glob("part-*.parquet")):
        meta = pq.ParquetFile(part).metadata.metadata or {}
        for key in (b"wiper_jump.spec", b"wiper_jump.solver", b"wiper_jump.version", b"wiper_jump.git_commit",
                    b"wiper_jump.results_version", b"wiper_jump.command", b"wiper_jump.shard"):
            if key not in meta:
                fail(f"{part.name}: metadata {key.decode()} missing")
        # Self-describing: the study in the Arrow schema's metadata too, a unit and a
        # description on every column that has them.
        schema = pq.read_table(part).schema
        if b"wiper_jump.spec" not in (schema.metadata or {}):
            fail(f"{part.name}: the Arrow schema carries no study metadata")
        for name, unit in (("h_d", b"m"), ("t_jump", b"s"), ("theta0_deg", b"deg")):
            fm = schema.field(name).metadata or {}
            if fm.get(b"unit") != unit or not fm.get(b"description"):
                fail(f"{part.name}: column {name} has field metadata {fm}, want unit {unit.decode()} and a description")
    study = a.out / "runs.state" / "study.json"
    if not study.exists():
        fail("runs.state/study.json missing")
    st = json.loads(study.read_text())
    for key in ("results_version", "span", "solver", "fixed", "plans"):
        if key not in st:
            fail(f"study.json lacks {key}")
    versions = {pq.ParquetFile(p).metadata.metadata[b"wiper_jump.results_version"].decode()
                for p in runs.glob("part-*.parquet")}
    if versions != {str(st["results_version"])}:
        fail(f"parts of results versions {versions}, study {st['results_version']}")
    counts = df["status"].value_counts().sort("status")
    print(f"check_results: ok: {len(df)} runs, {len(df.columns)} columns, "
          + ", ".join(f"{r['status']} {r['count']}" for r in counts.iter_rows(named=True)))


if __name__ == "__main__":
    main()
