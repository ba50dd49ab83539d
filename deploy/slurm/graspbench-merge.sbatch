#!/usr/bin/env bash
# Merges the shard folders SHARD_DIR/0 … SHARD_DIR/N-1 of one graspbench run into OUT, the
# run folder the unsharded run writes. Submit it to run after the array succeeded:
#
#   sbatch --dependency=afterok:<array job id> deploy/slurm/graspbench-merge.sbatch SHARD_DIR OUT
#
# `graspbench merge` checks that the shards are one configuration's complete set (every job
# exactly once) and names the shard folder that is missing, doubled or foreign.
#SBATCH --job-name=graspbench-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=graspbench-merge-%j.out
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: sbatch --dependency=afterok:JOBID $0 SHARD_DIR OUT" >&2
  exit 2
fi
shards=$1
out=$2
# The shard folders, by index (the hidden checkpoints beside them are not shards).
mapfile -t dirs < <(find "$shards" -mindepth 1 -maxdepth 1 -type d -regex '.*/[0-9]+' | sort -V)
if [ ${#dirs[@]} -eq 0 ]; then
  echo "no shard folders in $shards" >&2
  exit 1
fi
exec "${GRASPBENCH:-graspbench}" merge "${dirs[@]}" --out "$out"
