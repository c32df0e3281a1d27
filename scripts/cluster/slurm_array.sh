#!/usr/bin/env bash
# One sweep as a SLURM job array: task K of N runs shard K/N into the shared dataset directory.
# Submit from the repository root on a shared filesystem that gives flock(2) locks (see README,
# "Sharding"):
#   cargo build --release -p sweep
#   sbatch --array=1-8 scripts/cluster/slurm_array.sh sweeps/default.json results/default
#   sbatch --array=1-8 scripts/cluster/slurm_array.sh sweeps/default.json results/default boundary
# (A boundary search is shared out in blocks of up to boundary.scan_every lines: the default's 13
# h_d lines are scanned on its own grid, one line per block, for up to 13 busy tasks; a search
# by continuation, at the default 16, is one block per 16 lines.)
#   target/release/sweep status results/default        # the last step: exit 0 when complete
# Re-submitting the same array resumes: each task skips the runs already stored, and recovers the
# journals of tasks that were killed. Tasks of a grid and of a boundary search may run at once.
# SWEEP overrides the binary (default target/release/sweep); the CPUs of a task are its threads.
#SBATCH --job-name=wiper-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
usage="usage: sbatch --array=1-N slurm_array.sh SPEC OUT [run|boundary]"
spec=${1:?$usage}
out=${2:?$usage}
cmd=${3:-run}
k=${SLURM_ARRAY_TASK_ID:?run as a job array}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
# SIGTERM before the time limit: the sweep finishes its runs in flight and writes its last part.
exec "${SWEEP:-target/release/sweep}" "$cmd" "$spec" --out "$out" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume
