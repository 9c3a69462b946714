"""The multistart kind of study: the case's [optimization] problem from `starts` Latin-hypercube starting
designs within the side constraints, each start one task (a whole `rotoropt.optimize`), and the spread.

Its options (docs/studies.md, "Multi-start"): `starts` (how many), `seed` (of the Latin hypercube),
`optimizer` and `sensitivity` (default: the case's). The starting designs are drawn here, in the driver,
by scipy.stats.qmc.LatinHypercube(d, seed=seed) scaled to [lower, upper] of the free variables: each
variable's n starts fall in n distinct strata of width (upper - lower)/n. The problem is the case's
exactly (J0, the constraints' scales and the variable scaling from its initial design); only the
optimizer's first iterate is the start. A start that fails is a row with its status (bad_input,
no_convergence), never lost. DIR/best.toml is the best feasible start's optimum.toml, and the driver
re-checks it (modes and analyze here, every constraint of case.constraints()).
"""
from __future__ import annotations

import hashlib
import json
import os
import socket
import statistics
import tempfile
import time

import numpy as np

import rotoropt
from rotoropt import ConvergenceError, InputError

from rotoropt.study.table import csv_cell, csv_text
from rotoropt.study.worker import prepare_worker
from rotoropt.study.spec import Study, StudyInputError, positive_int

OPTIMIZERS = ("slsqp", "ccsaq", "ipopt")
SENSITIVITIES = ("direct", "adjoint", "auto", "fd")
# The statuses of a start by optimize's exit status (docs/optimization.md, "Exit status").
STATUS = {0: "ok", 4: "iteration_limit", 5: "infeasible", 3: "no_convergence", 2: "bad_input"}
# A variable within this fraction of its range from a bound is said to be on it.
ON_BOUND = 1e-6


