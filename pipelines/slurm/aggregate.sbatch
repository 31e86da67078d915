#!/usr/bin/env bash
# After every shard: the polars aggregation of the shared output folder.
#   sbatch --dependency=afterok:<array job id> pipelines/slurm/aggregate.sbatch
#SBATCH --job-name=evtol-aggregate
#SBATCH --cpus-per-task=1
#SBATCH --output=evtol-aggregate-%j.log
set -euo pipefail
EVTOL=${EVTOL:-target/release/evtol}
OUT=${OUT:-outputs/fleet-sweep}
"$EVTOL" aggregate "$OUT"
