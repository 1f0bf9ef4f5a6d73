#!/usr/bin/env bash
# The default job: the paper's showcase case (ball released at rest at x = 0, z = 1.56 m;
# target x = 1.0 m, z = 0). Writes runs/default/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/default
mkdir -p "$out"
./build/bbq plan --ball 0,1.56 --target 1.0,0 | tee "$out/plan.json"
echo "wrote $out/plan.json"
