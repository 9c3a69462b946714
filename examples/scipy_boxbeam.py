#!/usr/bin/python3
"""Box-beam case 3 (Lim & Chopra, all behaviour constraints) optimized by SciPy's SLSQP through the
rotoropt Python module, with rotoropt's exact (direct) gradients: jac=True.

The problem is posed as `rotoropt optimize` poses it (docs/optimization.md): the variables scaled to
[0, 1] by their side constraints, the objective J/J0, and each behaviour constraint g <= 0 with
g = +-(f - bound)/scale + 1e-6. One analysis with its sensitivities serves the objective and the
constraints at each point.

    PYTHONPATH=build/python /usr/bin/python3 examples/scipy_boxbeam.py [CASE] [--json OUT]
"""
import argparse
import json
import sys
import time

import numpy as np
import scipy.optimize

import rotoropt

INNER_MARGIN = 1e-6  # as rotoropt optimize: the optimum strictly inside every bound


# SciPy's SLSQP (Kraft's, as NLopt's) stops when J/J0 changes by less than ftol, absolutely; rotoropt
# optimize stops at a 0.1 % relative change (ftol_rel), which is 3.4e-4 of J0 at this case's optimum.
def optimize(case_path, ftol=3.4e-4, max_iterations=40):
    case = rotoropt.Case.load(case_path)
    lower, upper = case.bounds
    span = upper - lower
    constraints = case.constraints()
    functions = ["objective"] + sorted({c["function"] for c in constraints})
    x0 = case.design
    cache = {}

    def evaluate(xs):
        key = xs.tobytes()
        if key not in cache:
            s = case.sensitivity(lower + xs * span, method="direct", functions=functions)
            f = s["functions"]
            cache.clear()
            cache[key] = {name: (f[name]["value"], f[name]["gradient"] * span) for name in functions}
        return cache[key]

    J0 = evaluate((x0 - lower) / span)["objective"][0]

    def objective(xs):
        value, gradient = evaluate(xs)["objective"]
        return value / J0, gradient / J0

    def g_of(c):
        sign = 1.0 if c["upper"] else -1.0

        def g(xs):  # SciPy's inequality is fun(x) >= 0, so it sees -g
            value, _ = evaluate(xs)[c["function"]]
            return -(sign * (value - c["bound"]) / c["scale"] + INNER_MARGIN)

        def dg(xs):
            _, gradient = evaluate(xs)[c["function"]]
            return -sign * gradient / c["scale"]

        return {"type": "ineq", "fun": g, "jac": dg}

    start = time.monotonic()
    history = []
    result = scipy.optimize.minimize(
        objective, (x0 - lower) / span, method="SLSQP", jac=True,
        bounds=[(0.0, 1.0)] * len(x0), constraints=[g_of(c) for c in constraints],
        callback=lambda xs: history.append(objective(xs)[0]),
        options={"ftol": ftol, "maxiter": max_iterations})
    x = lower + np.clip(result.x, 0.0, 1.0) * span
    final = case.sensitivity(x, method="direct", functions=functions)["functions"]
    violations = {c["name"]: (1.0 if c["upper"] else -1.0) * (final[c["function"]]["value"] - c["bound"])
                  for c in constraints}
    return {
        "case": case_path, "success": bool(result.success), "message": str(result.message),
        "iterations": int(result.nit), "J0": J0, "J": final["objective"]["value"],
        "x": x.tolist(), "names": case.names, "history": history,
        "max_violation": max(violations.values(), default=0.0), "seconds": time.monotonic() - start}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", nargs="?", default="cases/boxbeam-case3.toml")
    parser.add_argument("--json", help="write the result as JSON to this file")
    args = parser.parse_args()
    r = optimize(args.case)
    print(f"{r['case']}: SciPy SLSQP {r['message']!r} after {r['iterations']} iterations, "
          f"{r['seconds']:.1f} s")
    print(f"  J {r['J0']:.6e} -> {r['J']:.6e} ({100 * (r['J'] / r['J0'] - 1):+.1f} %), "
          f"largest constraint violation {r['max_violation']:+.2e}")
    if args.json:
        with open(args.json, "w") as out:
            json.dump(r, out, indent=1)
    return 0 if r["success"] and r["max_violation"] <= 0.0 else 1


if __name__ == "__main__":
    sys.exit(main())
