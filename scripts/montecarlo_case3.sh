#!/usr/bin/env bash
# The Monte Carlo of the case-3 optimum (docs/studies.md, "Monte Carlo"): 200 blades as built, 3 % relative
# scatter (one standard deviation) on EIy, EIz and GJ of every element, independent per element, seed 2026,
# on a local Dask cluster (the cores), into OUT (default results/montecarlo-case3). Prints the J spread,
# the fraction of blades violating each constraint and that of the lag-damping margin.
#   bash scripts/montecarlo_case3.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/montecarlo-case3}
rm -rf "$out"
mkdir -p "$out"
cat > "$out/study.toml" <<TOML
case = "$PWD/cases/boxbeam-case3-optimum.toml"
kind = "montecarlo"
samples = 200
seed = 2026
[scatter]
EIy = 0.03
EIz = 0.03
GJ = 0.03
TOML
start=$(date +%s.%N)
PYTHONPATH=build/python /usr/bin/python3 -m rotoropt.study "$out/study.toml" --out "$out/run"
end=$(date +%s.%N)
/usr/bin/python3 - "$out/run/study.json" "$start" "$end" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
print(f"montecarlo_case3: {doc['size']} samples, {doc['ok']} ok, {float(sys.argv[3]) - float(sys.argv[2]):.1f} s")
lag = [c for c in doc["constraints"] if c["function"] == "alpha_1L"]
for c in lag:
    s = doc["spread"]["alpha_1L"]
    print(f"montecarlo_case3: {doc['fractions'][c['name']]:.1%} of the blades violate the lag-damping margin "
          f"({c['name']}: alpha_1L <= {c['bound']}; nominal {doc['nominal']['alpha_1L']:.5f}, built: mean "
          f"{s['mean']:.5f}, std {s['std']:.5f}, 5 % {s['p05']:.5f}, 95 % {s['p95']:.5f})")
PY
