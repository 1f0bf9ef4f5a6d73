#!/usr/bin/env bash
# Submits a sharded `bbq batch` to Slurm: a job array with one task per shard
# (scripts/slurm/bbq_shard.sbatch) and the merge as a job that starts when every task of the
# array ended well (afterok; scripts/slurm/bbq_merge.sbatch). See scripts/slurm/README.md.
#
#   scripts/slurm/submit.sh --cases F --out DIR --shards N [--cpus C] [--partition P]
#       [--time T] [--merge-time T] [--bbq PATH] [--config C] [--sbatch-arg ARG]... [--dry-run]
#
# Writes DIR/shard-K/ (K = 1..N, each a `bbq batch --shard K/N` folder), then DIR/results.csv
# and DIR/summary.json (the merge: the same files as one unsharded run), and the jobs' output
# in DIR/slurm/. Prints the two job ids as `array job: ID` and `merge job: ID`.
# Every value is checked here and handed to sbatch as its own argument (no eval, no shell
# command line is ever composed); paths are made absolute, since the jobs may start elsewhere.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
prog=submit.sh

usage() {
  cat <<EOF
usage: scripts/slurm/submit.sh --cases F --out DIR --shards N [options]
  --cases F        case file (bbq batch --cases)
  --out DIR        output folder (created if missing; its parent must exist)
  --shards N       number of shards = array tasks (a positive integer)
  --cpus C         CPUs per array task, also the batch's --jobs (default 1)
  --partition P    Slurm partition (default: the cluster's default partition)
  --time T         time limit of each array task (Slurm format: M, M:S, H:M:S, D-H, D-H:M,
                   D-H:M:S; default: the partition's)
  --merge-time T   time limit of the merge job (default 10 minutes)
  --bbq PATH       the bbq binary (default: build/bbq of this repository)
  --config C       YAML file given to every shard (bbq batch --config)
  --sbatch-arg A   one more sbatch option for both jobs, e.g. --sbatch-arg --account=lab
                   (repeatable; each is one argument)
  --dry-run        print the two sbatch commands instead of submitting them
EOF
}

die() {
  echo "$prog: $*" >&2
  exit 2
}

cases="" out="" shards="" cpus=1 partition="" time_limit="" merge_time=10
bbq="$here/../../build/bbq" config="" dry_run=0
extra=()
while [ $# -gt 0 ]; do
  opt=$1
  case "$opt" in
    -h | --help) usage; exit 0 ;;
    --dry-run) dry_run=1; shift; continue ;;
    --cases | --out | --shards | --cpus | --partition | --time | --merge-time | --bbq | --config | --sbatch-arg)
      [ $# -ge 2 ] || die "$opt needs a value"
      val=$2
      shift 2 ;;
    *) usage >&2; die "unknown argument '$opt'" ;;
  esac
  case "$opt" in
    --cases) cases=$val ;;
    --out) out=$val ;;
    --shards) shards=$val ;;
    --cpus) cpus=$val ;;
    --partition) partition=$val ;;
    --time) time_limit=$val ;;
    --merge-time) merge_time=$val ;;
    --bbq) bbq=$val ;;
    --config) config=$val ;;
    --sbatch-arg) extra+=("$val") ;;
  esac
done

# A positive integer of at most 7 digits (Slurm's MaxArraySize is far below 10^7).
positive_int() { [[ $1 =~ ^[1-9][0-9]{0,6}$ ]]; }
# Slurm's time formats: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
# days-hours:minutes, days-hours:minutes:seconds.
slurm_time() { [[ $1 =~ ^([0-9]+|[0-9]+:[0-9]+|[0-9]+:[0-9]+:[0-9]+|[0-9]+-[0-9]+(:[0-9]+){0,2})$ ]]; }

