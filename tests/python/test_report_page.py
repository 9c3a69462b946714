"""The report page: the browser harness itself, then figures.py on a small
synthetic two-run data.json, run exactly as `rotoropt report` runs it."""

import copy
import json
import os
import pathlib
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import browser  # noqa: E402

REPORT = pathlib.Path(__file__).parents[2] / "src/rotoropt/report"
FIGURES = ["objective_history", "damping_history", "frequency_history",
           "hub_loads_4p", "design_variables", "time_per_iteration"]

# Skipped only off CI: under .ci/run (CI=true) a missing browser is a failure, not a skip.
needs_chromium = pytest.mark.skipif(
    not os.path.exists(browser.CHROMIUM) and os.environ.get("CI") != "true",
    reason=f"{browser.CHROMIUM} is missing")


def run_figures(data, out):
    """The report script as the program runs it: report_page.py, report_sweep.py, report_study.py, figures.py,
    one `-c` source."""
    source = "\n".join((REPORT / name).read_text(encoding="utf-8")
                       for name in ("report_page.py", "report_sweep.py", "report_study.py", "figures.py"))
    return subprocess.run([sys.executable, "-c", source, str(data), str(out)],
                          capture_output=True, text=True, timeout=120)


def test_figures_py_runs_as_a_file_beside_report_page(tmp_path):
    """Run as a file (python3 figures.py), the script finds report_page.py beside it: bad data
    gives its one-line error, not an ImportError."""
    bad = tmp_path / "data.json"
    bad.write_text("[]")
    p = subprocess.run([sys.executable, str(REPORT / "figures.py"), str(bad), str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert p.stderr.startswith(f"error: {bad}: (top level): expected an object"), p.stderr


def tiny_png(path):
    fig = plt.figure(figsize=(0.5, 0.5), dpi=20)
    fig.savefig(path, format="png")
    plt.close(fig)


# ---------------------------------------------------------------- harness

@needs_chromium
def test_harness_reports_a_missing_image_and_a_console_error(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text('<!DOCTYPE html><html><body><img src="missing.png" '
                    'alt="missing"><script>console.error("x")</script>'
                    "</body></html>")
    report = browser.check_page(page, tmp_path / "broken.png")
    assert [i["src"] for i in report["images"]] == ["missing.png"]
    assert report["images"][0]["naturalWidth"] == 0
    assert report["console_errors"] == ["x"]
    assert len(report["failed_requests"]) == 1
    assert "missing.png" in report["failed_requests"][0]
    assert (tmp_path / "broken.png").stat().st_size > 0


@needs_chromium
def test_harness_reports_nothing_on_a_clean_page(tmp_path):
    tiny_png(tmp_path / "tiny.png")
    page = tmp_path / "clean.html"
    page.write_text('<!DOCTYPE html><html><body><img src="tiny.png" '
                    'alt="tiny"></body></html>')
    report = browser.check_page(page, tmp_path / "clean.png")
    assert report["images"] == [
        {"src": "tiny.png", "naturalWidth": 10, "complete": True}]
    assert report["console_errors"] == []
    assert report["exceptions"] == []
    assert report["failed_requests"] == []


# ---------------------------------------------------------------- figures

def synthetic_run(label, scale):
    """3 elements, 2 quantities, 4 iterations; iteration 1 infeasible,
    the lag-damping constraint active at iteration 2."""
    elements = [{"element": k, "r_start": (k - 1) / 3, "r_end": k / 3}
                for k in (1, 2, 3)]
    dvs = []
    for k in (1, 2, 3):
        dvs.append({"name": f"m_ns[{k}]", "quantity": "m_ns", "unit": "m0",
                    "element": k, "lower": 0.0, "upper": 0.1,
                    "initial": 0.01, "optimum": 0.03 * k * scale})
        dvs.append({"name": f"EIy[{k}]", "quantity": "EIy", "unit": "-",
                    "element": k, "lower": 0.5, "upper": 2.0,
                    "initial": 1.0, "optimum": 0.5 + 0.4 * k})
    constraints = [
        {"name": "alpha_1L + 0.02 <= 0", "function": "alpha_1L",
         "bound": -0.02, "upper": True, "scale": 0.01},
        {"name": "omega_1F >= 1.08", "function": "omega_1F", "bound": 1.08,
         "upper": False, "scale": 1.08},
        {"name": "autorotation >= 0.9", "function": "autorotation",
         "bound": 0.9, "upper": False, "scale": 0.9},
    ]
    iterations = []
    for i in range(4):
        functions = {"objective": 1e-3 * (1 - 0.2 * i * scale),
                     "alpha_1L": -0.012 - 0.003 * i,
                     "alpha_1F": -0.3, "omega_1L": 0.73 + 0.01 * i,
                     "omega_1F": 1.10 - 0.01 * i, "omega_1T": 4.2,
                     "autorotation": 1.0 + 0.02 * i}
        iterations.append({
            "iteration": i, "objective": functions["objective"],
            "objective_scaled": functions["objective"] / 1e-3,
            "max_constraint": 0.1 if i == 1 else -0.1, "feasible": i != 1,
            "active": ["alpha_1L + 0.02 <= 0"] if i == 2 else [],
            "step": 0.1, "evaluations": 1, "elapsed_s": 0.5 * (i + 1),
            "analyses": 1, "analysis_s": 0.05, "sensitivity_s": 0.4,
            "functions": functions})
    hub0 = {"Fx": 7.8e-4, "Fy": 7.7e-4, "Fz": 3.4e-4, "Mx": 3.2e-4,
            "My": 3.3e-4, "Mz": 1.7e-4}
    return {
        "label": label, "dir": f"results/{label}",
        "case": f"cases/{label}.toml", "optimizer": "slsqp",
        "sensitivity": "direct", "status": "converged",
        "message": "NLopt: relative or absolute change of J below the "
                   "tolerance <&>",
        "termination": {"ftol_rel": 0.001, "ftol_abs": 1e-06,
                        "max_iterations": 40},
        "section": "generic", "elements": elements, "design_variables": dvs,
        "constraints": constraints,
        "initial": dict(iterations[0]["functions"]),
        "optimum": dict(iterations[-1]["functions"]),
        "hub_loads_4p_initial": hub0,
        "hub_loads_4p_optimum": {k: v * 0.5 * scale for k, v in hub0.items()},
        "objective_change_percent": -60.0 * scale,
        "counts": {"iterations": 3, "analyses": 4, "sensitivities": 4,
                   "failed_points": 0, "replayed": 0},
        "timing_s": {"analysis": 0.2, "sensitivity": 1.6, "total": 1.9},
        "kept": ({"iteration": 3, "phase": "optimizer", "feasible": True,
                  "reason": "the lowest J within the feasibility tolerance",
                  "max_violation": -2.5e-6, "constraint": "alpha_1L + 0.01 <= 0"}
                 if scale == 1.0 else
                 {"iteration": 2, "phase": "optimizer", "feasible": False,
                  "reason": "no point within the feasibility tolerance",
                  "max_violation": 3.0e-3, "constraint": "alpha_1L + 0.01 <= 0"}),
        "iterations": iterations,
    }


def synthetic_data():
    return {"format": "rotoropt-report-data", "version": 1,
            "runs": [synthetic_run("generic-feasible", 1.0),
                     synthetic_run("generic-infeasible", 0.8)]}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """figures.py run once on the synthetic data: (out dir, result)."""
    root = tmp_path_factory.mktemp("report")
    data = root / "data.json"
    data.write_text(json.dumps(synthetic_data()))
    out = root / "out"
    out.mkdir()
    return out, run_figures(data, out)


def test_figures_writes_every_figure(report):
    out, result = report
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    printed = result.stdout.split("\n")[:-1]
    expected = [f"{n}.{ext}" for n in FIGURES for ext in ("png", "svg")]
    assert [pathlib.Path(p).name for p in printed] == expected + ["index.html"]
    for name in FIGURES:
        image = matplotlib.image.imread(out / f"{name}.png")
        assert image.shape[0] > 100 and image.shape[1] > 500, name
        assert (out / f"{name}.svg").read_text().lstrip().startswith("<?xml")
    leftovers = [p.name for p in out.iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_index_names_the_runs_and_marks_the_active_entry(report):
    out, _ = report
    page = (out / "index.html").read_text(encoding="utf-8")
    for label in ("generic-feasible", "generic-infeasible"):
        assert label in page
    # alpha_1L at iteration 2 is -0.0180, active: marked, with the footnote
    assert "-0.0180<sup>a</sup>" in page
    assert page.count("<sup>a</sup>") == 2 * 2  # per run: mark + footnote
    assert "Active constraint" in page
    assert "tolerance &lt;&amp;&gt;" in page  # escaped text
    # which iteration was kept, why, and its largest violation; the unsafe one said in words
    assert '<span class="kept">iteration 3</span>: the lowest J within' in page
    assert "largest scaled violation -2.50e-06 (alpha_1L + 0.01 &lt;= 0)" in page
    assert '<span class="unsafe">NOT FEASIBLE: iteration 2</span>' in page
    assert "largest scaled violation 3.00e-03" in page
    assert not re.search(r"\bnan\b", page, re.IGNORECASE)
    for name in FIGURES:
        assert f'src="{name}.svg"' in page
    assert "http://" not in page and "https://" not in page


@needs_chromium
def test_index_renders_in_the_browser(report, tmp_path):
    out, _ = report
    shot = tmp_path / "index.png"
    result = browser.check_page(out / "index.html", shot)
    assert len(result["images"]) == len(FIGURES)
    for image in result["images"]:
        assert image["complete"] and image["naturalWidth"] > 0, image
    assert result["console_errors"] == []
    assert result["exceptions"] == []
    assert result["failed_requests"] == []
    screenshot = matplotlib.image.imread(shot)
    assert screenshot.shape[1] == 1200 and screenshot.shape[0] > 900


# ---------------------------------------------------------------- bad data

def bad_data_case(tmp_path, data):
    path = tmp_path / "data.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "out"
    return path, out, run_figures(path, out)


def test_missing_runs_is_bad_data(tmp_path):
    path, out, result = bad_data_case(
        tmp_path, {"format": "rotoropt-report-data", "version": 1})
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr == f"error: {path}: runs: missing\n"
    assert not (out / "index.html").exists()


@pytest.mark.parametrize("edit, key, problem", [
    (lambda d: d.update(runs=[]), "runs", "no runs"),
    (lambda d: d["runs"][1].pop("label"), "runs[1].label", "missing"),
    (lambda d: d["runs"][0]["iterations"][2].update(feasible="yes"),
     "runs[0].iterations[2].feasible", "expected true or false, got string"),
    (lambda d: d["runs"][0]["hub_loads_4p_optimum"].pop("Mz"),
     "runs[0].hub_loads_4p_optimum.Mz", "missing"),
    (lambda d: d["runs"][0]["design_variables"][0].update(element=7),
     "runs[0].design_variables[0].element", "no such element in elements"),
])
def test_bad_data_names_the_key(tmp_path, edit, key, problem):
    data = copy.deepcopy(synthetic_data())
    edit(data)
    path, out, result = bad_data_case(tmp_path, data)
    assert result.returncode == 2
    assert result.stderr == f"error: {path}: {key}: {problem}\n"
    assert not out.exists()


def test_missing_and_nan_values_are_left_out(tmp_path):
    data = synthetic_data()
    run = data["runs"][0]
    for it in run["iterations"]:
        del it["functions"]["alpha_1F"]  # a function absent from a run
    run["iterations"][1]["functions"]["omega_1F"] = None
    run["iterations"][2]["functions"]["alpha_1L"] = float("nan")
    run["hub_loads_4p_optimum"]["Mz"] = None
    path = tmp_path / "data.json"
    path.write_text(json.dumps(data))  # NaN as the JSON extension
    out = tmp_path / "out"
    result = run_figures(path, out)
    assert result.returncode == 0, result.stderr
    page = (out / "index.html").read_text(encoding="utf-8")
    assert not re.search(r"\bnan\b", page, re.IGNORECASE)
    assert "&ndash;" in page


def test_labels_that_matplotlib_would_misread(tmp_path):
    """A run directory named with '$' (mathtext) or a leading '_' (a hidden legend entry) still draws,
    and the page shows the names as they are."""
    data = synthetic_data()
    data["runs"][0]["label"] = "_case$1"
    data["runs"][1]["label"] = r"run$\frac$"  # unescaped, mathtext fails on it
    path = tmp_path / "data.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "out"
    p = run_figures(path, out)
    assert p.returncode == 0, p.stderr
    page = (out / "index.html").read_text()
    assert "_case$1" in page and r"run$\frac$" in page
    for name in FIGURES:
        assert matplotlib.image.imread(out / f"{name}.png").size > 0


# ---------------------------------------------------------------- several flight conditions

CONDITION_FIGURES = ["objective_by_condition", "hub_loads_by_condition"]
HOVER_2L = "2L unstable at the optimum at hover: alpha = +0.00113/rev, not constrained"


def synthetic_multipoint_run(label, unstable):
    """The synthetic run over two conditions, hover (weight 0, J numerically zero) and cruise (weight
    1): its functions named <function>@<condition>, damping constrained at both, the frequencies and
    autorotation of hover only; `unstable`: its unstable_roots."""
    run = synthetic_run(label, 1.0)
    loads = run["hub_loads_4p_initial"]
    run["objective_form"] = "weighted"
    run["conditions"] = [
        {"name": "hover", "weight": 0.0, "objective_initial": 1.2e-15, "objective_optimum": 1.3e-15,
         "hub_loads_4p_initial": {k: 1e-16 for k in loads},
         "hub_loads_4p_optimum": {k: 2e-16 for k in loads}},
        {"name": "cruise", "weight": 1.0, "objective_initial": 1e-3, "objective_optimum": 4e-4,
         "hub_loads_4p_initial": dict(loads), "hub_loads_4p_optimum": {k: 0.4 * v for k, v in loads.items()}}]
    run["constraints"] = [
        {"name": "alpha_1L@hover + 0.0005 <= 0", "function": "alpha_1L@hover", "bound": -0.0005,
         "upper": True, "scale": 0.01},
        {"name": "alpha_1L@cruise + 0.02 <= 0", "function": "alpha_1L@cruise", "bound": -0.02,
         "upper": True, "scale": 0.01},
        {"name": "alpha_2F@cruise + 0.0005 <= 0", "function": "alpha_2F@cruise", "bound": -0.0005,
         "upper": True, "scale": 0.01},
        {"name": "omega_1F >= 1.08", "function": "omega_1F@hover", "bound": 1.08, "upper": False,
         "scale": 1.08}]
    for i, it in enumerate(run["iterations"]):
        f = it["functions"]
        it["functions"] = {
            "objective": f["objective"], "objective@hover": 1.2e-15, "objective@cruise": f["objective"],
            "alpha_1L@hover": -0.01 - 0.001 * i, "alpha_1L@cruise": f["alpha_1L"],
            "alpha_2F@cruise": -0.3, "alpha_2L@hover": 0.001,  # unconstrained: not drawn
            "omega_1L@hover": f["omega_1L"], "omega_1F@hover": f["omega_1F"],
            "omega_1T@hover": f["omega_1T"], "autorotation@hover": f["autorotation"]}
        it["active"] = ["alpha_1L@cruise + 0.02 <= 0"] if i == 2 else []
    run["initial"] = dict(run["iterations"][0]["functions"])
    run["optimum"] = dict(run["iterations"][-1]["functions"])
    run["objective_change_percent"] = 100.0 * (run["optimum"]["objective"] / run["initial"]["objective"] - 1)
    run["unstable_roots"] = unstable
    return run


def multipoint_data(unstable):
    return {"format": "rotoropt-report-data", "version": 1,
            "runs": [synthetic_multipoint_run("multipoint", unstable)]}


@pytest.fixture(scope="module")
def multipoint_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("multipoint_report")
    data = root / "data.json"
    data.write_text(json.dumps(multipoint_data([
        {"root": "2L", "condition": "hover", "alpha": 0.0011304, "omega": 0.7512, "constrained": False,
         "constraint": ""}])))
    out = root / "out"
    out.mkdir()
    return out, run_figures(data, out)


def test_multipoint_report_draws_the_conditions_and_their_table(multipoint_report):
    out, result = multipoint_report
    assert result.returncode == 0, result.stderr
    printed = [pathlib.Path(p).name for p in result.stdout.split("\n")[:-1]]
    order = ["objective_history", "objective_by_condition", "damping_history", "frequency_history",
             "hub_loads_4p", "hub_loads_by_condition", "design_variables", "time_per_iteration"]
    assert printed == [f"{n}.{ext}" for n in order for ext in ("png", "svg")] + ["index.html"]
    for name in CONDITION_FIGURES:
        assert matplotlib.image.imread(out / f"{name}.png").shape[1] > 500, name
    page = (out / "index.html").read_text(encoding="utf-8")
    for name in order:
        assert f'src="{name}.svg"' in page
    assert "not drawn" not in page  # the damping and frequencies of @-names are drawn
    # The conditions table: cruise's J 1e-3 -> 4e-4 is -60 %; hover's J ~ 1e-15 is numerically zero.
    table = page[page.index("<h2>Flight conditions</h2>"):page.index("<h2>Figures</h2>")]
    assert '<th class="l">cruise</th><td>1</td><td>0.001 &rarr; 0.0004</td><td>-60.0 %</td>' in table
    assert '<th class="l">hover</th><td>0</td>' in table and "(J &asymp; 0)" in table
    change = 100.0 * ((1e-3 * (1 - 0.2 * 3)) / 1e-3 - 1)  # the combined J of iterations 0 and 3
    assert f"{change:+.1f} %</td></tr></table>" in table
    # Table 3-5 rows: hover's frequencies and each constrained damping, labelled with the condition.
    assert '&alpha;<sub>1L</sub> <span class="note">cruise</span>' in page
    assert '&omega;<sub>1F</sub> <span class="note">hover</span>' in page
    assert "-0.0180<sup>a</sup>" in page  # alpha_1L@cruise active at iteration 2
    assert not re.search(r"\bnan\b", page, re.IGNORECASE)


def test_multipoint_warning_names_the_unstable_root_near_the_top(multipoint_report):
    out, _ = multipoint_report
    page = (out / "index.html").read_text(encoding="utf-8")
    block = re.search(r'<div id="stability" class="warning"[^>]*>(.*?)</div>', page, re.S)
    assert block and HOVER_2L in block.group(1)
    assert "(frequency 0.7512/rev)" in block.group(1)
    assert page.index(HOVER_2L) < page.index("<h2>Summary</h2>")


@pytest.mark.parametrize("unstable, said", [
    ([], "every root of every condition is stable at the optimum"),
    ([{"root": "1T", "condition": "cruise", "alpha": 0.02, "constrained": True,
       "constraint": "alpha_1T@cruise + 0.02 <= 0"}],
     "1T unstable at the optimum at cruise: alpha = +0.02/rev, constrained "
     "(alpha_1T@cruise + 0.02 &lt;= 0)"),
])
def test_the_stability_block_in_words(tmp_path, unstable, said):
    path, out, result = bad_data_case(tmp_path, multipoint_data(unstable))
    assert result.returncode == 0, result.stderr
    page = (out / "index.html").read_text(encoding="utf-8")
    assert said in page
    assert ('class="stable"' in page) == (not unstable)


def test_a_run_without_unstable_roots_says_nothing_of_them(report):
    out, _ = report  # the synthetic single-condition runs, as of before the check
    page = (out / "index.html").read_text(encoding="utf-8")
    assert 'id="stability"' not in page and "stable at the optimum" not in page
    assert "Flight conditions" not in page


def test_a_single_condition_run_names_its_root_without_a_condition(tmp_path):
    data = synthetic_data()
    data["runs"][0]["unstable_roots"] = [{"root": "2L", "condition": "", "alpha": 0.00113, "omega": 0.75,
                                          "constrained": False, "constraint": ""}]
    data["runs"][1]["unstable_roots"] = []
    path, out, result = bad_data_case(tmp_path, data)
    assert result.returncode == 0, result.stderr
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "generic-feasible: 2L unstable at the optimum: alpha = +0.00113/rev, not constrained" in page
    assert "generic-infeasible: every root is stable at the optimum" in page
    assert not (out / "objective_by_condition.png").exists()


def test_overlay_of_a_multipoint_and_a_single_condition_run(tmp_path):
    data = multipoint_data([])
    data["runs"].append(synthetic_run("single", 0.8))
    path, out, result = bad_data_case(tmp_path, data)
    assert result.returncode == 0, result.stderr
    for name in FIGURES + CONDITION_FIGURES:
        assert matplotlib.image.imread(out / f"{name}.png").size > 0, name
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "<h3>multipoint</h3>" in page and "not drawn" not in page


@needs_chromium
def test_multipoint_index_renders_in_the_browser(multipoint_report, tmp_path):
    out, _ = multipoint_report
    result = browser.check_page(out / "index.html", tmp_path / "multipoint.png")
    assert len(result["images"]) == len(FIGURES) + len(CONDITION_FIGURES)
    for image in result["images"]:
        assert image["complete"] and image["naturalWidth"] > 0, image
    assert result["console_errors"] == [] and result["exceptions"] == [] and result["failed_requests"] == []


@pytest.mark.parametrize("edit, key, problem", [
    (lambda r: r["conditions"][1].pop("weight"), "runs[0].conditions[1].weight", "missing"),
    (lambda r: r["conditions"][0]["hub_loads_4p_optimum"].pop("Fz"),
     "runs[0].conditions[0].hub_loads_4p_optimum.Fz", "missing"),
    (lambda r: r.update(unstable_roots=[{"root": "2L", "alpha": 0.1, "constrained": "no"}]),
     "runs[0].unstable_roots[0].constrained", "expected true or false, got string"),
])
def test_bad_condition_data_names_the_key(tmp_path, edit, key, problem):
    data = multipoint_data([])
    edit(data["runs"][0])
    path, out, result = bad_data_case(tmp_path, data)
    assert result.returncode == 2
    assert result.stderr == f"error: {path}: {key}: {problem}\n"
    assert not out.exists()


# ---------------------------------------------------------------- sweeps

SWEEP_FIGURES = ["sweep_objective", "sweep_damping"]


def synthetic_sweep(label, shift):
    """Two parameters (mu: 4 values, CW/sigma: 2), two roots; the point mu = 0.4, CW/sigma = 0.08 did
    not converge."""
    mus, cws = [0.1, 0.2, 0.3, 0.4], [0.06, 0.08]
    columns = ["flight.advance_ratio", "trim.CW_over_sigma", "status", "exit_status", "message", "J",
               "alpha_1L", "omega_1L", "alpha_1F", "omega_1F"]
    points = []
    for mu in mus:
        for cw in cws:
            failed = mu == 0.4 and cw == 0.08
            point = {"flight.advance_ratio": mu, "trim.CW_over_sigma": cw,
                     "status": "no_convergence" if failed else "ok", "exit_status": 3 if failed else 0,
                     "message": "no propulsive trim <beyond>" if failed else ""}
            for c, v in [("J", 1e-4 * (1 + 10 * mu ** 2) + shift), ("alpha_1L", -0.01 - mu * cw),
                         ("omega_1L", 0.72), ("alpha_1F", -0.35 + mu / 10), ("omega_1F", 1.04)]:
                point[c] = None if failed else v
            points.append(point)
    return {"label": label, "dir": f"sweeps/{label}", "case": "cases/boxbeam.toml", "condition": "",
            "program": "rotoropt 0.1.0 (commit test)",
            "parameters": [{"key": "flight.advance_ratio", "values": mus},
                           {"key": "trim.CW_over_sigma", "values": cws}],
            "columns": columns, "points": points}


def synthetic_sweep_data():
    return {"format": "rotoropt-report-data", "version": 1, "kind": "sweep",
            "sweeps": [synthetic_sweep("boxbeam-mu", 0.0), synthetic_sweep("boxbeam-mu-stiff", 2e-5)]}


@pytest.fixture(scope="module")
def sweep_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep_report")
    data = root / "data.json"
    data.write_text(json.dumps(synthetic_sweep_data()))
    out = root / "out"
    out.mkdir()
    return out, run_figures(data, out)


def test_sweep_figures_and_page(sweep_report):
    out, result = sweep_report
    assert result.returncode == 0, result.stderr
    printed = [pathlib.Path(p).name for p in result.stdout.split("\n")[:-1]]
    assert printed == [f"{n}.{ext}" for n in SWEEP_FIGURES for ext in ("png", "svg")] + ["index.html"]
    for name in SWEEP_FIGURES:
        image = matplotlib.image.imread(out / f"{name}.png")
        assert image.shape[0] > 100 and image.shape[1] > 500, name
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "rotoropt sweep report" in page
    for label in ("boxbeam-mu", "boxbeam-mu-stiff"):
        assert label in page
    # The table of points: 8 per sweep, the failed one with its status and escaped message.
    assert page.count('<td class="l unsafe">no_convergence</td>') == 2
    assert "no propulsive trim &lt;beyond&gt;" in page
    assert page.count("<tr><td>0.1</td><td>0.06</td>") == 2
    assert not re.search(r"\bnan\b", page, re.IGNORECASE)
    for name in SWEEP_FIGURES:
        assert f'src="{name}.svg"' in page
    assert "http://" not in page and "https://" not in page


@needs_chromium
def test_sweep_index_renders_in_the_browser(sweep_report, tmp_path):
    out, _ = sweep_report
    shot = tmp_path / "sweep.png"
    result = browser.check_page(out / "index.html", shot)
    assert [i["src"] for i in result["images"]] == [f"{n}.svg" for n in SWEEP_FIGURES]
    for image in result["images"]:
        assert image["complete"] and image["naturalWidth"] > 0, image
    assert result["console_errors"] == []
    assert result["exceptions"] == []
    assert result["failed_requests"] == []
    assert matplotlib.image.imread(shot).shape[1] == 1200


def synthetic_multiblade_sweep():
    """One parameter (mu: 3 values), two blade modes in multiblade coordinates (4 blades) and one
    fixed-frame state; the point mu = 0.3 did not converge, and the 1F regressive root is missing at
    mu = 0.1."""
    mus = [0.1, 0.2, 0.3]
    types = ["collective", "progressive", "regressive", "differential"]
    roots = ["1L", "1F"] + [f"{m}_{t}" for m in ("1L", "1F") for t in types] + ["lambda0"]
    columns = ["flight.advance_ratio", "status", "exit_status", "message", "J"]
    columns += [c for r in roots for c in (f"alpha_{r}", f"omega_stab_{r}")]
    points = []
    for k, mu in enumerate(mus):
        failed = mu == 0.3
        point = {"flight.advance_ratio": mu, "status": "no_convergence" if failed else "ok",
                 "exit_status": 3 if failed else 0, "message": "no propulsive trim" if failed else "",
                 "J": None if failed else 1e-4 * (1 + mu)}
        for j, r in enumerate(roots):
            missing = failed or (r == "1F_regressive" and k == 0)
            point[f"alpha_{r}"] = None if missing else -0.01 * (j + 1) - 0.1 * mu
            point[f"omega_stab_{r}"] = None if missing else 0.3 + 0.1 * j
        points.append(point)
    return {"label": "boxbeam-mb", "dir": "sweeps/boxbeam-mb", "case": "mb.toml", "condition": "",
            "program": "rotoropt 0.1.0 (commit test)",
            "parameters": [{"key": "flight.advance_ratio", "values": mus}], "columns": columns,
            "points": points}


def test_multiblade_sweep_columns_are_split_by_type():
    """The blade-frame roots, the multiblade ones (label, type, column) and the fixed-frame states of a
    sweep's alpha_ columns."""
    namespace = {}
    exec((REPORT / "report_sweep.py").read_text(encoding="utf-8"), namespace)
    split = namespace["split_roots"]
    assert split(["1L", "1F"]) == (["1L", "1F"], [])
    blade, multiblade = split(["1L", "1L_collective", "1L_progressive2", "1L_differential", "lambda0"])
    assert blade == ["1L"]
    assert multiblade == [("1L", "collective", "1L_collective"), ("1L", "progressive2", "1L_progressive2"),
                          ("1L", "differential", "1L_differential"), ("lambda0", "fixed", "lambda0")]
    assert split(["1L_collective2"]) == (["1L_collective2"], [])  # no harmonic on a collective


@needs_chromium
def test_multiblade_sweep_figure_and_page(tmp_path):
    data = tmp_path / "data.json"
    data.write_text(json.dumps({"format": "rotoropt-report-data", "version": 1, "kind": "sweep",
                                "sweeps": [synthetic_multiblade_sweep()]}))
    out = tmp_path / "out"
    out.mkdir()
    result = run_figures(data, out)
    assert result.returncode == 0, result.stderr
    names = SWEEP_FIGURES + ["sweep_multiblade"]
    printed = [pathlib.Path(p).name for p in result.stdout.split("\n")[:-1]]
    assert printed == [f"{n}.{ext}" for n in names for ext in ("png", "svg")] + ["index.html"]
    assert matplotlib.image.imread(out / "sweep_multiblade.png").shape[1] > 500
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "<th>&alpha;<sub>1F</sub> regressive</th>" in page
    assert "<th>&alpha;<sub>lambda0</sub> fixed</th>" in page
    assert not re.search(r"\bnan\b", page, re.IGNORECASE)
    shot = tmp_path / "multiblade.png"
    page = browser.check_page(out / "index.html", shot)
    assert [i["src"] for i in page["images"]] == [f"{n}.svg" for n in names]
    for image in page["images"]:
        assert image["complete"] and image["naturalWidth"] > 0, image
    assert page["console_errors"] == [] and page["exceptions"] == [] and page["failed_requests"] == []


@pytest.mark.parametrize("edit, key, problem", [
    (lambda d: d.update(sweeps=[]), "sweeps", "no sweeps"),
    (lambda d: d["sweeps"][0]["points"][2].pop("status"), "sweeps[0].points[2].status", "missing"),
    (lambda d: d["sweeps"][1]["points"][0].update({"trim.CW_over_sigma": None}), "sweeps[1].points[0]",
     "a parameter value is missing or not a finite number"),
    (lambda d: d["sweeps"][0].update(parameters=[]), "sweeps[0].parameters", "no parameters"),
])
def test_bad_sweep_data_names_the_key(tmp_path, edit, key, problem):
    data = copy.deepcopy(synthetic_sweep_data())
    edit(data)
    path, out, result = bad_data_case(tmp_path, data)
    assert result.returncode == 2
    assert result.stderr == f"error: {path}: {key}: {problem}\n"
    assert not out.exists()
