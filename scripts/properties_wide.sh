#!/usr/bin/env bash
# The property test over every parameter's whole range (600 draws, each also continued after its
# jump), ignored in the default test run because it takes about 7 minutes on 2 cores: a
# nightly-style check that fails on any silent miss (a crossing or friction-law breach the scan
# finds in a run that reports it as valid). Prints the counts behind MODEL.md, "Guarantees of the
# event machinery".
# Usage: bash scripts/properties_wide.sh   (WIPER_PROPERTIES_DUMP=FILE writes every finding)
set -euo pipefail
cd "$(dirname "$0")/.."
WIPER_PROPERTIES_VERBOSE=1 cargo test --release -p wiper-core --test properties \
  random_runs_over_the_whole_ranges_keep_every_guarantee -- --ignored --nocapture 2>&1 |
  grep -E "runs with|continued after|h ρ|test result|panicked|missed"
