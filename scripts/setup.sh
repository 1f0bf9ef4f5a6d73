#!/usr/bin/env bash
# Installs the Debian 12 packages bbq needs (only those missing). Run as root.
set -euo pipefail
pkgs=(build-essential cmake pkg-config git
      libeigen3-dev coinor-libipopt-dev libmujoco-dev libqhull-dev libosmesa6-dev
      libopencv-dev    # sim/camera_render (ball.sensor: camera_render): core, imgproc
      libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev
      ffmpeg gnuplot-nox
      slurm-wlm munge  # the single-node Slurm of tests/slurm (ctest -L slurm)
      chromium)        # headless, renders the report in tests/report (ctest -L report)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi
