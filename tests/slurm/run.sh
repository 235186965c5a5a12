#!/usr/bin/env bash
# The cluster test: a small sweep run locally and as a 4-task Slurm job array on the
# single-node cluster that .ci/slurm-up.sh started. Checks that the merged outputs equal the
# local run byte for byte, that the node is still idle afterwards (a drained node can hide a
# failed task), and that a deliberately failed task can be rerun alone and merged.
# Prints a closing "N passed, N failed" line.
set -euo pipefail
cd "$(dirname "$0")/../.."

passed=0
failed=0
pass() { echo "ok: $*"; passed=$((passed + 1)); }
fail() { echo "FAILED: $*"; failed=$((failed + 1)); }

# The binary under test: $FORAGE_BIN, or else a build in the dev profile (optimised, Cargo.toml).
forage="${FORAGE_BIN:-}"
if [ -z "$forage" ]; then
  cargo build --locked --quiet
  forage="$PWD/target/debug/forage"
fi
work=$(mktemp -d /tmp/forage-slurm.XXXXXX)
trap 'rm -rf "$work"' EXIT

# A sweep of 2 variants × 2 values × 3 runs = 12 units, short enough for CI.
cat > "$work/sweep.toml" <<'TOML'
name = "slurm-sweep"
runs = 3
seed = 7
[[phase]]
steps = 300
red_fraction = 0.3
[[phase]]
steps = 300
red_fraction = 0.8
[sweep]
key = "history_length"
label = "L"
values = [5, 20]
[[variant]]
name = "History1"
policy = "history1"
[[variant]]
name = "History2"
policy = "history2"
TOML

outputs=(scenario.toml timeseries.csv robots.csv summary.json fig-foraging.svg fig-foraging.png fig-ratio.svg fig-ratio.png fig-robots.png fig-sweep.png)

same_outputs() { # $1 = reference folder, $2 = folder to compare
  local f
  for f in "${outputs[@]}"; do
    cmp -s "$1/$f" "$2/$f" || { echo "  $f differs"; return 1; }
  done
}

# Waits until none of the given jobs is queued or running (polling: sbatch --wait is slow).
wait_jobs() {
  local i
  for i in $(seq 1 1200); do
    [ -z "$(squeue -h -j "$1" 2>/dev/null)" ] && return 0
    sleep 0.1
  done
  echo "jobs $1 still queued after 120 s"; squeue; return 1
}

node_idle() { [ "$(sinfo -h -n localhost -o %T)" = idle ]; }

# Each array task's state, one line per task: "<task id> <state>".
task_states() {
  scontrol -o show job "$1" | sed -n 's/.*ArrayTaskId=\([0-9]*\).*JobState=\([A-Z_]*\).*/\1 \2/p' | sort -n
}

start=$(date +%s%N)
"$forage" run "$work/sweep.toml" --out "$work/local" --quiet --threads 2
local_s=$(( ($(date +%s%N) - start) / 1000000 ))
echo "local run: ${local_s} ms"

# 1. Submit through `forage slurm --submit`, wait, compare.
start=$(date +%s%N)
"$forage" slurm "$work/sweep.toml" --tasks 4 --cpus-per-task 1 --out "$work/cluster" --submit | tee "$work/submit.txt"
array_id=$(sed -n 's/^array job: //p' "$work/submit.txt")
merge_id=$(sed -n 's/^merge job: //p' "$work/submit.txt")
wait_jobs "$array_id,$merge_id"
slurm_s=$(( ($(date +%s%N) - start) / 1000000 ))
echo "through Slurm (submit to merged): ${slurm_s} ms"
if [ "$(task_states "$array_id" | awk '$2 != "COMPLETED"' | wc -l)" = 0 ] && [ "$(task_states "$array_id" | wc -l)" = 4 ]; then
  pass "the 4 array tasks completed"
else
  fail "array tasks: $(task_states "$array_id" | tr '\n' ' ')"
fi
if scontrol -o show job "$merge_id" | grep -q 'JobState=COMPLETED'; then pass "the merge job completed"; else fail "merge job: $(scontrol -o show job "$merge_id")"; fi
if same_outputs "$work/local" "$work/cluster"; then pass "merged outputs equal the local run byte for byte"; else fail "merged outputs differ from the local run"; fi
if node_idle; then pass "the node is idle after the jobs"; else fail "node not idle: $(sinfo -R)"; fi

# 2. A task that fails: shard 3's folder is blocked by a file, so its task exits non-zero and the
#    afterok merge never runs. Rerun only task 3, then merge.
"$forage" slurm "$work/sweep.toml" --tasks 4 --cpus-per-task 1 --out "$work/retry" > /dev/null
mkdir -p "$work/retry/slurm/shards"
echo "not a folder" > "$work/retry/slurm/shards/3"
array_id=$(sbatch --parsable "$work/retry/slurm/array.sbatch")
merge_id=$(sbatch --parsable --dependency=afterok:"$array_id" "$work/retry/slurm/merge.sbatch")
wait_jobs "$array_id" || true
if task_states "$array_id" | grep -q '^3 FAILED'; then pass "task 3 failed as arranged"; else fail "task 3 did not fail: $(task_states "$array_id" | tr '\n' ' ')"; fi
scancel "$merge_id" 2>/dev/null || true
if "$forage" merge "$work/retry" "$work/retry/slurm/shards/"{1,2,4} 2> "$work/merge-err.txt"; then
  fail "merge without shard 3 should fail"
elif grep -q "shard-3.log\|missing" "$work/merge-err.txt"; then
  pass "merge names what is missing: $(head -c 300 "$work/merge-err.txt" | tr '\n' ' ')"
else
  fail "merge error does not name the missing shard: $(cat "$work/merge-err.txt")"
fi
rm "$work/retry/slurm/shards/3"
rerun_id=$(sbatch --parsable --array=3 "$work/retry/slurm/array.sbatch")
wait_jobs "$rerun_id"
if task_states "$rerun_id" | grep -q '^3 COMPLETED'; then pass "rerun of task 3 completed"; else fail "rerun: $(task_states "$rerun_id" | tr '\n' ' ')"; fi
"$forage" merge "$work/retry" "$work/retry/slurm/shards/"* > /dev/null
if same_outputs "$work/local" "$work/retry"; then pass "after the rerun, the merge equals the local run byte for byte"; else fail "merge after rerun differs"; fi
if node_idle; then pass "the node is idle at the end"; else fail "node not idle at the end: $(sinfo -R)"; fi

echo "timings: local ${local_s} ms, through Slurm ${slurm_s} ms"
echo "slurm: $passed passed, $failed failed"
[ "$failed" = 0 ]
