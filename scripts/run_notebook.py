#!/usr/bin/env python3
"""Runs a notebook from a clean kernel, twice (the second run is a "Restart & run all": its
sweeps find their runs stored and resume), with the repository's root as the working
directory, and checks it: no cell raises, and at least --figures images come out of each run.
Writes the executed notebook beside the output (default target/tour.executed.ipynb) and prints
each run's time.

Usage: run_notebook.py [examples/tour.ipynb] [--figures 5] [-o target/tour.executed.ipynb]
Dependencies: nbclient, nbformat, ipykernel (scripts/requirements-package.txt).
"""
import argparse
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

ROOT = Path(__file__).resolve().parent.parent


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("notebook", nargs="?", default=str(ROOT / "examples/tour.ipynb"))
    ap.add_argument("--figures", type=int, default=5)
    ap.add_argument("-o", "--output", default=str(ROOT / "target/tour.executed.ipynb"))
    a = ap.parse_args()
    for run in (1, 2):
        nb = nbformat.read(a.notebook, as_version=4)
        t0 = time.time()
        try:
            NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}).execute()
        except CellExecutionError as e:
            sys.exit(f"{a.notebook}, run {run}: a cell failed:\n{e}")
        images = sum(1 for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                     if "image/png" in o.get("data", {}))
        print(f"{a.notebook}: run {run} from a clean kernel in {time.time() - t0:.1f} s, {images} figure(s)")
        if images < a.figures:
            sys.exit(f"{a.notebook}: {images} figure(s), want at least {a.figures}")
    Path(a.output).parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, a.output)
    print(f"notebook ok: {a.output}")


if __name__ == "__main__":
    main()
