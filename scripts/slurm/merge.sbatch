#!/usr/bin/env bash
# Merges the shard folders OUT/shard-* of a trackbench experiment into OUT/merged and writes its
# statistics. Submitted by scripts/slurm/submit after the array (--dependency=afterok).
#SBATCH --job-name=trackbench-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%j.out
set -euo pipefail
out="$1"
trackbench="${TRACKBENCH:-trackbench}"
exec "$trackbench" merge "$out"/shard-* --out "$out/merged"
