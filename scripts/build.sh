#!/usr/bin/env bash
# Configures and builds one build type: scripts/build.sh [Release|Debug-san] (default Release).
# Release goes to build/, the sanitizer build to build-san/.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-Release}
jobs=${BBQ_JOBS:-2}
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
case "$kind" in
  Release)   dir=build;     args=(-DCMAKE_BUILD_TYPE=Release) ;;
  Debug-san) dir=build-san; args=(-DCMAKE_BUILD_TYPE=Debug -DBBQ_SANITIZE=ON) ;;
  *) echo "build.sh: unknown build kind '$kind' (Release | Debug-san)" >&2; exit 2 ;;
esac
mkdir -p "$dir"
cmake -S . -B "$dir" "${args[@]}" -DBBQ_WERROR=$werror > "$dir/cmake-configure.log" 2>&1 || { cat "$dir/cmake-configure.log"; exit 1; }
cmake --build "$dir" -j "$jobs"
