#!/usr/bin/env bash
# Creates .venv with what the Python scripts need (idempotent). Usage: bash scripts/venv.sh
# [--package]; with --package it also builds the wiperjump Python package (crates/wiper-py, by
# maturin, the dev profile: our crates optimised) and installs it into .venv, with pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy, SALib" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check pandas pyarrow polars matplotlib sympy SALib
fi
.venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy, SALib; from importlib.metadata import version; print('python env ok:', 'pandas', pandas.__version__, 'polars', polars.__version__, 'pyarrow', pyarrow.__version__, 'SALib', version('SALib'))"
if [ "${1:-}" = "--package" ]; then
  .venv/bin/python -c "import maturin, pytest" 2>/dev/null \
    || .venv/bin/pip install --quiet --disable-pip-version-check "maturin>=1.7,<2" "pytest>=7"
  VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop --quiet -m crates/wiper-py/Cargo.toml
  .venv/bin/python -c "import wiperjump; print('wiperjump', wiperjump.__version__, 'installed in .venv')"
fi
