#!/usr/bin/env bash
# The Slurm scale-out end to end (issue #12 §3), on a real single-node Slurm brought up here
# (tests/slurm/cluster.sh) and removed afterwards, also on failure:
#   1. the cluster runs a job array: 4 tasks, each a `bbq plan` of its own target;
#   2. scripts/slurm/submit.sh submits 8 cases (7 of Table I and one far target no jump can
#      reach, so a shard's batch exits 1: a failed case is a result, the merge must still run)
#      as an array of 4 shards and the merge (afterok); the merged results.csv and
#      summary.json must equal, byte for byte, those of one unsharded `bbq batch` of the same
#      cases (run here beside the cluster), and every shard must hold exactly its cases (case
#      i in shard (i mod 4) + 1);
#   3. a shard that cannot run (its folder is taken by a file: bbq's I/O error) fails its
#      array task, and Slurm cancels the merge instead of merging an incomplete set.
# The episodes use a fixed planning latency (control.phases.planning_latency: fixed), so they
# do not depend on how busy the machine is.
#
#   tests/slurm/slurm_array_test.sh BBQ     (ctest: `ctest -L slurm`; as root)
# Exit 0 pass, 1 fail (with the daemons' logs and the jobs' output), 77 skipped (not root).
# BBQ_SLURM_TEST_KEEP=1 keeps the temporary folder (printed) for a look after the run.
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: tests/slurm/slurm_array_test.sh BBQ" >&2
  exit 2
fi
if [ "$(id -u)" != 0 ]; then
  echo "SKIP: the Slurm test starts munged, slurmctld and slurmd as root; run it as root (CI does)"
  exit 77
