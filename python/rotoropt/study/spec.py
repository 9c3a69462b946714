"""The study file (docs/studies.md): TOML, read with tomllib, checked before anything runs.

    case = "../cases/boxbeam.toml"      # relative to the study file
    kind = "sweep"                       # "sweep", "multistart" or "montecarlo"
    batch = 2                            # points per task (optional)
    condition = "cruise"                 # sweep: the [[flight_conditions]] entry (sweep --condition)
    elements = 8                         # sweep: re-mesh every point (sweep --elements)
    [parameters]                         # sweep: the grid
    "flight.flight_speed" = "0.10:0.25:0.05"   # START:STOP:STEP, as sweep --parameter
    trim.CW_over_sigma = [0.06, 0.07]          # or the values (a dotted key is a key of the case)

The keys every kind has are read here; each kind's own keys by its module's `parse_options(data, fail)`
(KIND_KEYS lists them). Bad input is a StudyInputError: one line "FILE: KEY: problem" (the command's
exit status 2).
"""
from __future__ import annotations

import dataclasses
import importlib
import os
import tomllib

COMMON_KEYS = ("case", "kind", "batch")
# Each kind's own keys; its options are parsed by rotoropt.study.<kind>.parse_options.
KIND_KEYS = {
    "sweep": ("parameters", "condition", "elements"),
    "multistart": ("starts", "seed", "optimizer", "sensitivity"),
    "montecarlo": ("samples", "seed", "scatter"),
}


class StudyInputError(ValueError):
    """Bad study input: one line naming the file, the key and the problem (exit status 2)."""


@dataclasses.dataclass(frozen=True)
class Study:
    path: str  # the study file
    case: str  # the case file, as the study file names it joined to the study file's folder
    kind: str
    batch: int | None  # tasks' units (points, samples, starts) per task (None: chosen by the kind)
    options: dict  # the kind's own options, from its parse_options

    def __getattr__(self, name):  # study.parameters, study.seed, ...: the kind's options
        options = self.__dict__.get("options", {})
        if name in options:
            return options[name]
        raise AttributeError(name)


def number_text(value) -> str:
    # repr round-trips a float exactly through strtod; an integer is written as one.
    return str(value) if isinstance(value, int) else repr(float(value))


def flatten(table: dict, prefix: str = ""):
    # [parameters] flight.flight_speed = ... is a nested table in TOML: back to the dotted case key.
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from flatten(value, name + ".")
        else:
            yield name, value


def positive_int(data: dict, key: str, fail, what: str, default=None):
    value = data.get(key, default)
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise fail(key, f"expected a positive integer ({what}), got {value!r}")
    return value


def load_study(path: str) -> Study:
    """Read and check the study file `path` (its own keys; the case and the grid are checked by the
    core when the study runs). StudyInputError: one line "FILE: KEY: problem"."""

    def fail(key: str, problem: str):
        return StudyInputError(f"{path}: {key}: {problem}" if key else f"{path}: {problem}")

    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as e:
        raise StudyInputError(f"{path}: cannot read the study file ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyInputError(f"{path}: {' '.join(str(e).split())}") from None
    kind = data.get("kind")
    if kind is None:
        raise fail("kind", f"missing: the kind of study, one of {', '.join(map(repr, KIND_KEYS))}")
    if kind not in KIND_KEYS:
        raise fail("kind", f"expected one of {', '.join(map(repr, KIND_KEYS))}, got {kind!r}")
    for key in data:
        if key not in COMMON_KEYS + KIND_KEYS[kind]:
            others = [k for k, keys in KIND_KEYS.items() if key in keys]
            why = (f"a key of kind = {others[0]!r}, not of {kind!r}" if others else "unknown key")
            raise fail(key, f"{why} (the keys of a {kind} study: {', '.join(COMMON_KEYS + KIND_KEYS[kind])})")

    case = data.get("case")
    if case is None:
        raise fail("case", "missing: the case file, relative to the study file")
    if not isinstance(case, str) or not case:
        raise fail("case", "expected the case file's path, a string")
    case_path = os.path.join(os.path.dirname(path), case)
    batch = positive_int(data, "batch", fail, "units per task")
    options = importlib.import_module(f"rotoropt.study.{kind}").parse_options(data, fail)
    return Study(path, case_path, kind, batch, options)
