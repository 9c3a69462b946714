"""`rotoropt report DIR` of a study of `python3 -m rotoropt.study` (docs/report.md, "Studies"): a
multi-start and a Monte Carlo written here by the study contract with values computed in the test, so
that every number the page states (the best start, its J/J0, each constraint's violated fraction) is
checked against the test's own computation; the pages checked in headless Chromium; a sweep study said
to be a study; bad or inconsistent study files one line naming the file, exit 2, nothing written."""
import csv
import html
import io
import json
import os
import re
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import pytest  # noqa: E402

import browser  # noqa: E402
from conftest import BUILD, ROOT, run_cli  # noqa: E402

SHOTS = BUILD / "report-check"
FUNCTIONS = ["Fx4", "Fy4", "Fz4", "Mx4", "My4", "Mz4", "theta0", "autorotation", "omega_1L", "omega_1F",
             "omega_1T", "alpha_1L", "alpha_1F", "alpha_1T"]
CONSTRAINTS = [
    {"name": "alpha_1L <= -0.02", "function": "alpha_1L", "bound": -0.02, "upper": True, "scale": 0.01},
    {"name": "alpha_1T <= -0.01", "function": "alpha_1T", "bound": -0.01, "upper": True, "scale": 0.01},
    {"name": "omega_1F >= 1.08", "function": "omega_1F", "bound": 1.08, "upper": False, "scale": 1.08},
]


def cell(v):
    return "" if v is None else repr(v) if isinstance(v, float) else str(v)


def write_study(d, kind, size, columns, rows, extra):
    """DIR/results.csv (Python's csv module, "\n") and DIR/study.json by the study contract."""
    d.mkdir(parents=True, exist_ok=True)
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    for r in rows:
        writer.writerow([cell(r.get(c)) for c in columns])
    (d / "results.csv").write_text(text.getvalue())
    ok = sum(r["status"] == "ok" for r in rows)
    doc = {"format": "rotoropt-study", "format_version": 1, "kind": kind, "study": f"studies/{d.name}.toml",
           "case": "cases/boxbeam.toml", "unit": "starts" if kind == "multistart" else "samples", "size": size,
           "ok": ok, "failed": size - ok, "columns": columns, **extra}
    (d / "study.json").write_text(json.dumps(doc, indent=1))
    return doc


# ---------------------------------------------------------------- a multi-start of 5 starts

QUANTITIES = ["b_s", "h_s", "t_b", "t_h", "m_ns"]
ELEMENTS = 3
VARIABLES = [f"{q}[{k}]" for q in QUANTITIES for k in range(1, ELEMENTS + 1)]
LOWER = {"b_s": 4.0, "h_s": 1.0, "t_b": 0.05, "t_h": 0.05, "m_ns": 0.0}
UPPER = {"b_s": 12.0, "h_s": 3.0, "t_b": 0.5, "t_h": 0.5, "m_ns": 0.1}
J0 = 0.0016


def design(seed):
    """A design inside the bounds, known from the seed."""
    return {v: LOWER[v[:v.index("[")]] + (UPPER[v[:v.index("[")]] - LOWER[v[:v.index("[")]])
            * ((seed * 0.37 + i * 0.113) % 1.0) for i, v in enumerate(VARIABLES)}


# start: (status, exit status, feasible, J/J0, message); start 2 is the lowest J but infeasible.
STARTS = [("ok", 0, True, 0.61, "NLopt: relative change of J below the tolerance"),
          ("ok", 0, True, 0.43, 'NLopt: "roundoff", stopped'),
          ("infeasible", 5, False, 0.30, "no feasible point, kept the least infeasible"),
          ("no_convergence", 3, None, None, "trim did not converge at the start, 40 iterations"),
          ("iteration_limit", 4, True, 0.72, "40 iterations")]


