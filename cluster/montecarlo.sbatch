#!/usr/bin/env bash
# A skyguide Monte-Carlo sweep as a Slurm job array: array task K flies shard K/M of
# the sweep into its own folder, with the task's CPUs as --jobs, always resuming from
# the rows already there (a task cut by its time limit or pre-empted and run again
# loses and repeats nothing). Submit through cluster/submit, or by hand:
#
#   SKYGUIDE_WORLD=forest_windy.ron SKYGUIDE_RUNS=200 SKYGUIDE_SHARDS=4 \
#     sbatch --array=0-3 --export=ALL cluster/montecarlo.sbatch
#
# and merge when all tasks are done:  skyguide merge sweep/forest_windy/shard-*
# See cluster/README.md for every variable.
#SBATCH --job-name=skyguide-mc
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=skyguide-mc-%A_%a.log
set -euo pipefail

fail() { echo "montecarlo.sbatch: $*" >&2; exit 2; }

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(M-1)}"
world="${SKYGUIDE_WORLD:?set SKYGUIDE_WORLD (a world file, or a name in worlds/)}"
runs="${SKYGUIDE_RUNS:?set SKYGUIDE_RUNS (missions per law, before sharding)}"
# The shard count is never read off the array: a task resubmitted alone
# (--array=2) must still fly shard 2 of the same M.
shards="${SKYGUIDE_SHARDS:?set SKYGUIDE_SHARDS (M, the array has tasks 0..M-1)}"
seed="${SKYGUIDE_SEED:-1}"
laws="${SKYGUIDE_LAWS:-rgc,apf}"
root="${SLURM_SUBMIT_DIR:-$PWD}"
bin="${SKYGUIDE_BIN:-$root/target/release/skyguide}"
name="$(basename "$world" .ron)"
out="${SKYGUIDE_OUT:-$root/sweep/$name}"
k="$SLURM_ARRAY_TASK_ID"
[ "$k" -lt "$shards" ] || fail "array task $k is not a shard of $shards (use --array=0-$((shards - 1)))"
[ -x "$bin" ] || fail "no skyguide binary at $bin (cargo build --release, or set SKYGUIDE_BIN)"
jobs="${SLURM_CPUS_PER_TASK:-1}"
dir="$out/shard-$k-of-$shards"
mkdir -p "$dir"
cd "$root"

echo "== $(date -u +%FT%TZ) job ${SLURM_ARRAY_JOB_ID:-?}_$k on $(hostname -s): $world shard $k/$shards, $runs runs of $laws, seed $seed, $jobs jobs -> $dir"
# --resume: keep the rows already in the shard's CSV (its manifest must name the same
# world, seed and shard, or the task fails rather than mixing sweeps) and fly the rest.
"$bin" montecarlo "$world" --runs "$runs" --controller "$laws" --seed "$seed" \
  --jobs "$jobs" --shard "$k/$shards" --out "$dir" --resume ${SKYGUIDE_ARGS:-} \
  >"$dir/summary-shard.txt"
csv="$dir/runs-shard$k-of-$shards.csv"
[ "$shards" -gt 1 ] || csv="$dir/runs.csv"
echo "== $(date -u +%FT%TZ) shard $k/$shards done: $(($(wc -l <"$csv") - 1)) rows in $csv"
