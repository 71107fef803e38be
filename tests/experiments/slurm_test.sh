#!/usr/bin/env bash
# The Slurm path of an experiment on a real (single-node) Slurm: starts munged, slurmctld and
# slurmd in a temporary folder, submits the shards as a job array and the merge job with
# scripts/slurm/submit --wait, and compares the merged results with the one-machine run byte for
# byte. If Slurm cannot start, the test fails with the reason; it is never skipped.
set -euo pipefail
exe="$1" src="$2"
work="$(mktemp -d /tmp/trackbench-slurm.XXXXXX)"
source "$src/tests/experiments/slurm_cluster.sh"
trap 'slurm_stop "$work/cluster"; rm -rf "$work"' EXIT
slurm_start "$work/cluster"
scenario="$src/tests/experiments/fixtures/two_controllers.yaml"
"$exe" experiment "$scenario" --out "$work/local" --quiet
TRACKBENCH="$exe" "$src/scripts/slurm/submit" "$scenario" "$work/slurm" 3 --wait
ls "$work/slurm"
for f in experiment.json trials.csv summary.csv paired.csv sensitivity.csv summary.md; do
  cmp "$work/local/$f" "$work/slurm/merged/$f"
done
echo "slurm: 3 array tasks and the merge gave the one-machine results byte for byte ($(($(wc -l < "$work/local/trials.csv") - 1)) rows)"
