#!/usr/bin/env bash
# CI: the cluster path for real. Starts a single-node SLURM (slurm_local.sh), submits the
# repository's own slurm_array.sh twice at once into one dataset directory: a grid as a 4-task
# array and a boundary search as a 4-task array. One task of each is SIGKILLed mid-way (as soon as
# its journal holds a run), both arrays are re-submitted, and then `sweep status` must report the
# dataset complete, and its runs and boundary table must equal those of one unsharded process.
# Usage: bash scripts/cluster/slurm_ci.sh [SWEEP_BINARY]   (default target/release/sweep)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
export SWEEP=${1:-$root/target/release/sweep}
PY=$root/.venv/bin/python
[[ -x $SWEEP ]] || { echo "slurm_ci: no sweep binary at $SWEEP (cargo build --release -p sweep)" >&2; exit 1; }
tmp=$(mktemp -d)
cluster=$tmp/slurm
t0=$SECONDS
cleanup() { bash "$root/scripts/cluster/slurm_local.sh" stop "$cluster" || true; rm -rf "$tmp"; }
trap cleanup EXIT
# MinJobAge 5 s: sbatch --wait then looks every 2 s instead of every 32 s.
conf=$(SLURM_LOCAL_MIN_JOB_AGE=5 bash scripts/cluster/slurm_local.sh start "$cluster")
eval "$conf"
echo "slurm_ci: cluster up after $((SECONDS - t0)) s"

# 8 h_d lines in 4 blocks of 2 (boundary.scan_every = 2): each boundary task searches one block,
# a scanned line and one continued from it.
cat > "$tmp/spec.json" << 'JSON'
{
  "name": "slurm",
  "axes": {
    "h_d": { "values": [0.003, 0.0035, 0.004, 0.0045, 0.005, 0.0055, 0.006, 0.0065] },
    "theta0_deg": { "range": { "start": 0, "stop": 9.5, "step": 0.5 } }
  },
  "span": { "cycles": 2 },
  "boundary": { "axis": "theta0_deg", "tol": 0.02, "scan_every": 2 }
}
JSON
data=$tmp/data
mkdir -p "$tmp/jobs"
cd "$tmp/jobs" # job output files land here
submit() { # submit COMMAND: the array, without waiting; prints the job id
  sbatch --parsable --cpus-per-task=1 --array=1-4 --export=ALL "$root/scripts/cluster/slurm_array.sh" \
    "$tmp/spec.json" "$data" "$1"
}
# Waits until a journal of writer TAG-PREFIX holds a run, then SIGKILLs array element JOB_K.
kill_when_journalled() { # prefix job k
  local i
  for ((i = 0; i < 600; i++)); do
    if compgen -G "$data/runs.state/journal-$1-*.jsonl" > /dev/null \
      && [[ -n $(find "$data/runs.state" -name "journal-$1-*.jsonl" -size +0 2> /dev/null) ]]; then
      scancel --batch --signal=KILL "$2_$3"
      echo "slurm_ci: SIGKILLed array element $2_$3 after its first journalled run"
      return 0
    fi
    sleep 0.05
  done
  echo "slurm_ci: element $2_$3 never journalled a run" >&2
  return 1
}
wait_job() { # waits until an already submitted job has left the queue
  while [[ -n $(squeue -h -j "$1" -o %i 2> /dev/null) ]]; do sleep 0.5; done
}

t1=$SECONDS
grid=$(submit run)
bound=$(submit boundary)
echo "slurm_ci: submitted grid array $grid and boundary array $bound"
kill_when_journalled s002of004 "$grid" 2
kill_when_journalled b003of004 "$bound" 3
wait_job "$grid"
wait_job "$bound"
echo "slurm_ci: first submission done after $((SECONDS - t1)) s"
set +e
"$SWEEP" status "$data" > "$tmp/status1.txt"
code=$?
set -e
cat "$tmp/status1.txt"
if ((code != 1)); then
  echo "slurm_ci: status after the kills exited $code, expected 1 (incomplete)" >&2
  exit 1
fi
# (A killed task's journal may already be recovered by a task that started after it.)

# Re-submit both arrays, this time waiting with sbatch --wait.
t2=$SECONDS
sbatch --wait --cpus-per-task=1 --array=1-4 --export=ALL "$root/scripts/cluster/slurm_array.sh" "$tmp/spec.json" "$data" run > /dev/null &
w1=$!
sbatch --wait --cpus-per-task=1 --array=1-4 --export=ALL "$root/scripts/cluster/slurm_array.sh" "$tmp/spec.json" "$data" boundary > /dev/null
wait "$w1"
echo "slurm_ci: re-submission done after $((SECONDS - t2)) s"
grep -h "recovered" slurm-*.out | sed 's/^/slurm_ci: task log: /' || true
"$SWEEP" status "$data" | tee "$tmp/status2.txt"

# The same spec by one unsharded process.
"$SWEEP" run "$tmp/spec.json" --out "$tmp/reference" --quiet
"$SWEEP" boundary "$tmp/spec.json" --out "$tmp/reference" --quiet
"$PY" "$root/scripts/cluster/compare_datasets.py" "$data" "$tmp/reference"
echo "slurm_ci: ok in $((SECONDS - t0)) s"
