#!/usr/bin/env bash
# The three designs of docs/optimization.md ("The multi-point case") over the envelope: the baseline box
# beam, the single-point case-3 optimum and the multi-point optimum, each swept over the hub-plane
# mu = 0 ... 0.4 with `rotoropt sweep`, with the multi-point case's 1 % structural damping and without
# damping, into OUT (default results/envelope): the runs, the sweeps, their reports and table.md.
#   bash scripts/envelope_study.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/envelope}
bin=./build/rotoropt
rm -rf "$out"
mkdir -p "$out"
$bin optimize cases/boxbeam-case3.toml --out "$out/case3" > "$out/case3.log"
$bin optimize cases/boxbeam-multipoint.toml --out "$out/multipoint" > "$out/multipoint.log"
grid=flight.advance_ratio=0:0.4:0.05
for damping in 0.01 0; do
  $bin sweep cases/boxbeam-case3.toml --parameter "$grid" --parameter analysis.structural_damping=$damping \
    --out "$out/sweep-$damping/baseline"
  $bin sweep "$out/case3/optimum.toml" --parameter "$grid" --parameter analysis.structural_damping=$damping \
    --out "$out/sweep-$damping/case3-optimum"
  $bin sweep "$out/multipoint/optimum.toml" --condition cruise --parameter "$grid" \
    --parameter analysis.structural_damping=$damping --out "$out/sweep-$damping/multipoint-optimum"
  $bin report "$out/sweep-$damping/baseline" "$out/sweep-$damping/case3-optimum" \
    "$out/sweep-$damping/multipoint-optimum" --out "$out/sweep-$damping/report"
done
/usr/bin/python3 - "$out" <<'PY' > "$out/table.md"
import csv, sys
out = sys.argv[1]
designs = ["baseline", "case3-optimum", "multipoint-optimum"]
for damping in ["0.01", "0"]:
    rows = {d: list(csv.DictReader(open(f"{out}/sweep-{damping}/{d}/sweep.csv"))) for d in designs}
    print(f"\nStructural damping {damping}: J and the lag roots' alpha (/rev)\n")
    print("| mu | " + " | ".join(f"J {d}" for d in designs) + " | " +
          " | ".join(f"alpha_1L, alpha_2L {d}" for d in designs) + " |")
    print("|---" * (1 + 2 * len(designs)) + "|")
    for k in range(len(rows[designs[0]])):
        r = {d: rows[d][k] for d in designs}
        mu = float(r[designs[0]]["flight.advance_ratio"])
        cells = [f"{mu:.2f}"] + [f"{float(r[d]['J']):.3e}" if r[d]["status"] == "ok" else r[d]["status"] for d in designs]
        for d in designs:
            if r[d]["status"] != "ok":
                cells.append(r[d]["status"])
                continue
            a = [float(r[d][c]) for c in ("alpha_1L", "alpha_2L")]
            cells.append(", ".join(("**%+.5f**" if v > 0 else "%+.5f") % v for v in a))
        print("| " + " | ".join(cells) + " |")
    print("\nworst J over mu 0 ... 0.4: " + ", ".join(
        f"{d} {max(float(x['J']) for x in rows[d] if x['status'] == 'ok'):.3e}" for d in designs))
PY
cat "$out/table.md"
