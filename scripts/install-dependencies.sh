#!/usr/bin/env bash
# Installs everything flowarrest needs on Debian 12, from Debian's packages only.
# Used by the README's quick start and by CI (.ci/run).
set -euo pipefail

packages=(
  build-essential cmake clang-format
  clang-16 libomp-16-dev
  libclang-rt-16-dev
  libeigen3-dev libfmt-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  openmpi-bin libopenmpi-dev
  lammps
  python3-numpy python3-matplotlib python3-scipy python3-pandas python3-statsmodels
)

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update
$sudo apt-get install -y --no-install-recommends "${packages[@]}"
