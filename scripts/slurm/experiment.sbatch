#!/usr/bin/env bash
# One shard of a trackbench experiment per array task: task I of N runs the cells with
# index % N == I into OUT/shard-I (a rerun of a task resumes). Submitted by scripts/slurm/submit,
# which adds the merge job; or by hand:
#   sbatch --array=0-7 scripts/slurm/experiment.sbatch SCENARIO OUT [trackbench experiment options]
#SBATCH --job-name=trackbench-experiment
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
scenario="$1" out="$2"
shift 2
trackbench="${TRACKBENCH:-trackbench}"
: "${SLURM_ARRAY_TASK_ID:?run this as a job array (sbatch --array=0-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?run this as a job array (sbatch --array=0-N)}"
exec "$trackbench" experiment "$scenario" --out "$out/shard-$SLURM_ARRAY_TASK_ID" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet --no-stats "$@"
