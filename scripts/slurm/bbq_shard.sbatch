#!/usr/bin/env bash
# One array task of a sharded batch (submitted by scripts/slurm/submit.sh, one task per shard):
#   sbatch --array=1-N bbq_shard.sbatch BBQ CASES OUT N JOBS [CONFIG]
# runs shard K = SLURM_ARRAY_TASK_ID of N:
#   BBQ batch --cases CASES --out OUT/shard-K --shard K/N --jobs JOBS [--config CONFIG]
# Case i (0-based, file order) belongs to shard (i mod N) + 1 (bbq batch --shard).
# Exit status: 0 when the batch ran, also when some of its cases did not succeed (bbq batch's
# exit 1: those are results, recorded in OUT/shard-K/results.csv, and the merge must still
# run); bbq's own status (2 usage, 3 I/O, 4 internal) or a crash otherwise, so that the
# merge job (afterok on the array) is not started over an incomplete shard. A re-submitted
# array resumes: bbq batch skips the cases a shard already finished.
set -euo pipefail
if [ $# -lt 5 ] || [ $# -gt 6 ]; then
  echo "bbq_shard.sbatch: usage: bbq_shard.sbatch BBQ CASES OUT N JOBS [CONFIG]" >&2
  exit 2
fi
bbq=$1 cases=$2 out=$3 n=$4 jobs=$5
k=${SLURM_ARRAY_TASK_ID:-}
if ! [[ $k =~ ^[1-9][0-9]*$ && $n =~ ^[1-9][0-9]*$ ]] || [ "$k" -gt "$n" ]; then
  echo "bbq_shard.sbatch: SLURM_ARRAY_TASK_ID '$k' is not a shard in 1..'$n' (submit with --array=1-N)" >&2
  exit 2
fi
args=(batch --cases "$cases" --out "$out/shard-$k" --shard "$k/$n" --jobs "$jobs")
[ $# -eq 6 ] && args+=(--config "$6")
echo "bbq_shard: job ${SLURM_ARRAY_JOB_ID:-?}_$k on $(hostname): shard $k/$n, $jobs job(s) -> $out/shard-$k"
rc=0
"$bbq" "${args[@]}" || rc=$?
case "$rc" in
  0) echo "bbq_shard: shard $k/$n done, every case succeeded" ;;
  1) echo "bbq_shard: shard $k/$n done; some cases did not succeed (see $out/shard-$k/results.csv)"
     rc=0 ;;
  *) echo "bbq_shard: shard $k/$n FAILED: bbq batch exited with status $rc" >&2 ;;
esac
exit "$rc"
