#!/usr/bin/env bash
# Creates .venv with what the Python scripts need, pinned in scripts/requirements.txt
# (idempotent: a second run only checks). Usage: bash scripts/venv.sh [--package]; with
# --package it also builds the wiperjump Python package (crates/wiper-py, by maturin, in the
# release profile, so that it reuses the release build of the main job and the tests: 72 s
# instead of 134 s for the dev profile on a fresh clone) and installs it into .venv, with pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  echo "python env: creating .venv"
  python3 -m venv .venv
fi
if .venv/bin/pip install --disable-pip-version-check --no-input --dry-run -r scripts/requirements.txt 2>/dev/null \
    | grep -q "^Would install"; then
  echo "python env: installing the pinned packages of scripts/requirements.txt (about a minute the first time; needs PyPI)"
  .venv/bin/pip install --quiet --disable-pip-version-check -r scripts/requirements.txt
fi
.venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy, SALib, duckdb; from importlib.metadata import version; print('python env ok:', ', '.join(f'{m} {version(m)}' for m in ('pandas', 'pyarrow', 'polars', 'matplotlib', 'sympy', 'SALib', 'duckdb')))"
if [ "${1:-}" = "--package" ]; then
  .venv/bin/pip install --quiet --disable-pip-version-check -r scripts/requirements-package.txt
  echo "python env: building the wiperjump package (maturin develop --release; about a minute after the release build, 5 min without)"
  VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop --release --quiet -m crates/wiper-py/Cargo.toml
  .venv/bin/python -c "import wiperjump; print('wiperjump', wiperjump.__version__, 'installed in .venv')"
fi
