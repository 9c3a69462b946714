#!/usr/bin/python3
"""Re-check an optimization's optimum (docs/optimization.md): run `rotoropt modes` and `rotoropt
analyze` on DIR/optimum.toml and verify every behaviour constraint of DIR/history.json and every side
constraint, independently of the optimizer's own numbers: a behaviour constraint holds when its scaled
violation of the bound as given, (f - bound)/scale for f <= bound and (bound - f)/scale for f >= bound,
is at most history.json's termination.feasibility_tolerance (0 for a run from before it existed;
docs/optimization.md). Prints one line per constraint; exit 1 if any is violated.  Usage: scripts/check_optimum.py DIR [DIR ...]"""
import json
import subprocess
import sys
import tomllib
from pathlib import Path

ROTOROPT = Path(__file__).resolve().parent.parent / "build" / "rotoropt"


def run_json(*args):
    out = subprocess.run([str(ROTOROPT), *args, "--json", "-"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def check(directory):
    d = Path(directory)
    h = json.loads((d / "history.json").read_text())
    optimum = str(d / "optimum.toml")
    modes = run_json("modes", optimum, "--count", "40")
    analysis = run_json("analyze", optimum)
    values = {"objective": analysis["objective"], "autorotation": modes["autorotation_inertia_ratio"]}
    for f in modes["frequencies"]:
        values["omega_" + f["label"]] = f["per_rev"]
    for r in analysis.get("stability", []):
        values["alpha_" + r["label"]] = r["real"]
    # In multiblade coordinates with dynamic inflow the root functions are the multiblade roots
    # (docs/sensitivity.md, "Multiblade roots"): "<label>_<type>[n]" (n for N_b >= 5), a fixed state
    # by its label, and "alpha_<label>" the least damped of the mode's roots.
    multiblade = analysis.get("stability_multiblade", [])
    if any(r["multiblade"] == "fixed" for r in multiblade):
        blades = tomllib.loads(Path(optimum).read_text())["rotor"]["blades"]
        least, seen = {}, {}
        for r in multiblade:  # per mode: collective, 1 progressive, 1 regressive, 2 progressive, ...
            name = r["label"]
            if r["multiblade"] != "fixed":
                key = (r["label"], r["multiblade"])
                seen[key] = seen.get(key, 0) + 1
                cyclic = r["multiblade"] in ("progressive", "regressive")
                name += "_" + r["multiblade"] + (str(seen[key]) if cyclic and blades >= 5 else "")
                least[r["label"]] = max(least.get(r["label"], r["real"]), r["real"])
            values["alpha_" + name] = r["real"]
        for label, a in least.items():
            values["alpha_" + label] = a
    ok = True
    print(f"{h['case']}: {h['status']}, J {h['initial']['objective']:.6e} -> {values['objective']:.6e} "
          f"({100 * (values['objective'] / h['initial']['objective'] - 1):+.1f} %)")
    tol = h.get("termination", {}).get("feasibility_tolerance", 0.0)
    kept = h.get("kept")
    if kept:
        print(f"  kept iteration {kept['iteration']} ({kept['phase']}): {kept['reason']}")
    for c in h["constraints"]:
        v = values[c["function"]]
        violation = ((v - c["bound"]) if c["upper"] else (c["bound"] - v)) / c["scale"]
        good = violation <= tol
        ok &= good
        print(f"  {'ok  ' if good else 'FAIL'} {c['name']:<28} {c['function']} = {v:.8f}"
              f"  scaled violation {violation:+.2e} (tolerance {tol:g})")
    for name, x, lo, hi in zip(h["design_variables"], h["x"], h["lower"], h["upper"]):
        if not lo <= x <= hi:
            ok = False
            print(f"  FAIL side constraint {name} = {x} not in [{lo}, {hi}]")
    print(f"  side constraints: {'all satisfied' if ok else 'violated'}; "
          f"objective as reported {h['optimum']['objective']:.6e}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if all([check(d) for d in sys.argv[1:]]) else 1)
