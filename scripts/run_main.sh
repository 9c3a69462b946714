#!/usr/bin/env bash
# Fresh machine: install, build, run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/rotoropt modes cases/generic.toml
./build/rotoropt analyze cases/generic.toml
./build/rotoropt sensitivity cases/boxbeam.toml --method direct
