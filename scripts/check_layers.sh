#!/usr/bin/env bash
# Fails on an include that points up the layers of src/bbq (README "What it is"):
#   model <- plan, qp, estimate <- control <- io <- sim <- system   (plan, qp, estimate: each on
#   model only; sim/ is the MuJoCo simulation, system/ the configuration and the assembly)
# A folder may include its own headers and those of the folders below it.
set -euo pipefail
cd "$(dirname "$0")/.."
declare -A allowed=(
  [model]="model"
  [estimate]="estimate model"
  [plan]="plan model"
  [qp]="qp model"
  [control]="control estimate plan qp model"
  [io]="io control estimate plan qp model"
  [sim]="sim io control estimate plan qp model"
  [system]="system sim io control estimate plan qp model"
)
bad=0
for dir in "${!allowed[@]}"; do
  while IFS= read -r line; do
    file=${line%%:*}
    target=$(sed -E 's|.*#include "bbq/([a-z]+)/.*|\1|' <<<"$line")
    if [[ " ${allowed[$dir]} " != *" $target "* ]]; then
      echo "check_layers: $file includes bbq/$target/ (src/bbq/$dir may include: ${allowed[$dir]})" >&2
      bad=1
    fi
  done < <(grep -Hn '#include "bbq/' "src/bbq/$dir"/*.h "src/bbq/$dir"/*.cc 2>/dev/null || true)
done
[ "$bad" = 0 ] && echo "check_layers: every include in src/bbq points down"
exit "$bad"
