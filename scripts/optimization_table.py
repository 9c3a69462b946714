#!/usr/bin/python3
"""The paper-against-ours table of docs/optimization.md from optimization runs: for each DIR, the case,
J reduction, iterations, analyses, the constraints active at the optimum and the 4/rev hub loads
(initial and optimum, from `rotoropt analyze` on the case and on DIR/optimum.toml).
Usage: scripts/optimization_table.py DIR [DIR ...]"""
import json
import subprocess
import sys
from pathlib import Path

ROTOROPT = Path(__file__).resolve().parent.parent / "build" / "rotoropt"
PAPER = {"generic-opt": "−77 %, 8 it.", "generic-opt-margin": "−25 %, 6 it.", "boxbeam-case1": "−51 %",
         "boxbeam-case2": "−33 %, lower flap-frequency bound", "boxbeam-case3": "−32 %, lag-damping margin"}


def loads(path):
    out = subprocess.run([str(ROTOROPT), "analyze", path, "--no-stability", "--json", "-"], check=True,
                         capture_output=True, text=True)
    h = json.loads(out.stdout)["hub_loads_4p"]
    return [h[k] * 1e3 for k in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]


print("| case | paper | ours: J change | iterations | analyses | active at the optimum | 4/rev loads ×1e-3 initial → optimum (Fx Fy Fz Mx My Mz) |")
print("|---|---|---|---|---|---|---|")
for d in sys.argv[1:]:
    h = json.loads((Path(d) / "history.json").read_text())
    name = Path(h["case"]).stem
    last = h["iterations"][-1] if h["iterations"] else {"active": []}
    l0, l1 = loads(h["case"]), loads(str(Path(d) / "optimum.toml"))
    pairs = " ".join(f"{a:.3f}→{b:.3f}" for a, b in zip(l0, l1))
    active = ", ".join(last["active"]) or "none (side constraints)"
    print(f"| {name} | {PAPER.get(name, '')} | {h['objective_change_percent']:+.1f} % | {h['counts']['iterations']} | "
          f"{h['counts']['analyses']} | {active} | {pairs} |")