def multistart_study(d):
    columns = ["start", "status", "exit_status", "message", "feasible", "max_violation", "iterations", "analyses",
               "J_start", "J", "J_over_J0", *FUNCTIONS, "active", *[f"start:{v}" for v in VARIABLES],
               *[f"optimum:{v}" for v in VARIABLES]]
    rows = []
    for i, (status, code, feasible, ratio, message) in enumerate(STARTS):
        r = {"start": i, "status": status, "exit_status": code, "message": message}
        r.update({f"start:{v}": x for v, x in design(i).items()})
        if ratio is not None:
            r.update({"feasible": "true" if feasible else "false", "max_violation": -0.001 if feasible else 0.4,
                      "iterations": 10 + i, "analyses": 12 + i, "J_start": J0 * (1.1 + 0.1 * i), "J": J0 * ratio,
                      "J_over_J0": ratio, "active": "alpha_1L <= -0.02; omega_1F >= 1.08" if i == 1 else ""})
            r.update({f: 0.001 * (k + 1) for k, f in enumerate(FUNCTIONS)})
            r.update({f"optimum:{v}": x for v, x in design(10 + i).items()})
        rows.append(r)
    # The best: the feasible ok start of the lowest J (start 1), computed here.
    best = min((r for r in rows if r.get("feasible") == "true" and r["status"] == "ok"), key=lambda r: r["J"])
    extra = {"variables": VARIABLES, "lower": [LOWER[v[:v.index("[")]] for v in VARIABLES],
             "upper": [UPPER[v[:v.index("[")]] for v in VARIABLES], "constraints": CONSTRAINTS[::2], "J0": J0,
             "seed": 7, "starts": len(rows),
             "best": {"start": best["start"], "J": best["J"], "J_over_J0": best["J_over_J0"], "rechecked": True,
                      "violations": []}}
    return write_study(d, "multistart", len(rows), columns, rows, extra), rows, best


def check_in_chromium(out, shot, figures):
    for name in figures:
        png = matplotlib.image.imread(out / f"{name}.png")
        assert png.shape[0] > 300 and png.shape[1] > 800, name
        assert (out / f"{name}.svg").read_text().lstrip().startswith("<?xml"), name
    page_html = (out / "index.html").read_text()
    assert "http://" not in page_html and "https://" not in page_html
    assert not re.search(r"\bnan\b", page_html, re.IGNORECASE)
    if not os.path.exists(browser.CHROMIUM) and os.environ.get("CI") != "true":
        pytest.skip(f"{browser.CHROMIUM} is missing")
    SHOTS.mkdir(exist_ok=True)
    page = browser.check_page(out / "index.html", SHOTS / shot)
    assert [i["src"] for i in page["images"]] == [f"{n}.svg" for n in figures]
    for image in page["images"]:
        assert image["complete"] and image["naturalWidth"] > 0, image
    assert page["console_errors"] == [] and page["exceptions"] == [] and page["failed_requests"] == []
    return page_html


def test_report_of_a_multistart(tmp_path):
    d = tmp_path / "ms"
    _, rows, best = multistart_study(d)
    out = tmp_path / "report"
    p = run_cli("report", d, "--out", out)
    assert p.stdout.strip().endswith(str(out / "index.html")) and "multistart study" in p.stdout
    data = json.loads((out / "data.json").read_text())
    assert data["kind"] == "multistart" and len(data["study"]["rows"]) == 5
    # The CSV's quoted message (a comma and quotes) read back whole.
    assert data["study"]["rows"][1]["message"] == STARTS[1][4]
    page = check_in_chromium(out, "multistart.png", ["multistart_optima", "multistart_design"])
    # The best line in the test's own numbers: start 1, not the lower-J infeasible start 2.
    assert best["start"] == 1
    said = (f"The best of the 5 starts is start 1: J/J<sub>0</sub> = {best['J_over_J0']:.4g} "
            f"(J = {best['J']:.4g}); 3 of the 5 starts ended feasible. Its re-check (best.toml analysed "
            "again) passed.")
    assert said in page
    # One row per start (the failed start's message below it), the best marked.
    table = page[page.index("<h2>Starts</h2>"):]
    assert table.count("<tr") == 1 + 5 + 3  # header, starts, the three non-ok starts' messages
    assert ">1 &#9733; best</td>" in table and html.escape(STARTS[1][4]) not in table  # an ok start's message: none
    assert html.escape(STARTS[3][4]) in table
    for status, _, _, ratio, _ in STARTS:
        assert status in table
        if ratio is not None:
            assert f"<td>{ratio:.4g}</td>" in table
    assert "alpha_1L &lt;= -0.02; omega_1F &gt;= 1.08" in table

    # No feasible start: best null, said in red, the design figure not drawn (the page says so).
    d2 = tmp_path / "none"
    doc, _, _ = multistart_study(d2)
    text = (d2 / "results.csv").read_text().replace(",true,", ",false,")
    (d2 / "results.csv").write_text(text)
    doc["best"] = None
    (d2 / "study.json").write_text(json.dumps(doc))
    run_cli("report", d2, "--out", tmp_path / "none-report")
    page = (tmp_path / "none-report/index.html").read_text()
    assert '<div id="best" class="warning">No start of the 5 reached a feasible optimum' in page
    assert "Not drawn: Design variables" in page and not (tmp_path / "none-report/multistart_design.png").exists()