[ -n "$cases" ] || die "--cases is required"
[ -n "$out" ] || die "--out is required"
[ -n "$shards" ] || die "--shards is required"
positive_int "$shards" || die "--shards '$shards' is invalid; allowed: a positive integer"
positive_int "$cpus" || die "--cpus '$cpus' is invalid; allowed: a positive integer"
[ -z "$time_limit" ] || slurm_time "$time_limit" ||
  die "--time '$time_limit' is invalid; allowed: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S"
slurm_time "$merge_time" ||
  die "--merge-time '$merge_time' is invalid; allowed: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S"
[ -z "$partition" ] || [[ $partition =~ ^[A-Za-z0-9_.-]+(,[A-Za-z0-9_.-]+)*$ ]] ||
  die "--partition '$partition' is invalid; allowed: names of letters, digits, '_', '.', '-' (comma-separated)"
for a in ${extra[@]+"${extra[@]}"}; do
  [[ $a == --?* ]] || die "--sbatch-arg '$a' is invalid; allowed: one sbatch option starting with --"
done

[ -f "$cases" ] && [ -r "$cases" ] || die "--cases '$cases': no such readable file"
[ -z "$config" ] || { [ -f "$config" ] && [ -r "$config" ]; } || die "--config '$config': no such readable file"
[ -f "$bbq" ] && [ -x "$bbq" ] || die "--bbq '$bbq': no such executable file (build it: bash scripts/build.sh Release)"
if [ -e "$out" ]; then
  [ -d "$out" ] || die "--out '$out' exists and is not a folder"
else
  [ -d "$(dirname "$out")" ] || die "--out '$out': its parent folder does not exist"
fi
command -v sbatch > /dev/null || [ "$dry_run" = 1 ] || die "sbatch not found (is this a Slurm login node?)"

cases=$(realpath "$cases")
out=$(realpath "$out")
bbq=$(realpath "$bbq")
[ -z "$config" ] || config=$(realpath "$config")

array_args=(--parsable --job-name=bbq-shard --array="1-$shards" --cpus-per-task="$cpus"
            --ntasks=1 --nodes=1 --output="$out/slurm/shard-%a.out")
merge_args=(--parsable --job-name=bbq-merge --cpus-per-task=1 --ntasks=1 --nodes=1
            --time="$merge_time" --output="$out/slurm/merge.out" --kill-on-invalid-dep=yes)
[ -z "$partition" ] || { array_args+=(--partition="$partition"); merge_args+=(--partition="$partition"); }
[ -z "$time_limit" ] || array_args+=(--time="$time_limit")
array_args+=(${extra[@]+"${extra[@]}"})
merge_args+=(${extra[@]+"${extra[@]}"})
shard_cmd=("$here/bbq_shard.sbatch" "$bbq" "$cases" "$out" "$shards" "$cpus")
[ -z "$config" ] || shard_cmd+=("$config")
merge_cmd=("$here/bbq_merge.sbatch" "$bbq" "$out" "$shards")

if [ "$dry_run" = 1 ]; then
  printf '%q ' sbatch "${array_args[@]}" "${shard_cmd[@]}"; echo
  printf '%q ' sbatch "${merge_args[@]}" --dependency=afterok:ARRAY_ID "${merge_cmd[@]}"; echo
  exit 0
fi

mkdir -p "$out/slurm"  # sbatch does not create the folder of --output
# --parsable prints "jobid" or "jobid;cluster".
array_id=$(sbatch "${array_args[@]}" "${shard_cmd[@]}")
array_id=${array_id%%;*}
[[ $array_id =~ ^[0-9]+$ ]] || { echo "$prog: sbatch returned no job id for the array: '$array_id'" >&2; exit 3; }
echo "array job: $array_id"
merge_id=$(sbatch "${merge_args[@]}" --dependency="afterok:$array_id" "${merge_cmd[@]}")
merge_id=${merge_id%%;*}
[[ $merge_id =~ ^[0-9]+$ ]] || { echo "$prog: sbatch returned no job id for the merge: '$merge_id'" >&2; exit 3; }
echo "merge job: $merge_id"
echo "$prog: $shards shards of $cases -> $out (job output in $out/slurm/)"
