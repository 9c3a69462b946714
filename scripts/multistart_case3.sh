#!/usr/bin/env bash
# The 16-start multi-start of box-beam case 3 (docs/studies.md, "Multi-start"): the case's [optimization]
# problem (SLSQP, 30 variables) from 16 Latin-hypercube starts (seed 2026) on the local cluster (one
# worker per core), against the single run from the initial design (`rotoropt optimize`), and a table of
# each start's J/J0, status and iterations.
#   scripts/multistart_case3.sh [OUT]        (default OUT: /tmp/rotoropt-multistart-case3; build/ by
#                                              ROTOROPT_BUILD; a second run resumes the stored starts)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${ROTOROPT_BUILD:-build}
OUT=${1:-/tmp/rotoropt-multistart-case3}
mkdir -p "$OUT"
cat >"$OUT/study.toml" <<EOF
case = "$PWD/cases/boxbeam-case3.toml"
kind = "multistart"
starts = 16
seed = 2026
EOF

# The single start: the case's own initial design.
t0=$(date +%s.%N)
status=0
"$BUILD/rotoropt" optimize cases/boxbeam-case3.toml --out "$OUT/single" >"$OUT/single.log" 2>&1 || status=$?
t1=$(date +%s.%N)
[ "$status" -eq 0 ] || [ "$status" -eq 4 ] || [ "$status" -eq 5 ] || {
  cat "$OUT/single.log"
  exit "$status"
}
tail -n 3 "$OUT/single.log"

resume=()
[ -f "$OUT/study/study.sqlite" ] && resume=(--resume)
PYTHONPATH="$BUILD/python" /usr/bin/python3 -m rotoropt.study "$OUT/study.toml" --out "$OUT/study" "${resume[@]}"
t2=$(date +%s.%N)

/usr/bin/python3 - "$OUT" "$t0" "$t1" "$t2" <<'EOF'
import csv, json, sys
out, t0, t1, t2 = sys.argv[1], *map(float, sys.argv[2:])
single = json.load(open(f"{out}/single/history.json"))
doc = json.load(open(f"{out}/study/study.json"))
rows = list(csv.DictReader(open(f"{out}/study/results.csv", newline="")))
J0 = doc["J0"]
print("\n| start | status | iterations | analyses | J_start/J0 | J/J0 | J change | feasible | active constraints |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    if r["J"]:
        print(f"| {r['start']} | {r['status']} | {r['iterations']} | {r['analyses']} | "
              f"{float(r['J_start']) / J0:.4f} | {float(r['J_over_J0']):.4f} | "
              f"{100 * (float(r['J_over_J0']) - 1):+.1f} % | {r['feasible']} | {r['active']} |")
    else:
        print(f"| {r['start']} | {r['status']} | | | | | | | {r['message']} |")
s = single["optimum"]["objective"]
print(f"\nsingle start (the initial design): J = {s:.6e}, J/J0 = {s / J0:.4f} "
      f"({100 * (s / J0 - 1):+.1f} %), {single['status']}, {single['counts']['iterations']} iterations, "
      f"{t1 - t0:.0f} s")
best = doc["best"]
if best:
    print(f"best of {doc['starts']} starts (seed {doc['seed']}): start {best['start']}, J = {best['J']:.6e}, "
          f"J/J0 = {best['J_over_J0']:.4f} ({100 * (best['J_over_J0'] - 1):+.1f} %), "
          f"{100 * (best['J'] / s - 1):+.1f} % against the single start; re-check "
          f"{'passed' if best['rechecked'] else 'FAILED: ' + '; '.join(best['violations'])}; {t2 - t1:.0f} s")
else:
    print(f"no start of {doc['starts']} ended feasible; {t2 - t1:.0f} s")
EOF