# ---------------------------------------------------------------- a Monte Carlo of 20 samples

def montecarlo_study(d):
    columns = ["sample", "status", "exit_status", "message", "J", *FUNCTIONS, "violated",
               *[f"factor:EI_lag[{k}]" for k in (1, 2, 3)]]
    rows = []
    for k in range(20):
        r = {"sample": k, "status": "ok", "exit_status": 0, "message": ""}
        r.update({f"factor:EI_lag[{e}]": 1.0 + 0.01 * ((k * e) % 7 - 3) for e in (1, 2, 3)})
        if k == 7:
            r.update(status="no_convergence", exit_status=3, message="trim: no convergence in 40 iterations")
        else:
            r.update({f: 0.001 * (j + 1) for j, f in enumerate(FUNCTIONS)})
            r.update(J=0.0015 + 0.00002 * k, alpha_1L=-0.0305 + 0.002 * k, alpha_1T=-0.0151 + 0.0007 * ((k * 3) % 11),
                     omega_1F=1.0505 + 0.005 * k)
            r["violated"] = "; ".join(c["name"] for c in CONSTRAINTS if violated(c, r[c["function"]]))
        rows.append(r)
    ok = [r for r in rows if r["status"] == "ok"]
    fractions = {c["name"]: sum(violated(c, r[c["function"]]) for r in ok) / len(ok) for c in CONSTRAINTS}
    extra = {"constraints": CONSTRAINTS, "scatter": {"EI_lag": [0.05, 0.05, 0.08]}, "seed": 3, "samples": 20,
             "nominal": {"J": 0.00168, "alpha_1L": -0.0125, "alpha_1T": -0.012, "omega_1F": 1.09},
             "fractions": fractions, "violating_any": sum(bool(r["violated"]) for r in ok) / len(ok)}
    return write_study(d, "montecarlo", len(rows), columns, rows, extra), rows


def violated(c, f):
    """The contract's violation, computed here: (upper ? f - bound : bound - f) / scale > 0."""
    return ((f - c["bound"]) if c["upper"] else (c["bound"] - f)) / c["scale"] > 0


def test_report_of_a_montecarlo(tmp_path):
    d = tmp_path / "mc"
    doc, rows = montecarlo_study(d)
    out = tmp_path / "report"
    run_cli("report", d, "--out", out)
    page = check_in_chromium(out, "montecarlo.png", ["montecarlo_objective", "montecarlo_damping"])
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == 19
    # alpha_1L = -0.0305 + 0.002 k > -0.02 for k >= 6: 13 of the 19 ok samples (k = 7 failed).
    counts = {"alpha_1L <= -0.02": 13, "alpha_1T <= -0.01": sum(-0.0151 + 0.0007 * ((k * 3) % 11) > -0.01
                                                                   for k in range(20) if k != 7),
              "omega_1F >= 1.08": 6}
    for c in CONSTRAINTS:
        count = counts[c["name"]]
        assert doc["fractions"][c["name"]] == count / 19
        said = f"{100 * (count / 19):.3g} % of the 19 sampled blades violate {html.escape(c['name'])}"
        assert said in page, said
        assert f"<td>{count} of 19</td><td>{100 * (count / 19):.3g} %</td>" in page
    any_count = sum(any(violated(c, r[c["function"]]) for c in CONSTRAINTS) for r in ok)
    assert f"{100 * (any_count / 19):.3g} % of the 19 sampled blades violate at least one constraint" in page
    assert "1 of the 20 samples failed (no analysis): it is not counted" in page
    assert "trim: no convergence in 40 iterations" in page
    data = json.loads((out / "data.json").read_text())
    assert [f["count"] for f in data["study"]["fractions"]] == [counts[c["name"]] for c in CONSTRAINTS]

    # Without [optimization] constraints: no fraction, no damping figure (the page says so).
    edit_json(d, lambda s: s.update(constraints=[], fractions={}, violating_any=0.0))
    edit_csv(d, lambda ls: [ls[0], *[re.sub(r",(alpha|omega)_1. [<>]=[^,]*,", ",,", x) for x in ls[1:]]])
    run_cli("report", d, "--out", tmp_path / "plain")
    page = (tmp_path / "plain/index.html").read_text()
    assert "the case has no [optimization] constraints: no fraction to give" in page
    assert "Not drawn: Histograms of the constrained roots" in page
    assert not (tmp_path / "plain/montecarlo_damping.png").exists()


