#!/usr/bin/env bash
# One shard of `lfo eval chain` as a task of a Slurm job array: task K of N evaluates
# demonstrations K-1, K-1+N, ... and writes OUT/shards/shard-K.json. Submit with
# scripts/slurm/submit.sh, which also queues the merge after the whole array succeeds.
#
# Environment (set by submit.sh, or by hand with sbatch --export):
#   LFO      the lfo binary (default: lfo on PATH)
#   OUT      the folder for the shard results
#   LFO_ARGS the arguments of `lfo eval chain` other than --shard and --output,
#            e.g. "--seeds 0..1000 --noise kinect --scene scenes/microwave"
#SBATCH --job-name=lfo-eval-chain
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${OUT:?set OUT}" "${LFO_ARGS:?set LFO_ARGS}"
k="${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=1-N)}"
n="${SLURM_ARRAY_TASK_COUNT:?run as a job array (sbatch --array=1-N)}"
# shellcheck disable=SC2086 # LFO_ARGS is a list of arguments.
"${LFO:-lfo}" eval chain $LFO_ARGS --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "$k/$n" --output "$OUT/shards/shard-$k.json"
