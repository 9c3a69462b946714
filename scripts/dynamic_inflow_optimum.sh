#!/usr/bin/env bash
# Box-beam case 3 optimized with quasi-steady (cases/boxbeam-case3.toml) and with Pitt–Peters dynamic
# inflow (cases/boxbeam-case3-pitt-peters.toml), and each optimum re-analysed with the other inflow
# (docs/optimization.md, "Case 3 with dynamic inflow"): J, the active constraints and every 1L root,
# into OUT (default results/dynamic-inflow-optimum) and OUT/table.md.
#   bash scripts/dynamic_inflow_optimum.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/dynamic-inflow-optimum}
bin=./build/rotoropt
rm -rf "$out"
mkdir -p "$out"
$bin optimize cases/boxbeam-case3.toml --out "$out/quasi-steady" > "$out/quasi-steady.log"
$bin optimize cases/boxbeam-case3-pitt-peters.toml --out "$out/pitt-peters" > "$out/pitt-peters.log"
# Each optimum (and the initial design) analysed with both inflow models, in multiblade coordinates.
for design in initial quasi-steady pitt-peters; do
  src=cases/boxbeam-case3.toml
  [ "$design" = initial ] || src="$out/$design/optimum.toml"
  sed -e 's/^inflow = .*/inflow = "uniform"/' -e 's/\[analysis\]/[analysis]\nstability_coordinates = "multiblade"/' \
    "$src" > "$out/$design-qs.toml"
  sed -e 's/^inflow = .*/inflow = "pitt-peters"/' "$src" > "$out/$design-pp.toml"
  for inflow in qs pp; do $bin analyze "$out/$design-$inflow.toml" --json "$out/$design-$inflow.json" > /dev/null; done
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
types = ["collective", "progressive", "regressive", "differential"]
with open(f"{out}/table.md", "w") as t:
    t.write("| design | analysed with | J ×10³ | α 1L coll. | α 1L prog. | α 1L regr. | α 1L diff. | least damped 1L | ω 1L (rot.) |\n")
    t.write("|---|---|---|---|---|---|---|---|---|\n")
    for design in ("initial", "quasi-steady", "pitt-peters"):
        for inflow, name in (("qs", "quasi-steady"), ("pp", "Pitt–Peters")):
            j = json.load(open(f"{out}/{design}-{inflow}.json"))
            roots = {r["multiblade"]: r for r in j["stability_multiblade"] if r["label"] == "1L"}
            al = [roots[k]["real"] for k in types]
            w1l = [m for m in j["frequencies"] if m["label"] == "1L"][0]["per_rev"]
            t.write(f"| {design} | {name} | {j['objective'] * 1e3:.4f} | " + " | ".join(f"{a:+.5f}" for a in al) +
                    f" | {max(al):+.5f} | {w1l:.4f} |\n")
    for run in ("quasi-steady", "pitt-peters"):
        h = json.load(open(f"{out}/{run}/history.json"))
        kept = h["kept"]
        t.write(f"\n{run}: {h['status']}, J {h['initial']['objective']:.6e} -> {h['optimum']['objective']:.6e} "
                f"({h['objective_change_percent']:+.1f} %), {len(h['iterations'])} points, {h['timing_s']['total']:.1f} s; kept iteration {kept['iteration']} ({kept['phase']}): {kept['reason']}\n")
        last = [it for it in h["iterations"] if it["iteration"] == kept["iteration"]]
        t.write(f"active at the kept point: {', '.join(last[0]['active'])}\n")
print(open(f"{out}/table.md").read())
PY
