#!/usr/bin/env bash
# The whole test suite: install what is missing, build Release and Debug+ASan/UBSan, run ctest on both.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh Release
echo "== ctest (Release)"
(cd build && ctest --output-on-failure -j 2)
bash scripts/build.sh Debug-san
# Under Debug+ASan a plan takes ~0.4-0.7 s instead of ~2 ms, so in the episodes that run the
# planner in (honest) simulated time the plan arrives after the jump start and the robot rightly
# holds. Those real-time-dependent tests run in the Release build above; here everything else.
realtime='^(PhaseMachine\.|(TableI/)?ClosedLoop\.|ControlNoAlloc\.WholeEpisode)'
echo "== ctest (Debug, ASan+UBSan; real-time-dependent episodes only in Release)"
(cd build-san && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   ctest --output-on-failure -j 2 -LE slow -E "$realtime")
