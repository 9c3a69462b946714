"""The Monte Carlo study (docs/studies.md, "Monte Carlo"): its factors are the documented draws
(numpy.random.default_rng(seed), 1 + sigma z per sample, property and element), recomputed here; each
row is the analysis of the case with that sample's [blade.property_factors], run here in the test's
own process; the same seed gives the same samples whatever the workers and batches; study.json's
fractions are those of the rows and the constraints; zero scatter is the nominal blade; bad input is
one line naming the file and the key, exit 2."""
import csv
import json
import math

import pytest

from conftest import ROOT, run_study as study

pytest.importorskip("distributed", reason="rotoropt.study runs on Dask: apt-get install python3-distributed")
np = pytest.importorskip("numpy")

import rotoropt  # noqa: E402  (conftest puts BUILD/python on the path)

CASE = ROOT / "cases/boxbeam-case3.toml"
GENERIC = ROOT / "cases/generic.toml"
# The order of the draws (docs/studies.md): every property gets its z, scattered or not.
ORDER = ["mass", "EIy", "EIz", "GJ", "b_s", "h_s", "t_b", "t_h"]
SCATTER = {"EIy": 0.03, "EIz": 0.03, "GJ": [0.05, 0.04, 0.03, 0.02, 0.01], "t_h": 0.02}
SEED = 11


def write_study(path, samples, seed, scatter, case=CASE, batch=None):
    lines = [f'case = "{case}"', 'kind = "montecarlo"', f"samples = {samples}", f"seed = {seed}"]
    if batch:
        lines.append(f"batch = {batch}")
    lines.append("[scatter]")
    lines += [f"{k} = {json.dumps(v)}" for k, v in scatter.items()]
    path.write_text("\n".join(lines) + "\n")
    return path




