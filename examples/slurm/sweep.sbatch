#!/bin/bash
# A sweep as a Slurm array job: one shard per array task, then a merge that waits for them all.
#
#   sbatch examples/slurm/sweep.sbatch                       # the defaults below
#   SCENE=my.ron GRID=my_sweep.ron OUT=out/my_sweep SHARDS=16 sbatch --array=0-15 examples/slurm/sweep.sbatch
#
# Submitted as is, this script submits itself as the array (SHARDS tasks) and the merge step
# (afterany: the merge runs even if a shard failed, and says which cases are missing). Sizing:
# docs/sweeps.md. Every task writes its own directory OUT/shard_I; a task that is requeued or
# resubmitted runs only the cases its directory does not already hold.
#SBATCH --job-name=undertow-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=500M
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%x-%A_%a.out

set -euo pipefail

SCENE=${SCENE:-assets/scenes/paper_5_1.ron}
GRID=${GRID:-assets/sweeps/end_gain.ron}
OUT=${OUT:-out/sweep_end_gain}
SHARDS=${SHARDS:-4}
# The program: built once on the login node (cargo build --release), shared by the tasks.
UNDERTOW=${UNDERTOW:-target/release/undertow}

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" && -z "${UNDERTOW_MERGE:-}" ]]; then
    # Not yet inside the array: submit the array, then the merge depending on it.
    array=$(sbatch --parsable --array=0-$((SHARDS - 1)) \
        --export=ALL,SCENE="$SCENE",GRID="$GRID",OUT="$OUT",SHARDS="$SHARDS",UNDERTOW="$UNDERTOW" "$0")
    sbatch --dependency=afterany:"$array" --cpus-per-task=1 --time=00:10:00 \
        --job-name=undertow-sweep-merge \
        --export=ALL,UNDERTOW_MERGE=1,OUT="$OUT",SHARDS="$SHARDS",UNDERTOW="$UNDERTOW" "$0"
    echo "submitted array job $array ($SHARDS shards) and its merge"
    exit 0
fi

if [[ -n "${UNDERTOW_MERGE:-}" ]]; then
    shards=()
    for ((i = 0; i < SHARDS; i++)); do shards+=("$OUT/shard_$i"); done
    exec "$UNDERTOW" sweep merge "${shards[@]}" --out "$OUT"
fi

# One array task: shard SLURM_ARRAY_TASK_ID of SHARDS, its cases on the task's CPUs.
exec "$UNDERTOW" sweep "$SCENE" --grid "$GRID" --out "$OUT/shard_$SLURM_ARRAY_TASK_ID" \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --threads "${SLURM_CPUS_PER_TASK:-1}"
