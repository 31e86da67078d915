#!/usr/bin/env bash
# One task of the array: shard $SLURM_ARRAY_TASK_ID of N into the shared output folder.
#   sbatch --array=1-N pipelines/slurm/shard.sbatch   (or pipelines/slurm/submit.sh N)
# Environment: EVTOL (binary), PIPELINE, OUT (shared storage), SHARDS (N; default: array size).
#SBATCH --job-name=evtol-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=evtol-shard-%A_%a.log
set -euo pipefail
EVTOL=${EVTOL:-target/release/evtol}
PIPELINE=${PIPELINE:-pipelines/fleet-sweep.toml}
OUT=${OUT:-outputs/fleet-sweep}
SHARDS=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run as an array job, or set SHARDS}}
set +e
"$EVTOL" run "$PIPELINE" --out "$OUT" --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
code=$?
set -e
# Exit code 3 means some cases failed: they are rows with status and reason, not a broken task.
if [ "$code" -ne 0 ] && [ "$code" -ne 3 ]; then exit "$code"; fi
