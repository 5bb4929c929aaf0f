#!/usr/bin/env bash
# Runs `lfo eval chain` on a Slurm cluster: a job array of N shards, then a merge job that
# starts only when every shard succeeded (--dependency=afterok) and writes OUT/eval.json and
# OUT/eval.txt, the same as one unsharded run would print.
#
#   scripts/slurm/submit.sh N OUT -- EVAL-CHAIN-ARGS...
#   scripts/slurm/submit.sh 40 results/kinect -- --seeds 0..4000 --noise kinect
#
# LFO names the lfo binary (default: lfo on PATH); extra sbatch options go in SBATCH_ARGS
# (e.g. "--partition=cpu --time=01:00:00"). Prints the two job ids.
set -euo pipefail
if [ $# -lt 3 ] || [ "$3" != "--" ]; then
    echo "usage: $0 N OUT -- EVAL-CHAIN-ARGS..." >&2
    exit 2
fi
n="$1"; out="$2"; shift 3
here="$(cd "$(dirname "$0")" && pwd)"
lfo="${LFO:-lfo}"
mkdir -p "$out/shards"
out="$(cd "$out" && pwd)"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options.
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="1-$n" --chdir="$PWD" \
    --export=ALL,LFO="$lfo",OUT="$out",LFO_ARGS="$*" "$here/eval-chain.sbatch")
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:${array%%;*}" \
    --job-name=lfo-eval-merge --chdir="$PWD" --output="$out/merge-%j.out" \
    --wrap="'$lfo' eval merge '$out/shards' --json > '$out/eval.json' && '$lfo' eval merge '$out/shards' > '$out/eval.txt'")
echo "$array $merge"
