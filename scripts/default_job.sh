#!/usr/bin/env bash
# The default job: one closed-loop episode of the paper's showcase case (ball released at rest
# at x = 0, z = 1.56 m; target x = 1.0 m, z = 0), in MuJoCo with the default config. Prints the
# landing error; writes runs/default/{log.csv, summary.json, trajectory.png, grf.png,
# video.mp4, strip.png} and the plan alone in runs/default/plan.json.
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/default
mkdir -p "$out"
./build/bbq plan --ball 0,1.56 --target 1.0,0 --quiet > "$out/plan.json"
./build/bbq sim --ball 0,1.56 --target 1.0,0 --out "$out" --video
echo "wrote $out/: log.csv summary.json plan.json trajectory.png grf.png video.mp4 strip.png"
