#!/usr/bin/env bash
# The main job: install what is missing, build (Release), run the default episode.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh Release
exec bash scripts/default_job.sh
