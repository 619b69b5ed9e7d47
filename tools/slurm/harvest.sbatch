#!/bin/bash
# A Pomona harvest run as a Slurm job array: each array task runs one shard of the episodes
# (`pomona run` takes it from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT) into
# OUT/shard-I-of-K, and the first task submits a job that waits for the whole array
# (afterany) and merges the shards into OUT/merged. Submit it once:
#   sbatch tools/slurm/harvest.sbatch
# after editing the settings below, or print one filled in for a run with
#   pomona run SCENARIO --episodes N [--set ...] --out DIR --slurm-script --tasks K > job.sbatch
# OUT must be a folder every node sees. A task stopped part-way resumes with
#   pomona run --resume OUT/shard-I-of-K
#SBATCH --job-name=pomona-harvest
#SBATCH --array=1-4
#SBATCH --cpus-per-task=2
#SBATCH --output=pomona-harvest-%A_%a.out
set -euo pipefail

# --- settings (pomona run --slurm-script fills these in) ---
POMONA=pomona
SCENARIO=scenarios/quickstart.yaml
OUT=out/slurm
RUN_ARGS=(--episodes 8)
# ---

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "harvest.sbatch: submit it with sbatch (it runs as a job array)" >&2
  exit 2
fi
mkdir -p "$OUT"
if [ "$SLURM_ARRAY_TASK_ID" = "${SLURM_ARRAY_TASK_MIN:-1}" ]; then
  sbatch --parsable --job-name=pomona-merge --dependency="afterany:$SLURM_ARRAY_JOB_ID" \
    --output="$OUT/merge-%j.out" \
    --wrap="'$POMONA' merge '$OUT'/shard-*-of-$SLURM_ARRAY_TASK_COUNT --out '$OUT/merged'"
fi
"$POMONA" run "$SCENARIO" "${RUN_ARGS[@]}" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}"
