#!/usr/bin/env bash
# Creates .venv with what the Python scripts need (idempotent). Usage: bash scripts/venv.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy, SALib" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check pandas pyarrow polars matplotlib sympy SALib
fi
.venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy, SALib; from importlib.metadata import version; print('python env ok:', 'pandas', pandas.__version__, 'polars', polars.__version__, 'pyarrow', pyarrow.__version__, 'SALib', version('SALib'))"
