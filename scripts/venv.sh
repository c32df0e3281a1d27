#!/usr/bin/env bash
# Creates .venv with what the Python scripts need (idempotent). Usage: bash scripts/venv.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check pandas pyarrow polars matplotlib sympy
fi
.venv/bin/python -c "import pandas, pyarrow, polars, matplotlib, sympy; print('python env ok:', 'pandas', pandas.__version__, 'polars', polars.__version__, 'pyarrow', pyarrow.__version__)"
