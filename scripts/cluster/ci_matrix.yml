# One sweep as a CI matrix (GitHub Actions syntax): each job runs one shard and uploads its part
# files; a last job downloads them all into one dataset directory and checks it.
name: sweep
on: workflow_dispatch
jobs:
  shard:
    runs-on: ubuntu-latest
    strategy:
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - run: cargo build --release -p sweep
      - run: target/release/sweep run sweeps/default.json --out results/default --shard ${{ matrix.shard }}/4
      - uses: actions/upload-artifact@v4
        with: { name: "parts-${{ matrix.shard }}", path: results/default/runs/part-*.parquet }
  combine:
    needs: shard
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with: { pattern: "parts-*", path: results/default/runs, merge-multiple: true }
      - run: bash scripts/venv.sh && .venv/bin/python scripts/check_results.py results/default
