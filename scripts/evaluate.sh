#!/usr/bin/env bash
# Produces an evaluation folder and its report (issue #12 §4):
#   scripts/evaluate.sh OUT [--quick] [--cases MC.csv] [--config MC.yaml] [--jobs N]
#                      [--bbq PATH]
# OUT/planner   bbq bench planner (the paper's 10^4 grid, both solvers)
# OUT/table1    bbq batch of config/cases/paper_table1.csv (the paper's Table I)
# OUT/episode   bbq sim of the paper's Figs. 6-7 case (ball at (0, 1.56) m, target 2.5 m), video
# OUT/grid      bbq batch of `bbq cases grid --same-seed` (the paper's 10^4 grid, 8 ms latency,
#               the nominal model) with a config of sim.start: "saved" (OUT/cases/grid.yaml;
#               one seed, so every episode starts from the same saved stand-up): the closed
#               loop over the grid
# OUT/mc        bbq batch of MC.csv with MC.yaml (default: config/cases/random40.csv, the
#               default config): the Monte Carlo
# OUT/report.html  bbq report OUT
# --quick: a small version (a 2^4 planner grid, a 2^4 closed-loop grid, 2 Table I cases, the
# first 3 Monte-Carlo cases), every run with the fixed planning latency (the same in any build),
# used by the report's browser test (tests/report). A run that "ran but did not succeed"
# (exit 1: a failed episode) goes on; a usage or I/O error (exit >= 2) stops the script.
# The bbq binary: --bbq PATH, else $BBQ, else build/bbq of this checkout. A re-run into OUT
# resumes its batches (bbq batch is resumable; a changed config is refused there: use a new OUT).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bbq=${BBQ:-$root/build/bbq}
usage() {
  echo "usage: scripts/evaluate.sh OUT [--quick] [--cases MC.csv] [--config MC.yaml] [--jobs N]" \
       "[--bbq PATH]" >&2
  exit 2
}
[ $# -ge 1 ] || usage
out=$1; shift
quick=0; mc_cases=$root/config/cases/random40.csv; mc_config=; jobs=1
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --cases) [ $# -ge 2 ] || usage; mc_cases=$2; shift 2 ;;
    --config) [ $# -ge 2 ] || usage; mc_config=$2; shift 2 ;;
    --jobs) [ $# -ge 2 ] || usage; jobs=$2; shift 2 ;;
    --bbq) [ $# -ge 2 ] || usage; bbq=$2; shift 2 ;;
    *) usage ;;
  esac
done
[ -x "$bbq" ] || { echo "evaluate.sh: no bbq binary at $bbq (build first, or set BBQ)" >&2; exit 3; }
[ -f "$mc_cases" ] || { echo "evaluate.sh: no case file $mc_cases" >&2; exit 2; }
mkdir -p "$out"

# Runs bbq; exit 1 (ran, some episode failed) is a result, anything above is an error.
run() {
  echo "evaluate.sh: bbq $*" >&2
  local rc=0
  "$bbq" "$@" || rc=$?
  if [ $rc -gt 1 ]; then echo "evaluate.sh: bbq $1 failed (exit $rc)" >&2; exit $rc; fi
}

# The first N case rows of a case file (comment lines and the header kept), into OUT/cases/.
head_cases() {
  local src=$1 n=$2 dst=$3
  mkdir -p "$(dirname "$dst")"
  awk -v n="$n" '/^#/ || !h { print; if (!/^#/) h = 1; next } k < n { print; k++ }' "$src" > "$dst"
}

t1_cases=$root/config/cases/paper_table1.csv
grid_args=(cases grid --same-seed --out "$out/cases/grid.csv")
mkdir -p "$out/cases"
# --quick: every run with the fixed planning latency (the plan acts 80 ms after the release, as
# a measured solve under the budget does), so the small evaluation is the same in any build,
# however slow (a sanitizer build's measured solve would make its plans late).
quick_yaml=
latency_yaml=()  # the YAML lines of the fixed planning latency (--quick)
if [ $quick = 1 ]; then
  quick_yaml=$out/cases/quick.yaml
  latency_yaml=('control:' '  phases:' '    planning_latency: "fixed"')
  printf '%s\n' '# scripts/evaluate.sh --quick: results independent of the build speed.' \
    "${latency_yaml[@]}" > "$quick_yaml"
  [ -n "$mc_config" ] || mc_config=$quick_yaml
fi
quick_args=()
[ -n "$quick_yaml" ] && quick_args=(--config "$quick_yaml")
if [ $quick = 1 ]; then
  head_cases "$t1_cases" 2 "$out/cases/table1_quick.csv"; t1_cases=$out/cases/table1_quick.csv
  head_cases "$mc_cases" 3 "$out/cases/mc_quick.csv"; mc_cases=$out/cases/mc_quick.csv
  grid_args+=(--per-axis 2)
  run bench planner --per-axis 2 --out "$out/planner"
else
  run bench planner --solver both --out "$out/planner"
fi
run sim --ball 0,1.56 --target 2.5 --video --out "$out/episode" "${quick_args[@]}"
run batch --cases "$t1_cases" --out "$out/table1" --jobs "$jobs" "${quick_args[@]}"
# The closed loop over the grid: one seed for all, so they share the saved start.
printf '%s\n' '# The closed loop over the grid (scripts/evaluate.sh): every episode from the saved start.' \
  'sim:' '  start: "saved"' "${latency_yaml[@]}" > "$out/cases/grid.yaml"
run "${grid_args[@]}"
run batch --cases "$out/cases/grid.csv" --config "$out/cases/grid.yaml" --out "$out/grid" \
  --jobs "$jobs"
mc_args=(batch --cases "$mc_cases" --out "$out/mc" --jobs "$jobs")
[ -n "$mc_config" ] && mc_args+=(--config "$mc_config")
run "${mc_args[@]}"
run report "$out"
