"""The Python module against the CLI: the same values and gradients for the same case and design, the
CLI's error messages as Python exceptions, threads, and the SciPy example (docs/python.md)."""
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import rotoropt
from conftest import BUILD, ROOT, cli_json, run_cli

BOX = str(ROOT / "cases/boxbeam-case3.toml")


def assert_same(module_value, cli_value, path="", rel=1e-12):
    """The module's dict against the CLI's JSON: the same keys, numbers equal to round-off."""
    if isinstance(cli_value, dict):
        assert isinstance(module_value, dict), path
        assert list(module_value) == list(cli_value), path
        for k in cli_value:
            assert_same(module_value[k], cli_value[k], f"{path}.{k}", rel)
    elif isinstance(cli_value, list) and cli_value and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in cli_value):
        assert isinstance(module_value, np.ndarray) and module_value.dtype == np.float64, path
        scale = max(np.max(np.abs(cli_value)), 1e-300)
        np.testing.assert_allclose(module_value, cli_value, rtol=0, atol=rel * scale, err_msg=path)
    elif isinstance(cli_value, list):
        assert isinstance(module_value, list) and len(module_value) == len(cli_value), path
        for i, (m, c) in enumerate(zip(module_value, cli_value)):
            assert_same(m, c, f"{path}[{i}]", rel)
    elif isinstance(cli_value, float):
        assert math.isclose(module_value, cli_value, rel_tol=rel, abs_tol=1e-300), (path, module_value, cli_value)
    else:
        assert module_value == cli_value, path


def without(d, *keys):
    return {k: v for k, v in d.items() if k not in keys}


# The keys the module adds to the CLI's JSON (docs/python.md): analyze's functions and roots, and
# sensitivity's jacobian; compared with the CLI's numbers by the tests below.
ANALYZE_ONLY = ("functions", "roots", "multiblade_roots")
SENSITIVITY_ONLY = ("jacobian",)


@pytest.fixture(scope="module")
def box():
    return rotoropt.Case.load(BOX)


def test_design_names_and_bounds(box):
    assert len(box.names) == 30 and box.names[:3] == ["m_ns[1]", "y_ns[1]", "b_s[1]"]
    lower, upper = box.bounds
    assert box.design.shape == lower.shape == upper.shape == (30,)
    assert np.all(lower <= box.design) and np.all(box.design <= upper)
    # The paper's side constraints on the spar (Lim & Chopra, box-beam blade): 2.50 in <= b_s <= 3.50 in.
    assert lower[2] == 2.5 and upper[2] == 3.5


def test_modes_and_analyze_match_the_cli_at_the_initial_design(box):
    assert_same(box.modes(), cli_json("modes", BOX))
    assert_same(without(box.analyze(), *ANALYZE_ONLY), cli_json("analyze", BOX))


def test_sensitivity_matches_the_cli(box):
    functions = ["objective", "alpha_1L", "omega_1F", "autorotation", "Fz4"]
    module = box.sensitivity(method="direct", functions=functions)
    cli = cli_json("sensitivity", BOX, "--method", "direct", "--functions", ",".join(functions))
    # Everything but the wall times (which differ from run to run) to round-off.
    assert_same(without(module, "timing_s", *SENSITIVITY_ONLY), without(cli, "timing_s"))
    assert list(module["timing_s"]) == list(cli["timing_s"])


def close(a, b, rel=1e-12):
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-300)


def test_analyze_functions_and_roots_are_the_cli_numbers_by_the_cli_names(box):
    """analyze()["functions"] and ["roots"] against the CLI's analyze JSON under its own keys, and
    against `rotoropt sensitivity`'s values of the same names."""
    module = box.analyze()
    cli = cli_json("analyze", BOX)
    f, roots = module["functions"], module["roots"]
    assert isinstance(module["stability"], list)  # the old key is kept
    assert close(f["objective"], cli["objective"])
    for c in ("Fx", "Fy", "Fz", "Mx", "My", "Mz"):
        assert close(f[f"{c}4"], cli["hub_loads_4p"][c]), c
    for t in ("theta0", "theta1c", "theta1s", "shaft_tilt"):
        assert close(f[t], cli["trim"][f"{t}_deg"]), t
    per_rev = {m["label"]: m["per_rev"] for m in cli_json("modes", BOX, "--count", "40")["frequencies"]}
    for label in cli["settings"]["modes"]:
        assert close(f[f"omega_{label}"], per_rev[label]), label
    assert list(roots) == [r["label"] for r in cli["stability"]] and "1L" in roots
    for r in cli["stability"]:
        root = roots[r["label"]]
        assert list(root) == ["alpha", "omega", "damping_ratio"]
        assert close(root["alpha"], r["real"]) and close(f[f"alpha_{r['label']}"], r["real"])
        assert close(root["omega"], r["imag"]) and close(f[f"omega_stab_{r['label']}"], r["imag"])
        assert close(root["damping_ratio"], r["damping_ratio"])
    # Every name is a CLI function name, with the CLI's value (all functions, in the CLI's order).
    sens = cli_json("sensitivity", BOX, "--method", "direct")
    assert list(f) == list(sens["functions"])
    for name, value in f.items():
        assert close(value, sens["functions"][name]["value"]), name
    # Without the stability stage: no Floquet functions, no roots.
    plain = box.analyze(stability=False)
    assert plain["roots"] == {} and not any(n.startswith(("alpha_", "omega_stab_")) for n in plain["functions"])
    assert close(plain["functions"]["objective"], f["objective"])


