#!/usr/bin/env bash
# Fresh machine: install, build, run the main job: the box-beam case 3 optimization of Lim & Chopra
# (docs/model.md §9; docs/optimization.md), written to results/boxbeam-case3/ (a previous run there is
# replaced), then the optimum re-checked by `analyze`, then its report (figures and page).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
out=results/boxbeam-case3
rm -rf "$out"
./build/rotoropt optimize cases/boxbeam-case3.toml --out "$out"
./build/rotoropt analyze "$out/optimum.toml"
# The run's figures and page (docs/report.md): results/boxbeam-case3/report/index.html.
./build/rotoropt report "$out"
