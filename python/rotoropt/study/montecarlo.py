"""The Monte Carlo kind of study: the case's blade as built, its section properties scattered by
manufacturing tolerances (docs/studies.md, "Monte Carlo").

Its options: `samples` (a positive integer), `seed` (an integer >= 0, default 0) and the table
`[scatter]` of relative standard deviations, one key per property of [blade.property_factors]
(docs/input.md): `EIy = 0.03` (every element) or `EIy = [0.03, 0.0, ...]` (one per element), each in
[0, 0.2]; `b_s`, `h_s`, `t_b`, `t_h` only for a box-beam case.

The samples are drawn here, in the driver, before any task: `numpy.random.default_rng(seed)` draws
one standard normal z per sample, property and element, for all eight properties in the order of
PROPERTIES and whether scattered or not (so a property's draws do not depend on which others are
scattered), and a sample's factor is 1 + sigma z, independent per element and property, clipped to
[0.5, 1.5] (the range of [blade.property_factors]; it clips only beyond 2.5 sigma at the largest
scatter, 0.2). A sample's analysis, on a worker: the case text with the sample's
[blade.property_factors] table appended, rotoropt.Case.load(path, text=...), case.analyze(). A case
that has a [blade.property_factors] table already is refused (the factors are the study's).
"""
from __future__ import annotations

import json
import math
import os
import socket
import time
import tomllib

from rotoropt.study.table import csv_cell, csv_text
from rotoropt.study.worker import prepare_worker
from rotoropt.study.spec import Study, StudyInputError, number_text, positive_int

# The properties of [blade.property_factors], in the order of the draws.
PROPERTIES = ("mass", "EIy", "EIz", "GJ", "b_s", "h_s", "t_b", "t_h")
BOX_ONLY = ("b_s", "h_s", "t_b", "t_h")
MAX_SCATTER = 0.2
FACTOR_RANGE = (0.5, 1.5)
# A sample of boxbeam-case3.toml takes about 0.1 s on one core: up to 8 samples make a task of about
# a second, and at least four tasks per worker thread balance the load.
MAX_BATCH = 8
TASKS_PER_THREAD = 4
EXIT_STATUS = {"ok": 0, "bad_input": 2, "no_convergence": 3}


def parse_options(data: dict, fail) -> dict:
    """The Monte Carlo's keys of the study file: samples, seed, scatter (the per-element lengths and
    the box dimensions are checked against the case by Kind)."""
    if "samples" not in data:
        raise fail("samples", "missing: the number of blades drawn, a positive integer")
    samples = positive_int(data, "samples", fail, "blades drawn")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("seed", f"expected an integer >= 0 (numpy.random.default_rng's seed), got {seed!r}")
    table = data.get("scatter")
    if table is None:
        raise fail("scatter", "missing: a table of relative standard deviations, PROPERTY = 0.03 or [0.03, ...]")
    if not isinstance(table, dict) or not table:
        raise fail("scatter", f"expected a table with at least one of {', '.join(PROPERTIES)}")
    scatter = {}
    for key, value in table.items():
        where = f"scatter.{key}"
        if key not in PROPERTIES:
            raise fail(where, f"unknown property (known: {', '.join(PROPERTIES)})")
        values = value if isinstance(value, list) else [value]
        if not values:
            raise fail(where, "expected a number or one number per element, got []")
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise fail(where, f"expected a relative standard deviation (a number), got {v!r}")
            if not 0.0 <= v <= MAX_SCATTER:
                raise fail(where, f"must be in [0, {MAX_SCATTER}] (a relative standard deviation), got {v!r}")
        scatter[key] = float(value) if not isinstance(value, list) else [float(v) for v in value]
    ordered = {p: scatter[p] for p in PROPERTIES if p in scatter}
    return {"samples": samples, "seed": seed, "scatter": ordered}


def draw_factors(samples: int, seed: int, sigma):
    """The factors of every sample: an array (samples, len(PROPERTIES), elements), 1 + sigma z clipped
    to FACTOR_RANGE; `sigma` of shape (len(PROPERTIES), elements), zero for a property not scattered."""
    import numpy as np

    sigma = np.asarray(sigma, dtype=float)
    z = np.random.default_rng(seed).standard_normal((samples, len(PROPERTIES), sigma.shape[1]))
    return np.clip(1.0 + sigma[None, :, :] * z, *FACTOR_RANGE)