def parse_options(data: dict, fail) -> dict:
    """The multi-start's keys of the study file: starts, seed, optimizer, sensitivity."""
    if "starts" not in data:
        raise fail("starts", "missing: the number of starting designs (a positive integer)")
    starts = positive_int(data, "starts", fail, "starting designs")
    if "seed" not in data:
        raise fail("seed", "missing: the seed of the Latin hypercube of starts (an integer >= 0)")
    seed = data["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("seed", f"expected an integer >= 0 (the seed of the Latin hypercube), got {seed!r}")
    optimizer = data.get("optimizer")
    if optimizer is not None and optimizer not in OPTIMIZERS:
        raise fail("optimizer", f"expected one of {', '.join(map(repr, OPTIMIZERS))} (default: the case's "
                   f"optimization.optimizer), got {optimizer!r}")
    sensitivity = data.get("sensitivity")
    if sensitivity is not None and sensitivity not in SENSITIVITIES:
        raise fail("sensitivity", f"expected one of {', '.join(map(repr, SENSITIVITIES))} (default: the case's "
                   f"optimization.sensitivity), got {sensitivity!r}")
    return {"starts": starts, "seed": seed, "optimizer": optimizer, "sensitivity": sensitivity}


def latin_hypercube_starts(lower, upper, starts: int, seed: int) -> np.ndarray:
    """`starts` starting designs (rows) by scipy's Latin hypercube of `seed`, scaled to [lower, upper]:
    in each variable the n starts fall in n distinct strata of width (upper - lower)/n."""
    from scipy.stats import qmc

    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    u = qmc.LatinHypercube(d=lower.size, seed=seed).random(starts)
    return np.minimum(np.maximum(lower + u * (upper - lower), lower), upper)


# A worker keeps the cases it has loaded (by path and text): a task pays for the checks once per process.
_CASES: dict = {}


def _case(path: str, text: str):
    key = (path, text)
    if key not in _CASES:
        _CASES[key] = rotoropt.Case.load(path, text=text)
    return _CASES[key]


def _kept_active(history: dict) -> list:
    # The active constraints at the kept iteration (the log line the optimum is), as the optimizer saw them.
    kept = history.get("kept", {})
    for it in reversed(history.get("iterations", [])):
        if it["iteration"] == kept.get("iteration") and it["phase"] == kept.get("phase", "optimizer"):
            return list(it["active"])
    return []


def run_start(case, start: list, optimizer, sensitivity) -> dict:
    """One start: the optimization from `start` in a temporary directory, then the analysis of its
    optimum. A dict with "status" (STATUS) and, for a run that ended, its numbers."""
    try:
        with tempfile.TemporaryDirectory(prefix="rotoropt-start-") as out:
            r = rotoropt.optimize(case, out, optimizer=optimizer, sensitivity=sensitivity, start=start)
            with open(r["optimum"], encoding="utf-8") as f:
                optimum_toml = f.read()
        h = r["history"]
        x = [float(v) for v in h["x"]]
        analysis = case.analyze(np.array(x))
    except InputError as e:
        return {"status": "bad_input", "exit_status": 2, "message": str(e)}
    except ConvergenceError as e:
        return {"status": "no_convergence", "exit_status": 3, "message": str(e)}
    status = r["exit_status"]
    return {
        "status": STATUS.get(status, "no_convergence"),
        "exit_status": status,
        "message": h["message"],
        "feasible": bool(h["kept"]["feasible"]),
        "max_violation": h["kept"]["max_violation"],
        "iterations": h["counts"]["iterations"],
        "analyses": h["counts"]["analyses"],
        "J_start": h["iterations"][0]["objective"] if h["iterations"] else None,
        "J": analysis["functions"]["objective"],
        "functions": dict(analysis["functions"]),
        "active": _kept_active(h),
        "optimum": x,
        "feasibility_tolerance": h["termination"]["feasibility_tolerance"],
        "optimum_toml": optimum_toml,
    }


def optimize_starts(state: tuple, indices: list):
    """One task, on a worker: the starts `indices` of the multi-start `state` (the case's path and
    text, the starting designs, the optimizer and sensitivity). Returns (indices, results, seconds,
    worker)."""
    prepare_worker()
    path, text, starts, optimizer, sensitivity = state
    begin = time.perf_counter()
    results = []
    for i in indices:
        try:
            case = _case(path, text)
        except InputError as e:
            results.append({"status": "bad_input", "exit_status": 2, "message": str(e)})
            continue
        results.append(run_start(case, list(starts[i]), optimizer, sensitivity))
    return list(indices), results, time.perf_counter() - begin, f"{socket.gethostname()}:{os.getpid()}"


class Kind:
    """The multi-start as run.py runs every kind (docs/studies.md, "Kinds"): its units are the starts."""

    unit = "starts"

    def __init__(self, study: Study):
        self.study = study
        try:
            self.case = rotoropt.Case.load(study.case)
            self.constraints = self.case.constraints()  # InputError without [optimization]
            baseline = self.case.analyze()
        except (InputError, ConvergenceError) as e:
            raise StudyInputError(f"{study.path}: case: {e}") from None
        self.case_text = self.case.text
        self.names = list(self.case.names)
        self.lower = [float(v) for v in self.case.lower]
        self.upper = [float(v) for v in self.case.upper]
        self.J0 = baseline["functions"]["objective"]
        # Every function of the analysis but J, by name: the columns (a dynamic-inflow case adds roots).
        self.function_names = [f for f in baseline["functions"] if f != "objective"]
        self.starts = latin_hypercube_starts(self.lower, self.upper, study.starts, study.seed)
        self.size = study.starts
        self.notice = None
        self.task = optimize_starts
        self.state = (self.case.path, self.case_text, tuple(tuple(float(v) for v in s) for s in self.starts),
                      study.optimizer, study.sensitivity)

    def identity(self) -> dict:
        # The starts themselves too: another SciPy could draw another hypercube from the same seed.
        digest = hashlib.sha256(json.dumps([list(s) for s in self.state[2]]).encode()).hexdigest()
        return {"starts": str(self.study.starts), "seed": str(self.study.seed),
                "optimizer": str(self.study.optimizer), "sensitivity": str(self.study.sensitivity),
                "starts_sha256": digest}

    def default_batch(self, threads: int) -> int:
        return 1  # a start is a whole optimization

    def columns(self) -> list:
        return (["start", "status", "exit_status", "message", "feasible", "max_violation", "iterations",
                 "analyses", "J_start", "J", "J_over_J0"] + self.function_names + ["active"]
                + [f"start:{n}" for n in self.names] + [f"optimum:{n}" for n in self.names])

    def row(self, index: int, r: dict) -> list:
        start = [float(v) for v in self.starts[index]]
        ran = "J" in r
        functions = r.get("functions", {})
        cells = [index, r["status"], r.get("exit_status"), r.get("message", "")]
        if ran:
            cells += [r["feasible"], r["max_violation"], r["iterations"], r["analyses"], r["J_start"], r["J"],
                      r["J"] / self.J0]
            cells += [functions.get(f) for f in self.function_names]
            cells.append("; ".join(r["active"]))
        else:
            cells += [None] * (7 + len(self.function_names) + 1)
        cells += start
        cells += r["optimum"] if ran else [None] * len(self.names)
        return [csv_cell(c) for c in cells]

    def best(self, results: list):
        """The index of the best feasible start (least J; the first of equals), or None."""
        feasible = [i for i, r in enumerate(results) if "J" in r and r["feasible"]]
        return min(feasible, key=lambda i: (results[i]["J"], i)) if feasible else None

    def files(self, results: list) -> dict:
        """results.csv, one row per start in start order, and best.toml if a start is feasible."""
        files = {"results.csv": csv_text(self.columns(), (self.row(i, r) for i, r in enumerate(results)))}
        best = self.best(results)
        if best is not None:
            files["best.toml"] = results[best]["optimum_toml"]
        return files

    def recheck(self, r: dict) -> tuple[list, list]:
        """The best optimum re-checked here: `rotoropt modes` and `analyze` at its design, every constraint
        of the case evaluated from them (the rotating frequencies and I/I_b from modes, the roots from
        analyze). Returns ([(name, scaled violation)], [names violated beyond the tolerance])."""
        x = np.array(r["optimum"])
        modes = self.case.modes(x, count=40)
        functions = dict(self.case.analyze(x)["functions"])
        values = {"autorotation": modes["autorotation_inertia_ratio"]}
        for f in modes["frequencies"]:
            values["omega_" + f["label"]] = f["per_rev"]
        checked, violated = [], []
        for c in self.constraints:
            name, function = c["name"], c["function"]
            base = function.split("@")[0]
            value = values.get(base) if base in values else functions.get(function)
            if value is None:
                violated.append(name)
                checked.append((name, None))
                continue
            v = ((value - c["bound"]) if c["upper"] else (c["bound"] - value)) / c["scale"]
            checked.append((name, v))
            if not v <= r["feasibility_tolerance"]:
                violated.append(name)
        if functions["objective"] != r["J"]:
            violated.append("objective (re-analysed J differs)")
        return checked, violated

    def summary(self, results: list) -> tuple[dict, list]:
        """study.json's multi-start part and the closing lines: the best start, the spread, the re-check."""
        doc = {"variables": self.names, "lower": self.lower, "upper": self.upper,
               "constraints": self.constraints, "J0": self.J0, "seed": self.study.seed,
               "starts": self.study.starts, "best": None}
        lines = []
        ran = [r for r in results if "J" in r]
        feasible = sorted(r["J"] for r in ran if r["feasible"])
        failed = [r for r in results if "J" not in r]
        infeasible = len(ran) - len(feasible)
        by_status = {}
        for r in results:
            by_status[r["status"]] = by_status.get(r["status"], 0) + 1
        statuses = ", ".join(f"{n} {s}" for s, n in by_status.items())
        best = self.best(results)
        if best is None:
            lines.append(f"multistart: no start ended feasible (the statuses: {statuses}); no best.toml")
            return doc, lines
        b = results[best]
        lines.append(f"multistart: the best start is {best}: J = {b['J']:.6e}, J/J0 = {b['J'] / self.J0:.4f} "
                     f"({100 * (b['J'] / self.J0 - 1):+.1f} %), {b['status']} after {b['iterations']} "
                     "iterations; its optimum is written to best.toml")
        lines.append(f"multistart: spread of J over the {len(feasible)} feasible starts of {len(results)}: min "
                     f"{feasible[0]:.6e} / median {statistics.median(feasible):.6e} / max {feasible[-1]:.6e} "
                     f"(J/J0 {feasible[0] / self.J0:.4f} / {statistics.median(feasible) / self.J0:.4f} / "
                     f"{feasible[-1] / self.J0:.4f}); {infeasible} ended infeasible, {len(failed)} could not run "
                     f"(bad_input or no_convergence); the statuses: {statuses}")
        checked, violated = self.recheck(b)
        worst = max((c for c in checked if c[1] is not None), key=lambda c: c[1], default=None)
        if not violated:
            where = (f"; the largest scaled violation {worst[1]:+.2e} ({worst[0]})" if worst else "")
            lines.append(f"multistart: re-check of start {best} (modes and analyze of its optimum here): passed, "
                         f"every constraint of the case within the feasibility tolerance{where}")
        else:
            lines.append(f"multistart: re-check of start {best} (modes and analyze of its optimum here): FAILED: "
                         f"{'; '.join(violated)}")
        on_bounds = []
        for name, x, lo, hi in zip(self.names, b["optimum"], self.lower, self.upper):
            if x - lo <= ON_BOUND * (hi - lo):
                on_bounds.append(f"{name} at its lower bound {lo:g}")
            elif hi - x <= ON_BOUND * (hi - lo):
                on_bounds.append(f"{name} at its upper bound {hi:g}")
        if on_bounds:
            lines.append(f"multistart: the best optimum lies on {len(on_bounds)} side constraint(s): "
                         f"{', '.join(on_bounds)}")
        else:
            lines.append("multistart: the best optimum lies on no side constraint")
        if b["active"]:
            lines.append(f"multistart: the best optimum lies on the constraint(s) {'; '.join(b['active'])} "
                         "(active at the kept iteration)")
        else:
            lines.append("multistart: no behaviour constraint is active at the best optimum")
        doc["best"] = {"start": best, "J": b["J"], "J_over_J0": b["J"] / self.J0, "rechecked": not violated,
                       "violations": violated}
        return doc, lines
