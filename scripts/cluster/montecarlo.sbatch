#!/bin/bash
# A Monte Carlo series or a sweep as a Slurm job array: one array task per shard
# (`slamlab ... --shard K/N`), then a merge job that starts when every task has succeeded.
#
#   bash scripts/cluster/montecarlo.sbatch [--shards N] OUT COMMAND ARGS...
#
#   bash scripts/cluster/montecarlo.sbatch --shards 8 out/factory-mc \
#       montecarlo scenarios/factory.json --runs 200
#   bash scripts/cluster/montecarlo.sbatch --shards 16 out/noise-sweep \
#       sweep scenarios/seed-localization.json --vary sensor.noise_std[0]=log:1e-3:1e-1:9 --runs 200
#
# Run with bash on the login node: it submits itself twice (sbatch --array=1-N, then
# sbatch --dependency=afterok:ARRAY) and prints both job ids. The parts go to OUT/parts/,
# the logs to OUT/logs/, the merged result (the files one process writes) to OUT/.
# SLAMLAB names the executable (default: slamlab on PATH). Partition, account, time limit:
# sbatch's own environment variables (SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_TIMELIMIT)
# or the #SBATCH lines below.
#SBATCH --job-name=slamlab
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

shards=8
if [[ "${1:-}" == "--shards" ]]; then
  shards="$2"
  shift 2
fi
if [[ $# -lt 2 || ! "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: bash $0 [--shards N] OUT montecarlo|sweep ARGS..." >&2
  exit 2
fi
out="$1"
shift
kind="$1"
if [[ "$kind" != montecarlo && "$kind" != sweep ]]; then
  echo "$0: the command is montecarlo or sweep, found '$kind'" >&2
  exit 2
fi
slamlab="${SLAMLAB:-slamlab}"

case "${SLAMLAB_STAGE:-submit}" in
  submit)
    mkdir -p "$out/parts" "$out/logs"
    script="$(realpath "$0")"
    array=$(SLAMLAB_STAGE=shard sbatch --parsable --export=ALL --array="1-$shards" \
      --output="$out/logs/shard_%a.log" "$script" --shards "$shards" "$out" "$@")
    array="${array%%;*}"
    merge=$(SLAMLAB_STAGE=merge sbatch --parsable --export=ALL --dependency="afterok:$array" \
      --job-name=slamlab-merge --output="$out/logs/merge.log" "$script" --shards "$shards" \
      "$out" "$@")
    merge="${merge%%;*}"
    echo "shards: job array $array (1-$shards); merge: job $merge; results in $out"
    ;;
  shard)
    # Slurm numbers the tasks 1..N as submitted; the shard is K of N.
    exec "$slamlab" "$@" --progress never \
      --shard "$SLURM_ARRAY_TASK_ID/$shards" --out "$out/parts"
    ;;
  merge)
    parts=()
    for k in $(seq 1 "$shards"); do parts+=("$out/parts/${kind}_part_${k}_of_${shards}.json"); done
    exec "$slamlab" merge "${parts[@]}" --out "$out"
    ;;
  *)
    echo "$0: SLAMLAB_STAGE is submit, shard or merge" >&2
    exit 2
    ;;
esac