def factor_table(properties, factors) -> str:
    """The [blade.property_factors] table of one sample: `factors[k][e]` of properties[k]; repr of each
    float, which reads back to the same double."""
    lines = ["", "[blade.property_factors]"]
    for name, row in zip(properties, factors):
        lines.append(f"{name} = [{', '.join(number_text(float(f)) for f in row)}]")
    return "\n".join(lines) + "\n"


def analyse_sample(path: str, text: str) -> dict:
    """One analysis of a case text: its functions, or the failure as a status (never raised)."""
    import rotoropt

    try:
        case = rotoropt.Case.load(path, text=text)
        functions = case.analyze()["functions"]
    except rotoropt.InputError as e:
        return {"status": "bad_input", "exit_status": 2, "message": " ".join(str(e).split())}
    except rotoropt.ConvergenceError as e:
        return {"status": "no_convergence", "exit_status": 3, "message": " ".join(str(e).split())}
    bad = [k for k, v in functions.items() if not math.isfinite(v)]
    if bad:  # the analysis promises finite functions
        raise ValueError(f"{path}: non-finite {', '.join(bad)} in an analysis that succeeded")
    return {"status": "ok", "exit_status": 0, "message": "", "functions": {k: float(v) for k, v in functions.items()}}


def analyse_samples(state: tuple, indices: list):
    """One task, on a worker: the samples `indices`. state = (path, case text, scattered properties,
    their factors: an array (samples, properties, elements)). Returns (indices, results, seconds, worker)."""
    prepare_worker()
    path, text, properties, factors = state
    start = time.perf_counter()
    results = [analyse_sample(path, text + factor_table(properties, factors[i])) for i in indices]
    return list(indices), results, time.perf_counter() - start, f"{socket.gethostname()}:{os.getpid()}"


def violation(constraint: dict, value: float) -> float:
    """The scaled violation of a constraint (docs/optimization.md): > 0 violated, <= 0 met."""
    bound, scale = constraint["bound"], constraint["scale"]
    return (value - bound) / scale if constraint["upper"] else (bound - value) / scale


def violated(constraints: list, functions: dict) -> list:
    """The names of the constraints a sample violates; a constraint whose function the sample lacks (a
    Floquet root it does not identify) counts as violated."""
    return [c["name"] for c in constraints
            if c["function"] not in functions or violation(c, functions[c["function"]]) > 0.0]


def spread(values: list) -> dict | None:
    """mean, std (population), 5 % and 95 % percentiles (numpy's linear interpolation); None if empty."""
    import numpy as np

    if not values:
        return None
    v = np.asarray(values, dtype=float)
    return {"mean": float(v.mean()), "std": float(v.std()), "p05": float(np.percentile(v, 5)),
            "p95": float(np.percentile(v, 95))}