fi
bbq=$(realpath "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
[ -x "$bbq" ] || { echo "FAIL: no bbq binary at $bbq"; exit 1; }
# shellcheck source=tests/slurm/cluster.sh
source "$src/tests/slurm/cluster.sh"

shards=4
ncases=8
# One deadline for all the waits, well inside ctest's TIMEOUT (600 s), which kills without a
# chance to clean up.
deadline=$((SECONDS + ${BBQ_SLURM_TEST_WAIT_S:-420}))
left() { echo $((deadline > SECONDS ? deadline - SECONDS : 0)); }
tmp=$(mktemp -d /tmp/bbq-slurm-test.XXXXXX)
chmod 755 "$tmp"  # munged's socket folder must be reachable by all

cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  cluster_down || true
  [ -z "${unsharded_pid:-}" ] || { kill -TERM "$unsharded_pid" 2> /dev/null || true; wait "$unsharded_pid" 2> /dev/null || true; }
  if [ "${BBQ_SLURM_TEST_KEEP:-0}" = 1 ]; then
    echo "kept $tmp"
  else
    rm -rf "$tmp"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Prints every job output file under the folders given, then the cluster's logs; exits 1.
fail() {
  echo "FAIL: $1"
  shift
  local d f
  for d in "$@"; do
    for f in "$d"/*.out "$d"/*.log; do
      [ -f "$f" ] || continue
      echo "---- $f"
      tail -n 60 "$f"
    done
  done
  cluster_dump
  exit 1
}

cluster_up "$tmp/cluster" 2>&1 || fail "the single-node Slurm did not come up" "$tmp/cluster/log"

# ---- 1. a job array of `bbq plan`
mkdir -p "$tmp/plan"
cat > "$tmp/plan/task.sh" << 'EOF'
#!/usr/bin/env bash
# Array task K: plan the showcase release to the K-th target.
set -euo pipefail
targets=(0.5 0.75 1.0 1.25)
k=$SLURM_ARRAY_TASK_ID
"$1" plan --ball 0,1.56 --target "${targets[k - 1]}" --quiet > "$2/plan-$k.json"
echo "task $k on $(hostname -s): planned target ${targets[k - 1]}"
EOF
plan_id=$(sbatch --parsable --array=1-4 --cpus-per-task=1 --output="$tmp/plan/task-%a.out" \
  "$tmp/plan/task.sh" "$bbq" "$tmp/plan")
plan_id=${plan_id%%;*}
cluster_wait_job "$plan_id" "$(left)" ||
  fail "the bbq plan array $plan_id did not complete: $CLUSTER_JOB_STATES" "$tmp/plan"
for k in 1 2 3 4; do
  grep -q '"status": *"solved"' "$tmp/plan/plan-$k.json" ||
    fail "array task $k: its plan is not solved ($tmp/plan/plan-$k.json)" "$tmp/plan"
done
echo "ok: the cluster ran a 4-task array of bbq plan (${SECONDS} s since the start)"

# ---- 2. a sharded batch and its merge, against one unsharded batch
cases=$tmp/cases.csv
{
  grep -v '^#' "$src/config/cases/paper_table1.csv" | head -n 6
  echo "far_10m,0,1.56,10,0,0"  # case 5 (0-based): shard 2; refused as infeasible
  grep -v '^#' "$src/config/cases/paper_table1.csv" | sed -n 7,8p
} > "$cases"
printf 'control:\n  phases:\n    planning_latency: "fixed"\n' > "$tmp/test.yaml"
mapfile -t ids < <(tail -n +2 "$cases" | cut -d, -f1)
[ "${#ids[@]}" = "$ncases" ] || fail "the case file has ${#ids[@]} cases, not $ncases"

# The unsharded reference runs beside the cluster (the node has the machine's CPUs; the total
# work is the same). bbq batch exits 1 when a case did not succeed: a result, not an error.
"$bbq" batch --cases "$cases" --out "$tmp/unsharded" --jobs 1 --config "$tmp/test.yaml" \
  > "$tmp/unsharded.log" 2>&1 &
unsharded_pid=$!

mkdir -p "$tmp/sharded"
submit_out=$(bash "$src/scripts/slurm/submit.sh" --cases "$cases" --out "$tmp/sharded" \
  --shards "$shards" --cpus 1 --partition "$CLUSTER_PARTITION" --time 10 --merge-time 5 \
  --bbq "$bbq" --config "$tmp/test.yaml" 2>&1) ||
  fail "scripts/slurm/submit.sh failed: $submit_out"
echo "$submit_out"
array_id=$(sed -n 's/^array job: \([0-9]*\)$/\1/p' <<< "$submit_out")
merge_id=$(sed -n 's/^merge job: \([0-9]*\)$/\1/p' <<< "$submit_out")
[ -n "$array_id" ] && [ -n "$merge_id" ] || fail "submit.sh printed no job ids: $submit_out"

# Stage 3, queued behind stage 2: shard 2's output folder is a file.
mkdir -p "$tmp/broken"
: > "$tmp/broken/shard-2"
broken_out=$(bash "$src/scripts/slurm/submit.sh" --cases "$cases" --out "$tmp/broken" \
  --shards "$shards" --cpus 1 --partition "$CLUSTER_PARTITION" --time 10 --merge-time 5 \
  --bbq "$bbq" --config "$tmp/test.yaml" 2>&1) ||
  fail "scripts/slurm/submit.sh failed: $broken_out"
broken_array=$(sed -n 's/^array job: \([0-9]*\)$/\1/p' <<< "$broken_out")
broken_merge=$(sed -n 's/^merge job: \([0-9]*\)$/\1/p' <<< "$broken_out")
[ -n "$broken_array" ] && [ -n "$broken_merge" ] || fail "submit.sh printed no job ids: $broken_out"

if ! cluster_wait_job "$merge_id" "$(left)"; then
  merge_states=$CLUSTER_JOB_STATES
  cluster_wait_job "$array_id" 0 || true
  fail "the merge job $merge_id did not complete (${merge_states:-no state}); shard array $array_id: $(tr '\n' ' ' <<< "$CLUSTER_JOB_STATES")" \
    "$tmp/sharded/slurm"
fi
cluster_wait_job "$array_id" 10 ||
  fail "shard array $array_id: not every task completed: $(tr '\n' ' ' <<< "$CLUSTER_JOB_STATES")" "$tmp/sharded/slurm"
[ "$(wc -l <<< "$CLUSTER_JOB_STATES")" = "$shards" ] ||
  fail "shard array $array_id ran $(wc -l <<< "$CLUSTER_JOB_STATES") tasks, not $shards: $CLUSTER_JOB_STATES"

cluster_poll "$(left)" cluster_pid_gone "$unsharded_pid" ||
  fail "the unsharded bbq batch did not end in time" "$tmp"
urc=0
wait "$unsharded_pid" || urc=$?
unsharded_pid=""
[ "$urc" = 1 ] || fail "the unsharded bbq batch exited with status $urc, expected 1 (case far_10m fails)" "$tmp"
grep -q '"success": 7,' "$tmp/unsharded/summary.json" ||
  fail "the unsharded summary.json does not count 7 successes of 8" "$tmp"

# Every shard holds exactly its cases, in file order: case i in shard (i mod N) + 1, and is
# left whole by the merge into its parent folder.
for ((k = 1; k <= shards; k++)); do
  want=()
  for ((i = k - 1; i < ncases; i += shards)); do want+=("${ids[i]}"); done
  [ -f "$tmp/sharded/shard-$k/results.csv" ] || fail "shard $k wrote no results.csv" "$tmp/sharded/slurm"
  got=$(tail -n +2 "$tmp/sharded/shard-$k/results.csv" | cut -d, -f1 | tr '\n' ' ')
  [ "$got" = "${want[*]} " ] || fail "shard $k holds cases '$got', expected '${want[*]} '" "$tmp/sharded/slurm"
  [ -s "$tmp/sharded/shard-$k/summary.json" ] ||
    fail "shard $k has no summary.json after the merge" "$tmp/sharded/slurm"
  grep -q "^bbq_shard: job ${array_id}_$k " "$tmp/sharded/slurm/shard-$k.out" ||
    fail "no output of array task ${array_id}_$k" "$tmp/sharded/slurm"
done

# far_10m made shard 2's batch and the merge exit 1, which the job scripts count as done.
grep -q "^bbq_shard: shard 2/$shards done; some cases did not succeed" "$tmp/sharded/slurm/shard-2.out" ||
  fail "shard 2 (with far_10m) does not report a failed case" "$tmp/sharded/slurm"
grep -q "some cases did not succeed" "$tmp/sharded/slurm/merge.out" ||
  fail "the merge does not report a failed case" "$tmp/sharded/slurm"
got=$(tail -n +2 "$tmp/unsharded/results.csv" | cut -d, -f1 | tr '\n' ' ')
[ "$got" = "${ids[*]} " ] || fail "the unsharded results.csv holds '$got', expected '${ids[*]} '" "$tmp"
for f in results.csv summary.json; do
  [ -s "$tmp/sharded/$f" ] || fail "the merge wrote no $f" "$tmp/sharded/slurm"
  if ! cmp "$tmp/unsharded/$f" "$tmp/sharded/$f"; then
    diff "$tmp/unsharded/$f" "$tmp/sharded/$f" | head -n 40 || true
    fail "the merged $f differs from the unsharded run's" "$tmp/sharded/slurm"
  fi
done
echo "ok: $shards shards on Slurm, merged: results.csv and summary.json equal the unsharded run's ($ncases cases; ${SECONDS} s)"

# ---- 3. a shard that fails: its task FAILED, the others COMPLETED, the merge cancelled
cluster_wait_job "$broken_array" "$(left)" && fail "array $broken_array completed with shard 2's folder taken by a file" "$tmp/broken/slurm"
[ "$(sort <<< "$CLUSTER_JOB_STATES" | tr '\n' ' ')" = "${broken_array}_1 COMPLETED ${broken_array}_2 FAILED ${broken_array}_3 COMPLETED ${broken_array}_4 COMPLETED " ] ||
  fail "array $broken_array: expected only task 2 FAILED: $(tr '\n' ' ' <<< "$CLUSTER_JOB_STATES")" "$tmp/broken/slurm"
cluster_wait_job "$broken_merge" "$(left)" && fail "the merge $broken_merge ran over a failed shard" "$tmp/broken/slurm"
[ "$CLUSTER_JOB_STATES" = "$broken_merge CANCELLED" ] ||
  fail "the merge $broken_merge: expected CANCELLED, got: $CLUSTER_JOB_STATES" "$tmp/broken/slurm"
[ ! -e "$tmp/broken/results.csv" ] || fail "a results.csv was merged over a failed shard" "$tmp/broken/slurm"
grep -q "FAILED: bbq batch exited with status 3" "$tmp/broken/slurm/shard-2.out" ||
  fail "shard 2's output does not report bbq's I/O error (status 3)" "$tmp/broken/slurm"
echo "ok: a shard that cannot run fails its task and Slurm cancels the merge (${SECONDS} s)"