# ---------------------------------------------------------------- a sweep study, and bad input

def test_a_sweep_study_is_drawn_as_a_sweep_and_said_to_be_a_study(tmp_path):
    d = tmp_path / "sw"
    run_cli("sweep", "cases/boxbeam.toml", "--parameter", "flight.advance_ratio=0.2,0.3", "--out", d,
            "--threads", "2")
    sweep = json.loads((d / "sweep.json").read_text())
    doc = {"format": "rotoropt-study", "format_version": 1, "kind": "sweep", "study": "studies/sw.toml",
           "case": "cases/boxbeam.toml", "unit": "points", "size": 2, "ok": 2, "failed": 0,
           "columns": sweep["columns"], "parameters": sweep["parameters"], "condition": ""}
    (d / "study.json").write_text(json.dumps(doc))
    run_cli("report", d, "--out", tmp_path / "r")
    page = (tmp_path / "r/index.html").read_text()
    assert "rotoropt sweep report" in page
    assert ("sw is a study of <code>python3 -m rotoropt.study</code> (kind sweep, studies/sw.toml): 2 points, "
            "2 ok, 0 failed.") in page
    doc["size"], doc["failed"] = 3, 1
    (d / "study.json").write_text(json.dumps(doc))
    p = run_cli("report", d, "--out", tmp_path / "never", check=False)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and f"{d / 'study.json'}: size 3" in p.stderr
    assert not (tmp_path / "never").exists()


def test_the_report_of_a_sweep_study_run_by_the_driver(tmp_path):
    """The real driver's sweep study (study.json, sweep.json, results.csv): its report says it is one."""
    pytest.importorskip("distributed", reason="rotoropt.study runs on Dask: apt-get install python3-distributed")
    study = tmp_path / "grid.toml"
    study.write_text(f'case = "{ROOT / "cases/boxbeam.toml"}"\nkind = "sweep"\n[parameters]\n'
                     'flight.flight_speed = [0.1, 0.2]\n')
    out = tmp_path / "grid"
    subprocess.run(["/usr/bin/python3", "-m", "rotoropt.study", study, "--out", out, "--workers", "1"], check=True,
                   capture_output=True, timeout=300, env=dict(os.environ, PYTHONPATH=str(BUILD / "python")))
    run_cli("report", out)
    page = (out / "report/index.html").read_text()
    assert (f"grid is a study of <code>python3 -m rotoropt.study</code> (kind sweep, {html.escape(str(study))}): "
            "2 points, 2 ok, 0 failed.") in page


def edit_csv(d, change):
    lines = (d / "results.csv").read_text().split("\n")
    (d / "results.csv").write_text("\n".join(change(lines)))


def edit_json(d, change):
    doc = json.loads((d / "study.json").read_text())
    change(doc)
    (d / "study.json").write_text(json.dumps(doc))


def drop_column(d, name):
    """results.csv and study.json's columns without `name` (the cells of an unquoted row only)."""
    doc = json.loads((d / "study.json").read_text())
    j = doc["columns"].index(name)
    rows = list(csv.reader(io.StringIO((d / "results.csv").read_text())))
    text = io.StringIO()
    csv.writer(text, lineterminator="\n").writerows([r[:j] + r[j + 1:] for r in rows])
    (d / "results.csv").write_text(text.getvalue())
    edit_json(d, lambda doc: doc["columns"].pop(j))


