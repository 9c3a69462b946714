#!/usr/bin/env bash
# Whole-process `rotoropt optimize` of one case by two binaries on this machine, alternated ROUNDS
# times so that the machine's load falls on both alike (docs/performance.md): wall seconds per run,
# and the optimum, iterations and active constraints each reached (from history.json).
#   scripts/optimize_side_by_side.sh OLD_ROTOROPT NEW_ROTOROPT CASE [ROUNDS]
# e.g. scripts/optimize_side_by_side.sh /tmp/old/build/rotoropt build/rotoropt cases/boxbeam-case3.toml 3
set -euo pipefail
old=$1 new=$2 case_file=$3 rounds=${4:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for which in old new; do
    bin=$old
    [ "$which" = new ] && bin=$new
    out="$tmp/$which.$r"
    start=$(date +%s.%N)
    "$bin" optimize "$case_file" --out "$out" >"$out.log" 2>&1 || { echo "$which round $r failed:"; tail -3 "$out.log"; exit 1; }
    end=$(date +%s.%N)
    /usr/bin/python3 - "$which" "$r" "$start" "$end" "$out/history.json" <<'PY'
import json, sys
which, r, start, end, path = sys.argv[1:]
h = json.load(open(path))
print(f"{which} round {r}: {float(end) - float(start):.2f} s, sensitivity {h['sensitivity']}, "
      f"J {h['optimum']['objective']:.6e}, {h['counts']['iterations']} iterations, "
      f"active {h['iterations'][-1]['active']}")
PY
  done
done