def read_rows(out):
    with open(out / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def run(tmp_path, name, samples, seed, scatter, workers=2, batch=None):
    out = tmp_path / name
    p = study(write_study(tmp_path / f"{name}.toml", samples, seed, scatter, batch=batch), "--out", out,
              "--workers", workers)
    assert p.returncode == 0, p.stderr
    return out, read_rows(out), json.loads((out / "study.json").read_text()), p


def expected_factors(samples, seed, scatter, elements=5):
    """The documented draws, independently of the module: {(property, element from 1): [factor per sample]}."""
    z = np.random.default_rng(seed).standard_normal((samples, len(ORDER), elements))
    out = {}
    for name, sigma in scatter.items():
        s = np.asarray(sigma if isinstance(sigma, list) else [sigma] * elements, dtype=float)
        f = np.clip(1.0 + s * z[:, ORDER.index(name), :], 0.5, 1.5)
        for e in range(elements):
            out[(name, e + 1)] = f[:, e]
    return out


def analysis_of(row, scatter):
    """The analysis, here, of the case with the row's factors as a [blade.property_factors] table."""
    table = "\n[blade.property_factors]\n"
    for name in scatter:
        table += f"{name} = [{', '.join(row[f'factor:{name}[{e}]'] for e in range(1, 6))}]\n"
    return rotoropt.Case.load(str(CASE), text=CASE.read_text() + table).analyze()["functions"]


def close(a, b, rel=1e-12):
    return math.isclose(a, b, rel_tol=rel, abs_tol=rel * 1e-3)


@pytest.fixture(scope="module")
def mc(tmp_path_factory):
    return run(tmp_path_factory.mktemp("mc"), "mc", 12, SEED, SCATTER)


def test_rows_are_the_documented_draws_and_their_analyses(mc):
    out, rows, doc, p = mc
    assert [r["sample"] for r in rows] == [str(i) for i in range(12)]
    header = list(rows[0])
    assert header[:5] == ["sample", "status", "exit_status", "message", "J"]
    factor_columns = [f"factor:{k}[{e}]" for k in SCATTER for e in range(1, 6)]
    assert header[-len(factor_columns):] == factor_columns and header[-len(factor_columns) - 1] == "violated"
    assert doc["columns"] == header and doc["samples"] == 12 and doc["seed"] == SEED
    assert doc["scatter"] == {k: (v if isinstance(v, list) else [v] * 5) for k, v in SCATTER.items()}
    want = expected_factors(12, SEED, SCATTER)
    for (name, e), f in want.items():
        assert [float(r[f"factor:{name}[{e}]"]) for r in rows] == list(f), (name, e)
    for r in rows:
        assert r["status"] == "ok" and r["exit_status"] == "0" and r["message"] == "", r
        functions = analysis_of(r, SCATTER)
        assert close(float(r["J"]), functions["objective"])
        names = [k for k in functions if k != "objective"]
        assert header[5:5 + len(names)] == names
        for k in names:
            assert close(float(r[k]), functions[k]), (r["sample"], k)
    # The scatter moves the blade: J spreads.
    js = [float(r["J"]) for r in rows]
    assert max(js) - min(js) > 1e-3 * abs(np.mean(js))
    print(f"montecarlo, 12 samples of boxbeam-case3, 2 workers: {p.seconds:.1f} s")


def test_fractions_are_those_of_the_rows_and_the_constraints(mc):
    out, rows, doc, p = mc
    constraints = rotoropt.Case.load(str(CASE)).constraints()
    assert doc["constraints"] == constraints and len(constraints) >= 7
    ok = [r for r in rows if r["status"] == "ok"]
    any_violated = 0
    for r in ok:
        names = [c["name"] for c in constraints
                 if (float(r[c["function"]]) - c["bound"] if c["upper"] else c["bound"] - float(r[c["function"]]))
                 / c["scale"] > 0]
        assert r["violated"] == "; ".join(names)
        any_violated += bool(names)
    for c in constraints:
        n = sum(((float(r[c["function"]]) - c["bound"]) if c["upper"] else (c["bound"] - float(r[c["function"]])))
                / c["scale"] > 0 for r in ok)
        assert doc["fractions"][c["name"]] == n / len(ok), c["name"]
    assert doc["violating_any"] == any_violated / len(ok)
    nominal = rotoropt.Case.load(str(CASE)).analyze()["functions"]
    assert doc["nominal"] == nominal
    js = np.array([float(r["J"]) for r in ok])
    assert close(doc["spread"]["J"]["mean"], js.mean()) and close(doc["spread"]["J"]["std"], js.std())
    assert close(doc["spread"]["J"]["p05"], np.percentile(js, 5))
    assert "of the samples violate" in p.stderr and "J over the 12 ok samples" in p.stderr


def test_the_same_seed_gives_the_same_samples_whatever_the_workers(mc, tmp_path):
    """The first samples of a study are those of a smaller study of the same seed, on one worker in
    tasks of one sample; another seed draws others."""
    _, rows, _, _ = mc
    _, again, _, _ = run(tmp_path, "again", 4, SEED, SCATTER, workers=1, batch=1)
    assert again == rows[:4]
    other = expected_factors(4, SEED + 1, SCATTER)
    assert list(other[("EIy", 1)]) != [float(r["factor:EIy[1]"]) for r in rows[:4]]


def test_zero_scatter_is_the_nominal_blade(tmp_path):
    _, rows, doc, _ = run(tmp_path, "zero", 3, 5, {"EIy": 0.0, "b_s": [0.0] * 5}, workers=1)
    nominal = rotoropt.Case.load(str(CASE)).analyze()["functions"]
    for r in rows:
        assert all(r[f"factor:{k}[{e}]"] == "1.0" for k in ("EIy", "b_s") for e in range(1, 6))
        assert float(r["J"]) == nominal["objective"]
        for k, v in nominal.items():
            if k != "objective":
                assert float(r[k]) == v, k
    assert set(doc["fractions"].values()) <= {0.0, 1.0}  # every sample the same blade


@pytest.mark.parametrize("body, key, problem", [
    ('samples = 0\n[scatter]\nEIy = 0.03\n', "samples", "positive integer"),
    ('[scatter]\nEIy = 0.03\n', "samples", "missing"),
    ('samples = 4\nseed = -1\n[scatter]\nEIy = 0.03\n', "seed", "integer >= 0"),
    ('samples = 4\n[scatter]\nEIy = -0.1\n', "scatter.EIy", "must be in [0, 0.2]"),
    ('samples = 4\n[scatter]\nEIy = [0.03, 0.3, 0.0, 0.0, 0.0]\n', "scatter.EIy", "must be in [0, 0.2]"),
    ('samples = 4\n[scatter]\nEA = 0.03\n', "scatter.EA", "unknown property"),
    ('samples = 4\n[scatter]\n', "scatter", "at least one"),
    ('samples = 4\n', "scatter", "missing"),
    ('samples = 4\n[scatter]\nEIy = [0.03, 0.03]\n', "scatter.EIy", "expected 5 values"),
    ('samples = 4\nparameters = 1\n[scatter]\nEIy = 0.03\n', "parameters", "a key of kind = 'sweep'"),
])
def test_bad_input_is_one_line_naming_the_file_and_key(tmp_path, body, key, problem):
    path = tmp_path / "study.toml"
    path.write_text(f'case = "{CASE}"\nkind = "montecarlo"\n' + body)
    p = study(path, "--out", tmp_path / "out")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith(f"error: {path}: {key}: ") and problem in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


def test_a_box_dimension_on_a_generic_case_and_a_case_with_factors_are_refused(tmp_path):
    path = write_study(tmp_path / "generic.toml", 4, 0, {"b_s": 0.02}, case=GENERIC)
    p = study(path, "--out", tmp_path / "out")
    assert p.returncode == 2, p.stderr
    assert p.stderr.strip().splitlines() == [p.stderr.strip()]
    assert p.stderr.startswith(f"error: {path}: scatter.b_s: a box dimension: only for a box-beam case"), p.stderr
    factored = tmp_path / "factored.toml"
    factored.write_text(CASE.read_text() + "\n[blade.property_factors]\nEIy = 1.1\n")
    path = write_study(tmp_path / "f.toml", 4, 0, {"EIy": 0.02}, case=factored)
    p = study(path, "--out", tmp_path / "out")
    assert p.returncode == 2 and f"error: {path}: case: " in p.stderr and "blade.property_factors" in p.stderr
    assert not (tmp_path / "out").exists()
