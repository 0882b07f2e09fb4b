#!/usr/bin/env bash
# One dataset over a Slurm job array: each array task generates its part (`--shard env` reads
# SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT) into the shared folder OUT, writing
# OUT/manifest-K-of-N.csv; a job that depends on the array merges the manifests. Submit from a clone of the
# workspace on a filesystem every node sees, after `scripts/setup.sh` there:
#   jid=$(sbatch --parsable --array=0-7 deploy/slurm/generate_dataset.sbatch results/big 4000)
#   sbatch --dependency=afterok:$jid --wrap "scripts/generate_dataset.sh --merge results/big --out results/big"
# A failed or preempted task can be resubmitted alone (--array=K): a rerun skips the trials it finished.
#SBATCH --job-name=drumsim-dataset
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
out=${1:?usage: sbatch --array=0-N-1 deploy/slurm/generate_dataset.sbatch OUT TRIALS [SEED]}
trials=${2:?usage: sbatch --array=0-N-1 deploy/slurm/generate_dataset.sbatch OUT TRIALS [SEED]}
seed=${3:-0}
cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")/../..}"
# Every task the same dataset (trials, seed, schemes): the shard picks its trials from the whole plan.
exec scripts/generate_dataset.sh --out "$out" --trials "$trials" --seed "$seed" -j "${SLURM_CPUS_PER_TASK:-2}" \
  --shard env
