#!/usr/bin/env python3
"""Flips single bits of one part of a dataset and checks that verification catches every one.

    check_flips.py DIR [--random N] [--every-bit] [--seed S]

For each flip, a copy of the part with that one bit changed is verified as `sweep status`
verifies it (`wiperjump`'s `unverified_parts`, the same Rust code; `--sweep BIN` runs `BIN
status` on a copied dataset instead, slower). A flip that passes is classed the way pyarrow sees
the flipped file: `unreadable` (pyarrow cannot open or read it), `data` (a value differs),
`metadata` (the key-value metadata or the schema differ), or `no change` (the bytes carry nothing
pyarrow reads). The goal is 0 flips passing in every class but `no change`, and the script exits
1 otherwise. It prints the counts by class and by the region of the file the bit lies in (column
chunks, or the footer: Thrift metadata, ARROW:schema, key-value metadata).

`--random N` flips N random bits (default 1000: about a second); `--every-bit` flips every bit
of the part (8 per byte: the 44 kB part of `sweeps/smoke.json`, 355,312 flips, took 4.3 min on
this 2-core machine).
"""
import argparse
import random
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pyarrow.parquet as pq


def read(path):
    """(table, key-value metadata, schema) as pyarrow reads the file, or None if it cannot."""
    try:
        f = pq.ParquetFile(path)
        return f.read(), f.metadata.metadata, f.schema_arrow
    except Exception:
        return None


def classify(original, flipped_path):
    got = read(flipped_path)
    if got is None:
        return "unreadable"
    table, meta, schema = got
    if not table.equals(original[0]):
        return "data"
    if meta != original[1] or not schema.equals(original[2], check_metadata=True):
        return "metadata"
    return "no change"


def region(data, byte):
    """Where a byte lies: the column chunks, or the footer."""
    footer_len = int.from_bytes(data[-8:-4], "little")
    start = len(data) - 8 - footer_len
    if byte < 4 or byte >= len(data) - 8:
        return "frame"
    return "column chunks" if byte < start else "footer"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path, help="a dataset's output directory (holding runs/)")
    ap.add_argument("--random", type=int, default=1000, help="random flips (default 1000)")
    ap.add_argument("--every-bit", action="store_true", help="flip every bit of the part instead")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sweep", help="a sweep binary: verify each flip by `BIN status` on a copy")
    a = ap.parse_args()
    runs = a.dir / "runs"
    part = sorted(runs.glob("part-*.parquet"))[0]
    data = part.read_bytes()
    original = read(part)
    assert original is not None, f"{part} is unreadable before any flip"
    bits = range(len(data) * 8) if a.every_bit else random.Random(a.seed).sample(range(len(data) * 8), a.random)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "d"
        shutil.copytree(a.dir, copy)
        target = copy / "runs" / part.name
        if a.sweep is None:
            from wiperjump import _core

            verified = lambda: not _core.unverified_parts(str(copy))[0]
        else:
            verified = lambda: subprocess.run([a.sweep, "status", str(copy)], capture_output=True).returncode == 0
        assert verified(), "the dataset does not verify before any flip"
        passed, by_region = {}, {}
        for n, bit in enumerate(bits):
            flipped = bytearray(data)
            flipped[bit // 8] ^= 1 << (bit % 8)
            target.write_bytes(flipped)
            r = region(data, bit // 8)
            by_region.setdefault(r, [0, 0])[0] += 1
            if verified():
                c = classify(original, target)
                passed[c] = passed.get(c, 0) + 1
                by_region[r][1] += 1
        target.write_bytes(data)
    total = len(bits)
    print(f"{part.name} ({len(data)} bytes): {total} single-bit flips")
    for r, (n, p) in sorted(by_region.items()):
        print(f"  {r}: {n} flips, {p} passed verification")
    for c in ["data", "metadata", "unreadable", "no change"]:
        print(f"  passed with {c}: {passed.get(c, 0)}")
    bad = sum(v for k, v in passed.items() if k != "no change")
    print("ok: no flip passed with changed data or metadata, or unreadable" if bad == 0 else f"FAILED: {bad}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