def test_sensitivity_is_keyed_by_function_name_with_a_jacobian(box):
    functions = ["alpha_1L", "objective", "theta1c"]
    module = box.sensitivity(functions=functions)
    cli = cli_json("sensitivity", BOX, "--functions", ",".join(functions))
    assert list(module["functions"]) == functions == list(cli["functions"])
    jac = module["jacobian"]
    assert jac.dtype == np.float64 and jac.shape == (len(functions), len(box.names))
    for k, name in enumerate(functions):
        g = np.array(cli["functions"][name]["gradient"])
        np.testing.assert_allclose(jac[k], g, rtol=0, atol=1e-12 * np.abs(g).max(), err_msg=name)
        assert close(module["functions"][name]["value"], cli["functions"][name]["value"]), name


# A docstring names units or shapes when it has one of these.
UNITS_OR_SHAPES = ("per rev", "degrees", "nondimensional", "inches", "shape (", "units", "seconds")


def public_callables():
    """(name, object) of every public function, method, property and class of the module."""
    out = []
    for name in dir(rotoropt):
        if name.startswith("_"):
            continue
        obj = getattr(rotoropt, name)
        if callable(obj):
            out.append((name, obj))
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            for member in vars(obj):
                if not member.startswith("_"):
                    out.append((f"{name}.{member}", getattr(obj, member)))  # a property as itself
    return out


def test_every_public_callable_has_a_docstring_naming_units_or_shapes():
    found = public_callables()
    names = {n for n, _ in found}
    assert {"Case", "Case.load", "Case.analyze", "Case.sensitivity", "Case.modes", "Case.constraints",
            "Case.design", "Case.names", "Case.bounds", "optimize", "InputError", "ConvergenceError"} <= names
    missing = []
    for name, obj in found:
        doc = getattr(obj, "__doc__", None) or ""
        if not any(u in doc for u in UNITS_OR_SHAPES):
            missing.append(name)
    assert missing == []
    assert any(u in (rotoropt.__doc__ or "") for u in UNITS_OR_SHAPES)


def test_a_given_design_is_the_design_of_the_optimum_file(box, paper_runs):
    """case.analyze(x) at the optimum of `rotoropt optimize` equals `rotoropt analyze optimum.toml`,
    the case file with that design written into it."""
    run = paper_runs["boxbeam-case3"]
    history = json.loads((run / "history.json").read_text())
    # optimum.toml writes the optimizer's x exactly (shortest round-trip decimals), except a value
    # within 1e-9 of its bound interval from a bound, written as the bound (input/case_writer.hpp).
    written = rotoropt.Case.load(str(run / "optimum.toml"))
    assert written.names == box.names
    x_opt, x = np.array(history["x"]), written.design
    lower, upper = np.array(history["lower"]), np.array(history["upper"])
    at_bound = (x == lower) | (x == upper)
    assert np.all((x == x_opt) | (at_bound & (np.abs(x - x_opt) <= 1e-9 * (upper - lower))))
    module = box.analyze(x)
    cli = cli_json("analyze", run / "optimum.toml")
    assert_same(without(module, "case", *ANALYZE_ONLY), without(cli, "case"), rel=1e-10)
    assert not np.allclose(x, box.design)  # a different design from the initial one
    assert box.analyze(x_opt)["objective"] == pytest.approx(history["optimum"]["objective"], rel=1e-12)
    g_module = box.sensitivity(x, functions=["objective"])["functions"]["objective"]["gradient"]
    g_cli = cli_json("sensitivity", run / "optimum.toml", "--functions", "objective")
    np.testing.assert_allclose(g_module, g_cli["functions"]["objective"]["gradient"], rtol=1e-9,
                               atol=1e-12 * np.abs(g_module).max())


