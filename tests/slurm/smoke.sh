#!/usr/bin/env bash
# By hand, on a cluster from `cluster.sh up STATE_DIR` (not run by cargo test):
# a plain job, a 4-task array, a job that depends on the array, and the
# cancellation of a running job, each checked through its output file.
#   tests/slurm/smoke.sh STATE_DIR
set -euo pipefail
[[ $# -eq 1 ]] || { echo "usage: $0 STATE_DIR" >&2; exit 2; }
state=$(cd "$1" && pwd -P)
export SLURM_CONF=$state/slurm.conf
[[ -e $SLURM_CONF ]] || { echo "no $SLURM_CONF: run cluster.sh up $1 first" >&2; exit 1; }
out=$state/smoke
rm -rf "$out"
mkdir -p "$out"
start=$SECONDS

fail() {
    echo "smoke.sh: $*" >&2
    squeue >&2 || true
    exit 1
}

hi=$(sbatch --parsable -o "$out/hi-%j.out" --wrap 'echo hi')
# shellcheck disable=SC2016 # expanded by the job, not here
arr=$(sbatch --parsable --array=0-3 --cpus-per-task=1 -o "$out/arr-%A_%a.out" \
    --wrap 'echo $SLURM_ARRAY_TASK_ID $SLURM_ARRAY_TASK_COUNT $SLURM_CPUS_PER_TASK; date +%s.%N')
dep=$(sbatch --parsable --dependency="afterany:$arr" -o "$out/dep-%j.out" --wrap 'date +%s.%N')
slp=$(sbatch --parsable -o "$out/sleep-%j.out" --wrap 'sleep 30')
echo "jobs: hi=$hi array=$arr dependent=$dep sleep=$slp"

# Cancel the sleeper once it runs.
for ((i = 0; i < 120; i++)); do
    [[ $(squeue -h -j "$slp" -o %t 2>/dev/null) == R ]] && break
    sleep 0.5
done
[[ $(squeue -h -j "$slp" -o %t) == R ]] || fail "job $slp never ran"
scancel "$slp"

# Wait for the queue to empty.
for ((i = 0; i < 120; i++)); do
    [[ -z $(squeue -h) ]] && break
    sleep 0.5
done
[[ -z $(squeue -h) ]] || fail "jobs still queued after 60 s"

[[ $(cat "$out/hi-$hi.out") == hi ]] || fail "plain job: $(cat "$out/hi-$hi.out")"
last=0
for t in 0 1 2 3; do
    f=$out/arr-${arr}_$t.out
    [[ $(head -n 1 "$f") == "$t 4 1" ]] || fail "array task $t: $(cat "$f")"
    end=$(tail -n 1 "$f")
    last=$(awk -v a="$last" -v b="$end" 'BEGIN { print (b > a ? b : a) }')
done
dep_at=$(cat "$out/dep-$dep.out")
awk -v d="$dep_at" -v l="$last" 'BEGIN { exit !(d > l) }' || fail "dependent job ran at $dep_at, before the array's last task ($last)"
grep -q "CANCELLED" "$out/sleep-$slp.out" || fail "job $slp not cancelled: $(cat "$out/sleep-$slp.out")"
echo "smoke: all 4 checks passed in $((SECONDS - start)) s"
