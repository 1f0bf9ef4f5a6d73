#!/usr/bin/env bash
# The whole test suite: install what is missing, build Release and Debug+ASan/UBSan, run ctest on both.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/check_layers.sh
bash scripts/build.sh Release
echo "== ctest (Release)"
(cd build && ctest --output-on-failure -j 2)
bash scripts/build.sh Debug-san
# Every test runs in both builds: tests plan without the production CPU-time budget and the
# closed-loop episodes use a fixed planning latency (tests/sim/episode_test_config.h), so a
# sanitised solve (~0.5 s instead of ~2 ms) changes nothing they check.
echo "== ctest (Debug, ASan+UBSan)"
(cd build-san && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   LSAN_OPTIONS=suppressions="$PWD/../tests/lsan.supp" ctest --output-on-failure -j 2)
