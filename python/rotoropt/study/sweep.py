"""The sweep kind of study: rotoropt._core.SweepPoints, the command's own checks, points and table."""
from __future__ import annotations

import os
import re
import socket
import time

from rotoropt import InputError
from rotoropt._core import SweepPoints

from rotoropt.study.spec import Study, StudyInputError

_PARAMETER = re.compile(r"--parameter ([^=\s]+)=(\S*): (.*)")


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
    sweep = _SWEEPS.get(state)
    if sweep is None:
        path, parameters, condition, elements, text = state
        sweep = _SWEEPS[state] = SweepPoints(path, list(parameters), condition, elements, text)
    start = time.perf_counter()
    results = sweep.analyse(list(indices))
    return list(indices), results, time.perf_counter() - start, f"{socket.gethostname()}:{os.getpid()}"


def state_of(sweep: SweepPoints) -> tuple:
    return (sweep.path, tuple(sweep.parameters), sweep.condition, sweep.elements, sweep.text)
