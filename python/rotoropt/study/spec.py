"""The study file (docs/studies.md): TOML, read with tomllib, checked before anything runs.

    case = "../cases/boxbeam.toml"      # relative to the study file
    kind = "sweep"                       # "multistart" and "montecarlo" are not built yet
    batch = 2                            # points per task (optional)
    condition = "cruise"                 # optional: the [[flight_conditions]] entry (sweep --condition)
    elements = 8                         # optional: re-mesh every point (sweep --elements)
    [parameters]
    "flight.flight_speed" = "0.10:0.25:0.05"   # START:STOP:STEP, as sweep --parameter
    trim.CW_over_sigma = [0.06, 0.07]          # or the values (a dotted key is a key of the case)

Bad input is a StudyInputError: one line "FILE: KEY: problem" (the command's exit status 2).
"""
from __future__ import annotations

import dataclasses
import os
import tomllib

KINDS_NOT_BUILT = ("multistart", "montecarlo")
KEYS = ("case", "kind", "parameters", "batch", "condition", "elements")


class StudyInputError(ValueError):
    """Bad study input: one line naming the file, the key and the problem (exit status 2)."""


@dataclasses.dataclass(frozen=True)
class Study:
    path: str  # the study file
    case: str  # the case file, as the study file names it joined to the study file's folder
    kind: str
    parameters: tuple  # the sweep's --parameter strings, "KEY=START:STOP:STEP" or "KEY=v1,v2,..."
    batch: int | None  # points per task (None: chosen from the grid and the workers)
    condition: str  # "" for none
    elements: int | None


def _number_text(value) -> str:
    # repr round-trips a float exactly through strtod; an integer is written as one.
    return str(value) if isinstance(value, int) else repr(float(value))


def _flatten(table: dict, prefix: str = ""):
    # [parameters] flight.flight_speed = ... is a nested table in TOML: back to the dotted case key.
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flatten(value, name + ".")
        else:
            yield name, value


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
    for key in data:
        if key not in KEYS:
            raise fail(key, f"unknown key (the keys of a study: {', '.join(KEYS)})")

    kind = data.get("kind")
    if kind is None:
        raise fail("kind", "missing: the kind of study, \"sweep\"")
    if kind in KINDS_NOT_BUILT:
        raise fail("kind", f"\"{kind}\" is not yet built (only \"sweep\")")
    if kind != "sweep":
        raise fail("kind", f"expected \"sweep\" (\"multistart\" and \"montecarlo\" are not yet built), got {kind!r}")

    case = data.get("case")
    if case is None:
        raise fail("case", "missing: the case file, relative to the study file")
    if not isinstance(case, str) or not case:
        raise fail("case", "expected the case file's path, a string")
    case_path = os.path.join(os.path.dirname(path), case)

    table = data.get("parameters")
    if table is None:
        raise fail("parameters", "missing: a table of case keys, KEY = \"START:STOP:STEP\" or KEY = [v1, v2, ...]")
    if not isinstance(table, dict) or not table:
        raise fail("parameters", "expected a table with at least one key, KEY = \"START:STOP:STEP\" or [v1, ...]")
    parameters = []
    for key, value in _flatten(table):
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
            parameters.append(f"{key}=" + ",".join(_number_text(v) for v in value))
        else:
            raise fail(where, f"expected \"START:STOP:STEP\" or a list of numbers, got {value!r}")

    batch = data.get("batch")
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
        raise fail("batch", f"expected a positive integer (points per task), got {batch!r}")
    condition = data.get("condition", "")
    if not isinstance(condition, str) or ("condition" in data and not condition):
        raise fail("condition", f"expected the name of a [[flight_conditions]] entry, got {condition!r}")
    elements = data.get("elements")
    if elements is not None and (isinstance(elements, bool) or not isinstance(elements, int) or elements < 1):
        raise fail("elements", f"expected a positive integer (elements of the re-mesh), got {elements!r}")
    return Study(path, case_path, kind, tuple(parameters), batch, condition, elements)
