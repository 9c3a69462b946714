#!/usr/bin/env bash
# Install what rotoropt needs on a fresh Debian 12 machine (run as root). Idempotent.
set -euo pipefail
PACKAGES=(build-essential cmake pkg-config clang-format
  libeigen3-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libnlopt-cxx-dev coinor-libipopt-dev libsqlite3-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev python3-pybind11 python3-matplotlib python3-numpy python3-scipy python3-pytest
  python3-distributed
  chromium fonts-dejavu-core
  valgrind clang libfuzzer-14-dev
  liblapacke-dev libopenblas-serial-dev libspectra-dev)  # bench only: the eigen-solution candidates
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
