#!/usr/bin/env bash
# The merge of a sharded batch (submitted by scripts/slurm/submit.sh as a job that depends on
# the whole array, afterok):
#   sbatch --dependency=afterok:ARRAY_ID bbq_merge.sbatch BBQ OUT N
# runs  BBQ merge --out OUT OUT/shard-1 ... OUT/shard-N,  which writes OUT/results.csv and
# OUT/summary.json, the same files as one unsharded `bbq batch` of the case set. The shard
# folders are named one by one (not OUT/shard-*), so a stale shard of an earlier run with
# more shards is never merged in.
# Exit status: 0 when the merge was written (also when some cases did not succeed: bbq's
# exit 1, see OUT/summary.json), bbq's own status otherwise.
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "bbq_merge.sbatch: usage: bbq_merge.sbatch BBQ OUT N" >&2
  exit 2
fi
bbq=$1 out=$2 n=$3
if ! [[ $n =~ ^[1-9][0-9]*$ ]]; then
  echo "bbq_merge.sbatch: N '$n' is not a positive integer" >&2
  exit 2
fi
shards=()
for ((k = 1; k <= n; k++)); do shards+=("$out/shard-$k"); done
echo "bbq_merge: job ${SLURM_JOB_ID:-?} on $(hostname): merging $n shards -> $out"
rc=0
"$bbq" merge --out "$out" "${shards[@]}" || rc=$?
case "$rc" in
  0) echo "bbq_merge: wrote $out/results.csv and $out/summary.json; every case succeeded" ;;
  1) echo "bbq_merge: wrote $out/results.csv and $out/summary.json; some cases did not succeed"
     rc=0 ;;
  *) echo "bbq_merge: FAILED: bbq merge exited with status $rc" >&2 ;;
esac
exit "$rc"
