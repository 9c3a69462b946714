"""rotoropt.study's multistart kind (docs/studies.md, "Multi-start"): the Latin-hypercube starts lie within
the side constraints, one in each of n strata per variable, the same for the same seed; each row of
results.csv is what a direct rotoropt.optimize(case, dir, start=x) of that start gives (the reference,
run here); best.toml re-analysed by `rotoropt analyze` gives the best row's J; bad study input is one
line naming the file and the key, exit 2."""
import csv
import json

import numpy as np
import pytest

from conftest import ROOT, run_cli, run_study as study

pytest.importorskip("distributed", reason="rotoropt.study runs on Dask: apt-get install python3-distributed")
pytest.importorskip("scipy.stats", reason="the multistart's Latin hypercube: apt-get install python3-scipy")

import rotoropt  # noqa: E402  (after conftest put the build's package on the path)
from rotoropt.study import multistart  # noqa: E402

STARTS, SEED = 3, 11


def small_case_text():
    # Box-beam case 3 (every kind of constraint) over four variables, m_ns and t_h on the two outer
    # elements, a 1 % lag-damping margin (the initial design meets it, alpha_1L = -0.0124; the case's
    # 2 % is out of these variables' reach) and four iterations: a start takes a few seconds.
    text = (ROOT / "cases/boxbeam-case3.toml").read_text()
    assert "max_iterations = 40" in text and "margin = 0.02" in text
    text = text.replace("max_iterations = 40", "max_iterations = 4").replace("margin = 0.02", "margin = 0.01")
    return text + '\n[design_variables]\nnames = ["m_ns", "t_h"]\nelements = [4, 5]\n'


@pytest.fixture(scope="module")
def case_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("case") / "case3-small.toml"
    path.write_text(small_case_text())
    return path


def write_study(path, case, **keys):
    lines = [f'case = "{case}"', 'kind = "multistart"']
    lines += [f"{k} = {json.dumps(v)}" for k, v in keys.items()]
    path.write_text("\n".join(lines) + "\n")
    return path




