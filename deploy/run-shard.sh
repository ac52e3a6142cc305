#!/usr/bin/env bash
# Runs one shard of an artrack suite. The shard index comes from the scheduler:
#   Slurm job array          SLURM_ARRAY_TASK_ID   (count: SLURM_ARRAY_TASK_COUNT)
#   Kubernetes Indexed Job   JOB_COMPLETION_INDEX  (count: SHARD_COUNT from the manifest)
#   anything else            SHARD_INDEX           (count: SHARD_COUNT)
# Writes ${SHARD_OUT:-results/shards}/shard-<index>; join them with
#   artrack merge results/shards/shard-* --out results/latest
# Extra arguments go to `artrack run` (e.g. --suite FILE --seeds 3). ARTRACK names the binary.
set -euo pipefail
index="${SLURM_ARRAY_TASK_ID:-${JOB_COMPLETION_INDEX:-${SHARD_INDEX:-}}}"
count="${SHARD_COUNT:-${SLURM_ARRAY_TASK_COUNT:-}}"
if [ -z "$index" ] || [ -z "$count" ]; then
    echo "run-shard.sh: no shard index or count: set SLURM_ARRAY_TASK_ID (Slurm array)," \
        "JOB_COMPLETION_INDEX (Kubernetes Indexed Job) or SHARD_INDEX, and SHARD_COUNT" >&2
    exit 2
fi
out="${SHARD_OUT:-results/shards}/shard-$index"
exec "${ARTRACK:-artrack}" run --shard "$index/$count" --out "$out" --quiet "$@"
