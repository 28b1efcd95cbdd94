#!/usr/bin/env bash
# Installs every Debian package hemiface needs to build, test and run its demo.
# Idempotent: packages already present are skipped; apt-get runs only when something is missing.
# usage: scripts/setup.sh [EXTRA_PACKAGE ...]   (extra packages, e.g. scripts/fuzz.sh's clang)
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev
  libopencv-dev libopencv-contrib-dev
  libdlib-dev libdlib-data libblas-dev liblapack-dev
  libboost-program-options-dev
  doctest-dev
  nlohmann-json3-dev libssl-dev
  ffmpeg libavformat-dev libavcodec-dev libavutil-dev libswscale-dev
  python-matplotlib-data
  gnuplot-nox
  python3
  libcpp-httplib-dev
  chromium nodejs
  python3-dev pybind11-dev python3-numpy python3-pytest
  help2man man-db
  dpkg-dev file
  slurm-wlm munge
  "$@"
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present" >&2
  exit 0
fi

echo "setup: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done" >&2
