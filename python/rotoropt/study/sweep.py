"""The sweep kind of study: rotoropt._core.SweepPoints, the command's own checks, points and tables.

Its options (docs/studies.md): `parameters` (the grid, as `rotoropt sweep --parameter`), `condition`,
`elements`. Its results.csv and sweep.json are `rotoropt sweep`'s files byte for byte (the core's own
table function), so that `rotoropt report DIR` draws a sweep study as it draws a sweep.
"""
from __future__ import annotations

import os
import re
import socket
import time

from rotoropt import InputError
from rotoropt._core import SweepPoints

from rotoropt.study.worker import prepare_worker
from rotoropt.study.spec import Study, StudyInputError, flatten, number_text, positive_int

_PARAMETER = re.compile(r"--parameter ([^=\s]+)=(\S*): (.*)")
# A point of boxbeam.toml takes about 25 ms on one core: up to this many points make a task of a few
# hundred ms, and at least this many tasks per worker thread balance the load.
MAX_BATCH = 16
TASKS_PER_THREAD = 4


def parse_options(data: dict, fail) -> dict:
    """The sweep's keys of the study file: parameters, condition, elements."""
    table = data.get("parameters")
    if table is None:
        raise fail("parameters", "missing: a table of case keys, KEY = \"START:STOP:STEP\" or KEY = [v1, v2, ...]")
    if not isinstance(table, dict) or not table:
        raise fail("parameters", "expected a table with at least one key, KEY = \"START:STOP:STEP\" or [v1, ...]")
    parameters = []
    for key, value in flatten(table):
        where = f"parameters.{key}"
        if isinstance(value, str):
            if ":" not in value:
                raise fail(where, f"expected \"START:STOP:STEP\" or a list of numbers, got {value!r}")
            parameters.append(f"{key}={value}")
        elif isinstance(value, list):
            if not value:
                raise fail(where, "expected at least one value")
            for v in value:
                if isinstance(v, bool) or not isinstance(v, (int, float)):
                    raise fail(where, f"expected numbers, got {v!r}")
            parameters.append(f"{key}=" + ",".join(number_text(v) for v in value))
        else:
            raise fail(where, f"expected \"START:STOP:STEP\" or a list of numbers, got {value!r}")
    condition = data.get("condition", "")
    if not isinstance(condition, str) or ("condition" in data and not condition):
        raise fail("condition", f"expected the name of a [[flight_conditions]] entry, got {condition!r}")
    elements = positive_int(data, "elements", fail, "elements of the re-mesh")
    return {"parameters": tuple(parameters), "condition": condition, "elements": elements}


def _study_error(study: Study, message: str) -> StudyInputError:
    # The core names the command's flags; a study names its own keys.
    m = _PARAMETER.fullmatch(message)
    if m:
        return StudyInputError(f"{study.path}: parameters.{m.group(1)}: {m.group(2)}: {m.group(3)}")
    if message.startswith("--parameter"):
        return StudyInputError(f"{study.path}: parameters: {message.removeprefix('--parameter').lstrip(': ')}")
    if message.startswith("--condition"):
        return StudyInputError(f"{study.path}: condition: {message.removeprefix('--condition').lstrip()}")
    return StudyInputError(f"{study.path}: case: {message}")


def make_sweep(study: Study) -> SweepPoints:
    """The study's sweep, checked as `rotoropt sweep` checks it; StudyInputError naming the study file
    and its key otherwise."""
    try:
        return SweepPoints(study.case, list(study.parameters), study.condition, study.elements)
    except InputError as e:
        raise _study_error(study, str(e)) from None


# A worker keeps the sweeps it has seen (keyed by their pickled state), so that a task pays for the
# checks of the case once per worker process, not once per task.
_SWEEPS: dict = {}


def analyse_batch(state: tuple, indices: list):
    """One task, on a worker: the points `indices` of the sweep `state` (SweepPoints' pickled state).
    Returns (indices, results, seconds, worker)."""
    prepare_worker()
    sweep = _SWEEPS.get(state)
    if sweep is None:
        path, parameters, condition, elements, text = state
        sweep = _SWEEPS[state] = SweepPoints(path, list(parameters), condition, elements, text)
    start = time.perf_counter()
    results = sweep.analyse(list(indices))
    return list(indices), results, time.perf_counter() - start, f"{socket.gethostname()}:{os.getpid()}"


class Kind:
    """The sweep as run.py runs every kind (docs/studies.md, "Kinds"): its tasks' units are the grid's
    points."""

    unit = "points"

    def __init__(self, study: Study):
        self.study = study
        self.sweep = make_sweep(study)
        self.notice = self.sweep.notice
        self.size = len(self.sweep)
        self.case_text = self.sweep.text
        self.task = analyse_batch
        self.state = (self.sweep.path, tuple(self.sweep.parameters), self.sweep.condition, self.sweep.elements,
                      self.sweep.text)

    def identity(self) -> dict:
        import json

        return {"parameters": json.dumps(list(self.sweep.parameters)), "condition": self.sweep.condition,
                "elements": json.dumps(self.sweep.elements)}

    def default_batch(self, threads: int) -> int:
        return max(1, min(MAX_BATCH, -(-self.size // (TASKS_PER_THREAD * max(1, threads)))))

    def files(self, results: list) -> dict:
        """The result files' texts by name: results.csv (= sweep.csv) and sweep.json."""
        return {"results.csv": self.sweep.csv(results), "sweep.json": self.sweep.json(results, "rotoropt.study")}

    def summary(self, results: list) -> tuple[dict, list]:
        """study.json's kind-specific part and the closing lines of the log."""
        return {"parameters": list(self.sweep.parameters), "condition": self.sweep.condition}, []
