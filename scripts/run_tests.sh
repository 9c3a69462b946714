#!/usr/bin/env bash
# Fresh machine: install, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
# The Python tests (the module, the report and its browser check, the SciPy example), with the system
# interpreter, which has Debian's numpy, SciPy, matplotlib and pytest.
ROTOROPT_BUILD=build /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/python
