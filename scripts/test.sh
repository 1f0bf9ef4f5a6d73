#!/usr/bin/env bash
# The whole test suite: install what is missing, build Release and Debug+ASan/UBSan, run ctest on both.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
stage() { echo "== $1 (at $((SECONDS - start)) s)"; }  # where CI's time goes
stage "setup"
bash scripts/setup.sh
bash scripts/check_layers.sh
stage "build (Release)"
bash scripts/build.sh Release
stage "ctest (Release)"
(cd build && ctest --output-on-failure -j 2)
stage "build (Debug, ASan+UBSan)"
bash scripts/build.sh Debug-san
# Every test runs in both builds: tests plan without the production CPU-time budget and the
# closed-loop episodes use a fixed planning latency (tests/sim/episode_test_config.h), so a
# sanitised solve (-O1, still far slower than the ~2 ms of Release) changes nothing they check.
stage "ctest (Debug, ASan+UBSan)"
(cd build-san && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   LSAN_OPTIONS=suppressions="$PWD/../tests/lsan.supp" ctest --output-on-failure -j 2)
stage "done"