class Kind:
    """The Monte Carlo as run.py runs every kind (docs/studies.md, "Kinds"): its units are the samples."""

    unit = "samples"

    def __init__(self, study: Study):
        import numpy as np
        import rotoropt

        self.study = study
        fail = lambda key, problem: StudyInputError(f"{study.path}: {key}: {problem}")  # noqa: E731
        try:
            with open(study.case, encoding="utf-8") as f:
                self.case_text = f.read()
        except OSError as e:
            raise fail("case", f"{study.case}: cannot read file ({e.strerror})") from None
        except UnicodeDecodeError as e:
            raise fail("case", f"{study.case}: not UTF-8 text ({e.reason})") from None
        try:
            case = rotoropt.Case.load(study.case, text=self.case_text)
        except rotoropt.InputError as e:
            raise fail("case", " ".join(str(e).split())) from None
        # The case has loaded: its section kind, element count and problem, from the text the core checked.
        data = tomllib.loads(self.case_text)
        self.constraints = case.constraints() if "optimization" in data else []
        blade = data["blade"]
        if "property_factors" in blade:
            raise fail("case", f"{study.case}: blade.property_factors: the case gives the factors already; a "
                               "Monte Carlo draws them (remove the table)")
        box = blade.get("section", "generic") == "boxbeam"
        self.elements = blade["elements"] if "elements" in blade else len(blade["element_edges"]) - 1
        sigma = np.zeros((len(PROPERTIES), self.elements))
        self.scatter = {}
        for name, value in study.scatter.items():
            where = f"scatter.{name}"
            if name in BOX_ONLY and not box:
                raise fail(where, "a box dimension: only for a box-beam case (section = \"boxbeam\"); "
                                  f"{study.case} is generic")
            if isinstance(value, list) and len(value) != self.elements:
                raise fail(where, f"expected {self.elements} values (one per element of {study.case}), "
                                  f"got {len(value)}")
            row = value if isinstance(value, list) else [value] * self.elements
            sigma[PROPERTIES.index(name)] = row
            self.scatter[name] = [float(v) for v in row]
        self.properties = tuple(self.scatter)
        rows = [PROPERTIES.index(p) for p in self.properties]
        self.factors = draw_factors(study.samples, study.seed, sigma)[:, rows, :]
        self.size = study.samples
        self.notice = None
        self.task = analyse_samples
        self.state = (study.case, self.case_text, self.properties, self.factors)

    def identity(self) -> dict:
        return {"samples": str(self.study.samples), "seed": str(self.study.seed),
                "scatter": json.dumps(self.scatter)}

    def default_batch(self, threads: int) -> int:
        return max(1, min(MAX_BATCH, -(-self.size // (TASKS_PER_THREAD * max(1, threads)))))

    def function_names(self, results: list) -> list:
        """Every function of the ok samples but objective, in the order first met (a union)."""
        names = {}
        for r in results:
            for k in r.get("functions", {}):
                if k != "objective":
                    names.setdefault(k, None)
        return list(names)

    def files(self, results: list) -> dict:
        """results.csv: one row per sample, in sample order (docs/studies.md, "Monte Carlo")."""
        functions = self.function_names(results)
        factor_columns = [(k, e) for k in range(len(self.properties)) for e in range(self.elements)]
        header = ["sample", "status", "exit_status", "message", "J", *functions, "violated",
                  *(f"factor:{self.properties[k]}[{e + 1}]" for k, e in factor_columns)]
        rows = []
        for i, r in enumerate(results):
            f = r.get("functions")
            ok = r["status"] == "ok"
            rows.append([i, r["status"], r["exit_status"], r["message"],
                         csv_cell(f["objective"] if ok else None), *(csv_cell(f.get(n) if ok else None) for n in functions),
                         "; ".join(violated(self.constraints, f)) if ok else "",
                         *(csv_cell(float(self.factors[i, k, e])) for k, e in factor_columns)])
        return {"results.csv": csv_text(header, rows)}

    def summary(self, results: list) -> tuple[dict, list]:
        """study.json's part (constraints, scatter, seed, samples, nominal, fractions, violating_any,
        spread) and the closing lines: the J spread, each constraint's fraction violated."""
        ok = [r["functions"] for r in results if r["status"] == "ok"]
        nominal = analyse_sample(self.study.case, self.case_text)
        names = [c["name"] for c in self.constraints]
        counts = {n: 0 for n in names}
        any_count = 0
        for f in ok:
            v = violated(self.constraints, f)
            any_count += bool(v)
            for n in v:
                counts[n] += 1
        fractions = {n: (counts[n] / len(ok) if ok else None) for n in names}
        spreads = {"J": spread([f["objective"] for f in ok])}
        for c in self.constraints:
            spreads[c["function"]] = spread([f[c["function"]] for f in ok if c["function"] in f])
        doc = {"constraints": self.constraints, "scatter": self.scatter, "seed": self.study.seed,
               "samples": self.study.samples,
               "nominal": nominal.get("functions"), "fractions": fractions,
               "violating_any": any_count / len(ok) if ok else None, "spread": spreads}
        lines = []
        j = spreads["J"]
        if j is None:
            lines.append("montecarlo: no sample analysed: no spread of J")
        else:
            nominal_j = nominal["functions"]["objective"] if nominal["status"] == "ok" else None
            lines.append(f"montecarlo: J over the {len(ok)} ok samples: mean {j['mean']:.6g}, std {j['std']:.3g} "
                         f"({j['std'] / abs(j['mean']):.1%} of the mean), 5 % {j['p05']:.6g}, 95 % {j['p95']:.6g}"
                         + (f"; the nominal blade {nominal_j:.6g}" if nominal_j is not None else ""))
        if not self.constraints:
            lines.append("montecarlo: the case has no [optimization] constraints: none checked")
        elif ok:
            for c in self.constraints:
                s = spreads[c["function"]]
                where = (f" ({c['function']}: mean {s['mean']:.4g}, 5 % {s['p05']:.4g}, 95 % {s['p95']:.4g}, "
                         f"bound {c['bound']:.4g})" if s else "")
                lines.append(f"montecarlo: {fractions[c['name']]:.1%} of the samples violate {c['name']}{where}")
            worst = max(names, key=lambda n: counts[n])
            if counts[worst]:
                lines.append(f"montecarlo: the constraint violated most often: {worst} ({fractions[worst]:.1%}); "
                             f"{any_count / len(ok):.1%} of the samples violate at least one")
            else:
                lines.append("montecarlo: no sample violates any constraint")
        return doc, lines
