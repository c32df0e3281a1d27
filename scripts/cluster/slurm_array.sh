#!/usr/bin/env bash
# One sweep as a SLURM job array: task K of N runs shard K/N into the shared dataset directory.
# Submit from the repository root on a shared filesystem:
#   cargo build --release -p sweep
#   sbatch --array=1-8 scripts/cluster/slurm_array.sh sweeps/default.json results/default
# Re-submitting the same array resumes: each task skips the runs already stored.
#SBATCH --job-name=wiper-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
spec=${1:?usage: sbatch --array=1-N slurm_array.sh SPEC OUT}
out=${2:?usage: sbatch --array=1-N slurm_array.sh SPEC OUT}
k=${SLURM_ARRAY_TASK_ID:?run as a job array}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
# SIGTERM before the time limit: the sweep finishes its runs in flight and writes its last part.
exec target/release/sweep run "$spec" --out "$out" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume
