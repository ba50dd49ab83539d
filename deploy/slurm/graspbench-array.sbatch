#!/usr/bin/env bash
# One shard of a graspbench run per array task: task I of an array of N runs `--shard I/N`
# into SHARD_DIR/I. Any study command works (paper sim, paper lab, bench, crosscheck).
#
#   jid=$(sbatch --parsable --array=0-3 deploy/slurm/graspbench-array.sbatch shards/sim paper sim)
#   sbatch --dependency=afterok:$jid deploy/slurm/graspbench-merge.sbatch shards/sim results/paper/sim
#
# The array must be 0…N-1 (Slurm's SLURM_ARRAY_TASK_COUNT is N). A task that is killed or
# requeued resumes its shard from the checkpoint (--resume), so rerunning it costs only the
# jobs it had not finished. To resubmit some tasks only, give the shard count, which such an
# array does not carry:
#   sbatch --array=1,3 --export=ALL,GRASPBENCH_SHARDS=4 deploy/slurm/graspbench-array.sbatch shards/sim paper sim GRASPBENCH names the binary (default: graspbench on PATH).
# Studies that scan (paper lab, --perception scan) give one machine's numbers only on one CPU
# type: keep the array on one partition or add --constraint (README: Same numbers on every
# machine).
#SBATCH --job-name=graspbench
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=graspbench-%A_%a.out
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 SHARD_DIR STUDY [ARGS…]   (e.g. shards/sim paper sim)" >&2
  exit 2
fi
shards=$1
shift
index=${SLURM_ARRAY_TASK_ID:?"not an array task: submit with sbatch --array=0-(N-1)"}
count=${GRASPBENCH_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?"not an array task: submit with sbatch --array=0-(N-1)"}}
mkdir -p "$shards"
exec "${GRASPBENCH:-graspbench}" "$@" --shard "$index/$count" --resume --out "$shards/$index"
