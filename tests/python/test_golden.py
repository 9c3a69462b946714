"""Golden outputs of commit 0003f76 (tests/golden/README.md): the one place where the program's own
earlier output is the reference, there only to prove that the refactor of the point kernel, the typed
functions, the Floquet-sensitivity core and the design-point evaluator moved no number. Since the
Floquet stage samples M, C, K at 24 azimuths and interpolates them (docs/model.md, "Stability"), the
Floquet roots and their gradients differ from 0003f76 by that interpolation error, which is allowed here
and bounded (1e-8 per rev on the roots, 4.7e-10 measured; 1e-6 of the largest entry on their gradients,
1.4e-7 measured direct and adjoint, 7.7e-7 by fd); every other number still to 1e-12."""
import json
import math

import pytest

from conftest import ROOT, run_cli

GOLDEN = ROOT / "tests/golden"
CASES = {"generic": "cases/generic.toml", "boxbeam": "cases/boxbeam.toml", "generic-dv": "cases/generic-dv.toml",
         "articulated": "tests/golden/articulated.toml"}
SKIP = {"case", "timing_s"}  # the file path and wall-clock times
ROOT_TOLERANCE = 1e-8  # per rev: the Floquet roots (the samples' interpolation error, module docstring)
ROOT_GRADIENT = 1e-6  # of a root function's largest gradient entry


def is_root_function(name):
    return name.startswith("alpha_") or name.startswith("omega_stab_")


def compare(new, old, rel, path="", scale=None):
    """Every number of `old` in `new` within rel × max(|old|, the largest entry of its list); lists and
    keys alike. Returns the mismatches as strings."""
    bad = []
    if isinstance(old, dict):
        if not isinstance(new, dict) or set(new) != set(old):
            return [f"{path}: keys {sorted(new) if isinstance(new, dict) else type(new)} != {sorted(old)}"]
        for k in old:
            if k in SKIP:
                continue
            if k == "residuals":  # round-off at convergence: both below the tolerance is "the same"
                continue
            bad += compare(new[k], old[k], rel, f"{path}.{k}")
        return bad
    if isinstance(old, list):
        if not isinstance(new, list) or len(new) != len(old):
            return [f"{path}: length {len(new) if isinstance(new, list) else type(new)} != {len(old)}"]
        nums = [abs(v) for v in old if isinstance(v, (int, float)) and not isinstance(v, bool)]
        s = max(nums) if nums else None
        for i, (a, b) in enumerate(zip(new, old)):
            bad += compare(a, b, rel, f"{path}[{i}]", s)
        return bad
    if isinstance(old, bool) or isinstance(old, str) or old is None:
        return [] if new == old else [f"{path}: {new!r} != {old!r}"]
    if path.startswith(".stability["):  # the sampled Floquet stage: its interpolation error, per rev
        ok = isinstance(new, (int, float)) and math.isfinite(new) and abs(new - old) <= ROOT_TOLERANCE
        return [] if ok else [f"{path}: {new!r} != {old!r} (abs {abs(new - old):.2e})"]
    ref = max(abs(old), scale or 0.0)
    if not (isinstance(new, (int, float)) and math.isfinite(new)) or abs(new - old) > rel * ref + 1e-300:
        return [f"{path}: {new!r} != {old!r} (rel {abs(new - old) / ref if ref else float('inf'):.2e})"]
    return []


@pytest.mark.parametrize("name", CASES)
def test_analyze_moved_nothing(name):
    old = json.loads((GOLDEN / f"{name}.analyze.json").read_text())
    new = json.loads(run_cli("analyze", CASES[name], "--json", "-").stdout)
    assert compare(new, old, 1e-12) == []
    assert new["residuals"]["tolerance"] == old["residuals"]["tolerance"]
    for k in ("response", "trim"):
        assert new["residuals"][k] <= old["residuals"]["tolerance"], k


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("method", ["direct", "adjoint", "fd"])
def test_sensitivity_moved_nothing(name, method):
    old = json.loads((GOLDEN / f"{name}.sensitivity.{method}.json").read_text())
    new = json.loads(run_cli("sensitivity", CASES[name], "--method", method, "--json", "-").stdout)
    assert new["design_variables"] == old["design_variables"]
    assert list(new["functions"]) == list(old["functions"])
    assert new["method"] == old["method"]
    bad = []
    for f, o in old["functions"].items():
        n = new["functions"][f]
        root = is_root_function(f)
        rel = ROOT_GRADIENT if root else 1e-6 if method == "fd" else 1e-10
        if abs(n["value"] - o["value"]) > (ROOT_TOLERANCE if root else 1e-12 * abs(o["value"]) + 1e-300):
            bad.append(f"{f}: value {n['value']!r} != {o['value']!r}")
        big = max(abs(g) for g in o["gradient"]) or 1.0
        for j, (a, b) in enumerate(zip(n["gradient"], o["gradient"], strict=True)):
            if abs(a - b) > rel * big:
                bad.append(f"{f}[{old['design_variables'][j]}]: {a!r} != {b!r} ({abs(a - b) / big:.1e} of max)")
    assert bad == []


def test_optimize_reaches_the_same_optimum(paper_runs):
    old = json.loads((GOLDEN / "boxbeam-case3.optimize.json").read_text())
    h = json.loads((paper_runs["boxbeam-case3"] / "history.json").read_text())
    # 1e-7, not 1e-9: the root gradients moved by their interpolation error (1.1e-9 of J measured).
    assert abs(h["optimum"]["objective"] - old["objective"]) <= 1e-7 * old["objective"]
    assert h["iterations"][-1]["active"] == old["active"]
    assert h["counts"]["iterations"] == old["iterations"]