@pytest.fixture(scope="module")
def multistart_run(case_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("multistart")
    spec = write_study(d / "study.toml", case_path, starts=STARTS, seed=SEED)
    out = d / "out"
    p = study(spec, "--out", out, "--workers", "2")
    assert p.returncode == 0, p.stderr
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {"out": out, "rows": rows, "log": p.stderr, "seconds": p.seconds,
            "study": json.loads((out / "study.json").read_text())}


def test_the_starts_are_a_latin_hypercube_within_the_bounds():
    case = rotoropt.Case.load(str(ROOT / "cases/boxbeam-case3.toml"))
    lower, upper = case.bounds
    for n in (3, 16):
        x = multistart.latin_hypercube_starts(lower, upper, n, SEED)
        assert x.shape == (n, lower.size)
        assert np.all((x >= lower) & (x <= upper))
        # Each variable's n starts in n distinct strata of width (upper - lower)/n.
        strata = np.floor((x - lower) / (upper - lower) * n).astype(int)
        for j in range(lower.size):
            assert sorted(strata[:, j]) == list(range(n)), j
        np.testing.assert_array_equal(x, multistart.latin_hypercube_starts(lower, upper, n, SEED))
        assert not np.array_equal(x, multistart.latin_hypercube_starts(lower, upper, n, SEED + 1))


def test_each_row_is_the_direct_optimization_from_its_start(multistart_run, case_path, tmp_path):
    rows, doc = multistart_run["rows"], multistart_run["study"]
    case = rotoropt.Case.load(str(case_path))
    names = case.names
    lower, upper = case.bounds
    starts = multistart.latin_hypercube_starts(lower, upper, STARTS, SEED)
    J0 = case.analyze()["functions"]["objective"]
    assert [int(r["start"]) for r in rows] == list(range(STARTS))
    assert doc["kind"] == "multistart" and doc["size"] == STARTS and doc["unit"] == "starts"
    assert doc["variables"] == names and doc["seed"] == SEED and doc["starts"] == STARTS
    assert doc["J0"] == J0
    assert doc["constraints"] == case.constraints()
    functions = [f for f in case.analyze()["functions"] if f != "objective"]
    assert doc["columns"] == (["start", "status", "exit_status", "message", "feasible", "max_violation",
                               "iterations", "analyses", "J_start", "J", "J_over_J0"] + functions + ["active"]
                              + [f"start:{n}" for n in names] + [f"optimum:{n}" for n in names])
    statuses = {0: "ok", 4: "iteration_limit", 5: "infeasible"}
    for i, row in enumerate(rows):
        x = starts[i]
        assert [float(row[f"start:{n}"]) for n in names] == list(x)
        # The reference: the optimization from this start, directly, and the analysis of its optimum.
        r = rotoropt.optimize(case, str(tmp_path / f"start{i}"), start=x)
        h = r["history"]
        assert h["start"] == list(x)
        assert row["status"] == statuses[r["exit_status"]] and int(row["exit_status"]) == r["exit_status"]
        assert row["message"] == h["message"]
        assert row["feasible"] == ("true" if h["kept"]["feasible"] else "false")
        assert float(row["max_violation"]) == h["kept"]["max_violation"]
        assert int(row["iterations"]) == h["counts"]["iterations"]
        assert int(row["analyses"]) == h["counts"]["analyses"]
        assert float(row["J_start"]) == h["iterations"][0]["objective"]
        assert [float(row[f"optimum:{n}"]) for n in names] == h["x"]
        f = case.analyze(np.array(h["x"]))["functions"]
        assert float(row["J"]) == f["objective"]
        assert float(row["J_over_J0"]) == f["objective"] / J0
        for name in functions:
            assert float(row[name]) == f[name], name
        # J at the start is J of an analysis there (the first iterate is the start).
        assert float(row["J_start"]) == pytest.approx(case.analyze(x)["functions"]["objective"], rel=1e-12)


def test_best_toml_is_the_best_feasible_start_reanalysed(multistart_run):
    rows, doc, out = multistart_run["rows"], multistart_run["study"], multistart_run["out"]
    feasible = [r for r in rows if r["feasible"] == "true"]
    assert feasible, "no start of the small case ended feasible"
    best = min(feasible, key=lambda r: (float(r["J"]), int(r["start"])))
    assert doc["best"]["start"] == int(best["start"])
    assert doc["best"]["J"] == float(best["J"])
    assert doc["best"]["rechecked"] is True and doc["best"]["violations"] == []
    analysed = json.loads(run_cli("analyze", out / "best.toml", "--json", "-").stdout)
    # optimum.toml writes x exactly, except a value within 1e-9 of its range from a bound (written as it).
    assert analysed["objective"] == pytest.approx(float(best["J"]), rel=1e-8)
    written = rotoropt.Case.load(str(out / "best.toml"))
    x = np.array([float(best[f"optimum:{n}"]) for n in written.names])
    lower, upper = written.bounds
    assert np.all(np.abs(written.design - x) <= 1e-9 * (upper - lower))
    log = multistart_run["log"]
    assert f"the best start is {best['start']}" in log
    assert f"feasible starts of {STARTS}" in log and "re-check" in log and "passed" in log


def test_a_bad_start_is_a_bad_input_row(case_path):
    case = rotoropt.Case.load(str(case_path), text=case_path.read_text())
    row = multistart.run_start(case, [1e9] * len(case.names), None, None)
    assert row["status"] == "bad_input" and row["exit_status"] == 2
    assert row["message"].startswith(f"start: {case.names[0]} = ") and "outside its bounds" in row["message"]


def test_a_case_loaded_from_text_is_optimized_without_its_file(case_path, tmp_path):
    # A worker on another machine: the case's path does not exist there, its text travels.
    case = rotoropt.Case.load(str(tmp_path / "elsewhere" / "case.toml"), text=case_path.read_text())
    x = multistart.latin_hypercube_starts(*case.bounds, 1, SEED)[0]
    r = rotoropt.optimize(case, str(tmp_path / "run"), start=x)
    assert r["exit_status"] in (0, 4, 5)
    assert (tmp_path / "run" / "optimum.toml").read_text().count("[design_variables]") == 1


@pytest.mark.parametrize("keys, key", [
    ({"starts": 0, "seed": 1}, "starts"),
    ({"starts": 3, "seed": -1}, "seed"),
    ({"starts": 3, "seed": 1, "optimizer": "x"}, "optimizer"),
    ({"starts": 3, "seed": 1, "condition": "cruise"}, "condition"),
    ({"seed": 1}, "starts"),
])
def test_bad_input_is_one_line_naming_file_and_key(tmp_path, case_path, keys, key):
    spec = write_study(tmp_path / "bad.toml", case_path, **keys)
    p = study(spec, "--out", tmp_path / "out", timeout=60)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {spec}: {key}: "), p.stderr
    assert not (tmp_path / "out").exists()


def test_the_start_is_part_of_the_recorders_key(case_path, tmp_path):
    # --resume of a run from one start must not replay it for another; the same start finds it finished.
    case = rotoropt.Case.load(str(case_path))
    a, b = multistart.latin_hypercube_starts(*case.bounds, 2, SEED)
    out = str(tmp_path / "run")
    first = rotoropt.optimize(case, out, start=a)
    with pytest.raises(rotoropt.InputError):
        rotoropt.optimize(case, out, resume=True, start=b)
    with pytest.raises(rotoropt.InputError):
        rotoropt.optimize(case, out, resume=True)  # nor for the initial design
    again = rotoropt.optimize(case, out, resume=True, start=a)
    assert "the run is finished" in again["log"]
    assert again["history"] == first["history"]