BAD = [  # (name, kind, change, the file named, the problem)
    ("fraction", "mc", lambda d: edit_json(d, lambda s: s["fractions"].update({"alpha_1L <= -0.02": 0.5})),
     "study.json", "fractions: alpha_1L <= -0.02: 0.5, but 13 of the 19 ok samples of results.csv violate it"),
    ("violating_any", "mc", lambda d: edit_json(d, lambda s: s.update(violating_any=0.1)), "study.json",
     "violating_any: 0.1, but"),
    ("kind", "mc", lambda d: edit_json(d, lambda s: s.update(kind="latin")), "study.json",
     'kind: "latin" is not a kind of study'),
    ("size", "mc", lambda d: edit_json(d, lambda s: s.update(size=21, failed=2)), "results.csv",
     "20 rows, but"),
    ("missing column", "mc", lambda d: drop_column(d, "alpha_1T"), "results.csv", 'column "alpha_1T" missing'),
    ("not a number", "mc", lambda d: edit_csv(d, lambda ls: [ls[0], ls[1].replace("0.0015,", "abc,", 1), *ls[2:]]),
     "results.csv", 'sample 0: J: "abc" is not a finite number'),
    ("nan", "ms", lambda d: edit_csv(d, lambda ls: [ls[0], ls[1].replace(",0.61,", ",nan,", 1), *ls[2:]]),
     "results.csv", 'start 0: J_over_J0: "nan" is not a finite number'),
    ("header", "ms", lambda d: edit_csv(d, lambda ls: [ls[0].replace("J_start", "J_begin"), *ls[1:]]),
     "results.csv", "the header is not study.json's columns"),
    ("best not the lowest", "ms", lambda d: edit_json(d, lambda s: s["best"].update(start=0, J=J0 * 0.61)),
     "study.json", "but start 1 of results.csv is feasible with a lower J"),
    ("best infeasible", "ms", lambda d: edit_json(d, lambda s: s["best"].update(start=2, J=J0 * 0.30)),
     "study.json", "best: start 2 is not a feasible start"),
    ("ok count", "ms", lambda d: edit_json(d, lambda s: s.update(ok=3, failed=2)), "results.csv",
     "2 rows are ok, but"),
    ("violated cell", "mc", lambda d: edit_csv(d, lambda ls: [ls[0], ls[1].replace(",omega_1F >= 1.08,", ",,"),
                                                                *ls[2:]]),
     "results.csv", 'sample 0: violated: "", but by its functions the sample violates "omega_1F >= 1.08"'),
    ("sweep without sweep.json", "mc", lambda d: edit_json(d, lambda s: s.update(kind="sweep")), "study.json",
     'kind "sweep", but'),
    ("out of order", "ms", lambda d: edit_csv(d, lambda ls: [ls[0], "1" + ls[1][1:], *ls[2:]]), "results.csv",
     "row 0 is start 1, not start 0"),
    ("row length", "ms", lambda d: edit_csv(d, lambda ls: [*ls[:2], ls[2] + ",", *ls[3:]]), "results.csv",
     "start 1: "),
    ("best null", "ms", lambda d: edit_json(d, lambda s: s.update(best=None)), "study.json",
     "best: null, but results.csv has a feasible start"),
    ("status", "ms", lambda d: edit_csv(d, lambda ls: [ls[0], ls[1].replace(",ok,", ",fine,", 1), *ls[2:]]),
     "results.csv", 'start 0: status: "fine" is not a status of the study'),
]


@pytest.mark.parametrize("name,kind,change,file,problem", BAD, ids=[b[0] for b in BAD])
def test_bad_study_files_are_one_line_exit_2_and_write_nothing(tmp_path, name, kind, change, file, problem):
    d = tmp_path / kind
    (montecarlo_study if kind == "mc" else multistart_study)(d)
    change(d)
    p = run_cli("report", d, check=False)
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and p.stderr.startswith(f"error: {d / file}: ") and problem in p.stderr, \
        p.stderr
    assert p.stdout == "" and not (d / "report").exists()