def test_gradient_against_central_differences_through_the_module(box):
    """The module's analytical gradient against central differences of the module's own analyze."""
    x0 = box.design
    g = box.sensitivity(x0, functions=["objective"])["functions"]["objective"]["gradient"]
    scale = box.scale
    for j in (0, 5, 17):  # m_ns[1], t_h[1], t_h[3]
        h = 1e-4 * scale[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        fd = (box.analyze(xp, stability=False)["objective"] - box.analyze(xm, stability=False)["objective"]) / (2 * h)
        assert fd == pytest.approx(g[j], rel=2e-5, abs=1e-6 * np.abs(g).max()), box.names[j]


def cli_error(*args):
    """The CLI's one-line message for bad input, without its 'error: ' or 'not converged: ' prefix."""
    p = run_cli(*args, check=False)
    assert p.returncode in (2, 3), p.stderr
    line = p.stderr.strip()
    assert "\n" not in line
    return p.returncode, line.split(": ", 1)[1]


def test_bad_case_files_raise_the_cli_message(tmp_path):
    missing = tmp_path / "missing.toml"
    syntax = tmp_path / "syntax.toml"
    syntax.write_text("[blade\nelements = 5\n")
    value = tmp_path / "value.toml"
    value.write_text((ROOT / "cases/boxbeam-case3.toml").read_text().replace(
        "modes = 12            # 3 each", "modes = 0            # 3 each"))
    for path in (missing, syntax, value):
        status, message = cli_error("modes", path)
        assert status == 2
        with pytest.raises(rotoropt.InputError) as e:
            rotoropt.Case.load(str(path))
        assert str(e.value) == message
        assert isinstance(e.value, ValueError)


def test_bad_designs_functions_and_methods(box):
    with pytest.raises(rotoropt.InputError, match=r"design: expected 30 values, .* \(got 29\)"):
        box.analyze(box.design[:-1])
    nan = box.design.copy()
    nan[4] = float("nan")
    with pytest.raises(rotoropt.InputError, match=r"design: t_b\[1\] \(entry 4\) is not a finite number"):
        box.modes(nan)
    with pytest.raises(rotoropt.InputError, match="one-dimensional"):
        box.analyze([[1.0, 2.0]])
    with pytest.raises(rotoropt.InputError, match="one-dimensional"):
        box.analyze("thirty numbers")
    _, message = cli_error("sensitivity", BOX, "--functions", "bogus")
    with pytest.raises(rotoropt.InputError) as e:
        box.sensitivity(functions=["bogus"])
    assert str(e.value) == message
    _, message = cli_error("sensitivity", BOX, "--method", "bogus")
    with pytest.raises(rotoropt.InputError) as e:
        box.sensitivity(method="bogus")
    assert str(e.value) == message.replace("--method", "method")
    with pytest.raises(rotoropt.InputError, match="optimizer: unknown"):
        rotoropt.optimize(box, out="/nonexistent/never", optimizer="conmin")


def test_a_case_without_an_optimization_table(tmp_path):
    path = ROOT / "cases/boxbeam.toml"
    case = rotoropt.Case.load(str(path))
    status, message = cli_error("optimize", path, "--out", tmp_path / "out")
    assert status == 2
    with pytest.raises(rotoropt.InputError) as e:
        rotoropt.optimize(case, out=str(tmp_path / "out2"))
    assert str(e.value) == message
    with pytest.raises(rotoropt.InputError):
        case.constraints()


def test_an_analysis_that_does_not_converge_raises_convergence_error(tmp_path):
    path = tmp_path / "one_iteration.toml"
    path.write_text((ROOT / "cases/boxbeam-case3.toml").read_text().replace(
        "stability_modes = 6\n", "stability_modes = 6\nmax_iterations = 1\n"))
    status, message = cli_error("analyze", path)
    assert status == 3
    case = rotoropt.Case.load(str(path))
    with pytest.raises(rotoropt.ConvergenceError) as e:
        case.analyze()
    assert str(e.value) == message and isinstance(e.value, RuntimeError)


def test_four_designs_in_two_threads_equal_the_serial_run_and_release_the_gil(box):
    """Threads give the serial run's numbers bit for bit, and a sensitivity releases the GIL: Python
    code on another thread runs while it computes. (Not timed: the speed-up is measured by the
    benchmarks, docs/performance.md.)"""
    rng = np.random.default_rng(7)
    lower, upper = box.bounds
    designs = [lower + (upper - lower) * rng.uniform(0.2, 0.8, lower.size) for _ in range(4)]

    def work(x):
        s = box.sensitivity(x, functions=["objective", "alpha_1L"])["functions"]
        return s["objective"]["value"], s["objective"]["gradient"], s["alpha_1L"]["gradient"]

    serial = [work(x) for x in designs]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        threaded = list(pool.map(work, designs))
    for s, t in zip(serial, threaded):
        assert s[0] == t[0]
        np.testing.assert_array_equal(s[1], t[1])
        np.testing.assert_array_equal(s[2], t[2])
    # While one sensitivity runs on a worker thread, this thread keeps counting: with the GIL held for
    # the whole call it could not run at all until the call returned.
    started = threading.Event()

    def call():
        started.set()
        work(designs[0])

    worker = threading.Thread(target=call)
    worker.start()
    started.wait()
    ticks = 0
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks >= 10, ticks


def test_the_scipy_example_reaches_the_optimum_of_rotoropt_optimize(tmp_path, paper_runs):
    out = tmp_path / "scipy.json"
    env = dict(os.environ, PYTHONPATH=str(BUILD / "python"))
    p = subprocess.run([sys.executable, str(ROOT / "examples/scipy_boxbeam.py"), "cases/boxbeam-case3.toml",
                        "--json", str(out)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    scipy_run = json.loads(out.read_text())
    history = json.loads((paper_runs["boxbeam-case3"] / "history.json").read_text())
    # The same optimum within the optimizer's tolerance (0.1 % in J), and feasible.
    assert scipy_run["J"] == pytest.approx(history["optimum"]["objective"], rel=1e-3)
    assert scipy_run["max_violation"] <= 0.0
    span = np.array(history["upper"]) - np.array(history["lower"])
    assert np.max(np.abs(np.array(scipy_run["x"]) - np.array(history["x"])) / span) < 1e-2


MULTIPOINT = str(ROOT / "cases/boxbeam-multipoint.toml")


def test_a_multi_condition_case_matches_the_cli_over_the_same_path():
    """Several flight conditions through the module (the GIL released over the same path as the CLI):
    the combined JSON of analyze and the <function>@<condition> names of sensitivity."""
    case = rotoropt.Case.load(MULTIPOINT)
    module = case.analyze()
    cli = cli_json("analyze", MULTIPOINT)
    assert [c["name"] for c in module["conditions"]] == ["hover", "low_speed", "cruise", "high_speed"]
    assert_same(without(module, *ANALYZE_ONLY), cli)
    functions = ["objective", "alpha_2L@hover", "Fz4@cruise"]
    s = case.sensitivity(method="adjoint", functions=functions)
    c = cli_json("sensitivity", MULTIPOINT, "--method", "adjoint", "--functions", ",".join(functions))
    assert list(s["functions"]) == functions
    for f in functions:
        np.testing.assert_allclose(s["functions"][f]["gradient"], c["functions"][f]["gradient"], rtol=0,
                                   atol=1e-12 * np.max(np.abs(c["functions"][f]["gradient"])))


def test_multiblade_roots_with_dynamic_inflow_are_the_root_functions(tmp_path):
    """With Pitt–Peters inflow analyze()["multiblade_roots"] holds the CLI's stability_multiblade list
    by the functions' names, and functions["alpha_<name>"] is each root's alpha."""
    text = Path(BOX).read_text().replace('inflow = "uniform"', 'inflow = "pitt-peters"')
    path = tmp_path / "pp.toml"
    path.write_text(text)
    module = rotoropt.Case.load(str(path)).analyze()
    cli = cli_json("analyze", str(path))
    mb, f = module["multiblade_roots"], module["functions"]
    assert len(mb) == len(cli["stability_multiblade"]) and "1L_regressive" in mb and "lambda0" in mb
    for r in cli["stability_multiblade"]:
        name = r["label"] if r["multiblade"] == "fixed" else f"{r['label']}_{r['multiblade']}"
        assert close(mb[name]["alpha"], r["real"]) and close(f[f"alpha_{name}"], r["real"]), name
        assert mb[name]["label"] == r["label"] and mb[name]["multiblade"] == r["multiblade"]
    assert rotoropt.Case.load(BOX).analyze()["multiblade_roots"] == {}
