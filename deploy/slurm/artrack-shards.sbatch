#!/usr/bin/env bash
# The default suite as a Slurm job array of 4 shards, then one merge job:
#   cargo build --release -p artrack && export PATH="$PWD/target/release:$PATH"
#   jobid=$(sbatch --parsable deploy/slurm/artrack-shards.sbatch)
#   sbatch --dependency=afterok:$jobid --wrap "artrack merge results/shards/shard-* --out results/latest"
# Run from the repository root (the suite's paths are relative to it). Each task is one shard;
# Slurm sets SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, which run-shard.sh reads.
#SBATCH --job-name=artrack-shards
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=results/shards/slurm-%A_%a.out
set -euo pipefail
mkdir -p results/shards
export SHARD_COUNT=4
exec deploy/run-shard.sh --threads "${SLURM_CPUS_PER_TASK:-2}"
