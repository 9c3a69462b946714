"""The data and the page of `rotoropt report`: reading and checking the report data, and index.html's
tables (figures.py draws the figures and writes the files).

The build embeds this source followed by figures.py's as one script (`python3 -c`); run as a file,
figures.py imports this module from beside it.
"""

import html
import json
import math

import numpy as np

DAMPING = ["alpha_1L", "alpha_1F", "alpha_1T"]
BEHAVIOUR = ["omega_1L", "omega_1F", "omega_1T", "autorotation"]
HUB = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
# Table labels (HTML) of the behaviour functions.
HTML_NAME = {
    "objective": "J/J<sub>0</sub>",
    "omega_1L": "&omega;<sub>1L</sub>", "omega_1F": "&omega;<sub>1F</sub>",
    "omega_1T": "&omega;<sub>1T</sub>", "autorotation": "I/I<sub>b</sub>",
    "alpha_1L": "&alpha;<sub>1L</sub>", "alpha_1F": "&alpha;<sub>1F</sub>",
    "alpha_1T": "&alpha;<sub>1T</sub>",
}
HISTORY_COLUMNS = 10  # iterations per block of the behaviour-history table


class BadData(Exception):
    def __init__(self, path, problem):
        super().__init__(f"{path}: {problem}")


# ---------------------------------------------------------------- reading

def _type_name(value):
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, (int, float)):
        return "number"
    return {str: "string", list: "list", dict: "object"}.get(type(value), "value")


def _get(obj, key, kind, path, required=True):
    """obj[key] checked against kind ('str', 'num', 'bool', 'list', 'dict').

    Numbers come back as float; null or NaN numbers become NaN (callers
    never print or plot them).  A missing optional key gives None."""
    where = f"{path}.{key}" if path else key
    if key not in obj:
        if required:
            raise BadData(where, "missing")
        return None
    value = obj[key]
    if kind == "num":
        if value is None:
            return math.nan
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise BadData(where, f"expected a number, got {_type_name(value)}")
        return float(value)
    types = {"str": str, "bool": bool, "list": list, "dict": dict}[kind]
    if not isinstance(value, types):
        expected = {"str": "a string", "bool": "true or false",
                    "list": "a list", "dict": "an object"}[kind]
        raise BadData(where, f"expected {expected}, got {_type_name(value)}")
    return value


def _numbers(obj, path):
    """An object of name -> number (null/NaN kept as NaN)."""
    return {k: _get(obj, k, "num", path) for k in obj}


def _objects(obj, key, path, required=True):
    items = _get(obj, key, "list", path, required)
    if items is None:
        return []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise BadData(f"{path}.{key}[{i}]",
                          f"expected an object, got {_type_name(item)}")
    return items


def read_run(raw, path):
    """A run of data.json, checked, with only the fields the report uses."""
    run = {"label": _get(raw, "label", "str", path)}
    # For matplotlib: '$' would start mathtext, a leading '_' hides a legend entry.
    plot_label = run["label"].replace("$", r"\$")
    run["plot_label"] = " " + plot_label if plot_label.startswith("_") else plot_label
    for key in ["dir", "case", "optimizer", "sensitivity", "status",
                "message", "section"]:
        run[key] = _get(raw, key, "str", path, required=False) or ""
    term = _get(raw, "termination", "dict", path, required=False) or {}
    run["termination"] = {k: v for k, v in term.items()
                          if isinstance(v, (int, float, str))
                          and not isinstance(v, bool)}
    for key in ["counts", "timing_s"]:
        block = _get(raw, key, "dict", path, required=False) or {}
        run[key] = _numbers(block, f"{path}.{key}")
    change = _get(raw, "objective_change_percent", "num", path, False)
    run["change"] = math.nan if change is None else change
    # The reported point: which iteration was kept, why, and its largest violation.
    kept = _get(raw, "kept", "dict", path, required=False) or {}
    p = f"{path}.kept"
    run["kept"] = {
        "iteration": _get(kept, "iteration", "num", p, False),
        "phase": _get(kept, "phase", "str", p, False) or "",
        "feasible": _get(kept, "feasible", "bool", p, False),
        "reason": _get(kept, "reason", "str", p, False) or "",
        "max_violation": _get(kept, "max_violation", "num", p, False),
        "constraint": _get(kept, "constraint", "str", p, False) or "",
    } if kept else None

    elements = {}
    for i, el in enumerate(_objects(raw, "elements", path)):
        p = f"{path}.elements[{i}]"
        span = (_get(el, "r_start", "num", p), _get(el, "r_end", "num", p))
        if not all(math.isfinite(s) for s in span):
            raise BadData(p, "r_start/r_end must be finite numbers")
        elements[_get(el, "element", "num", p)] = span
    run["elements"] = elements

    dvs = []
    for i, d in enumerate(_objects(raw, "design_variables", path)):
        p = f"{path}.design_variables[{i}]"
        dv = {k: _get(d, k, "str", p) for k in ["name", "quantity"]}
        dv["unit"] = _get(d, "unit", "str", p, required=False) or "-"
        for k in ["element", "lower", "upper", "initial", "optimum"]:
            dv[k] = _get(d, k, "num", p)
        if dv["element"] not in elements:
            raise BadData(f"{p}.element", "no such element in elements")
        dv["span"] = elements[dv["element"]]
        dvs.append(dv)
    run["design_variables"] = dvs

    constraints = []
    for i, c in enumerate(_objects(raw, "constraints", path)):
        p = f"{path}.constraints[{i}]"
        constraints.append({
            "name": _get(c, "name", "str", p),
            "function": _get(c, "function", "str", p),
            "bound": _get(c, "bound", "num", p),
            "upper": _get(c, "upper", "bool", p),
        })
    run["constraints"] = constraints

    for key in ["initial", "optimum"]:
        run[key] = _numbers(_get(raw, key, "dict", path), f"{path}.{key}")
    for key in ["hub_loads_4p_initial", "hub_loads_4p_optimum"]:
        block = _get(raw, key, "dict", path)
        run[key] = {h: _get(block, h, "num", f"{path}.{key}") for h in HUB}

    iterations = []
    for i, it in enumerate(_objects(raw, "iterations", path)):
        p = f"{path}.iterations[{i}]"
        active = _get(it, "active", "list", p)
        for j, name in enumerate(active):
            if not isinstance(name, str):
                raise BadData(f"{p}.active[{j}]",
                              f"expected a string, got {_type_name(name)}")
        entry = {
            "iteration": _get(it, "iteration", "num", p),
            "objective_scaled": _get(it, "objective_scaled", "num", p),
            "feasible": _get(it, "feasible", "bool", p),
            "active": active,
            "functions": _numbers(_get(it, "functions", "dict", p),
                                  f"{p}.functions"),
        }
        for k in ["analysis_s", "sensitivity_s"]:
            value = _get(it, k, "num", p, required=False)
            entry[k] = math.nan if value is None else value
        iterations.append(entry)
    run["iterations"] = iterations

    # Several flight conditions (absent from a single-condition run): each one's weight, J and hub loads.
    run["objective_form"] = _get(raw, "objective_form", "str", path, False) or ""
    run["conditions"] = []
    for i, c in enumerate(_objects(raw, "conditions", path, required=False)):
        p = f"{path}.conditions[{i}]"
        cond = {"name": _get(c, "name", "str", p)}
        for k in ["weight", "objective_initial", "objective_optimum"]:
            cond[k] = _get(c, k, "num", p)
        for k in ["hub_loads_4p_initial", "hub_loads_4p_optimum"]:
            block = _get(c, k, "dict", p)
            cond[k] = {h: _get(block, h, "num", f"{p}.{k}") for h in HUB}
        run["conditions"].append(cond)
    # The roots unstable at the optimum; None for a run of before the check existed (nothing said).
    unstable = _objects(raw, "unstable_roots", path, required=False) \
        if "unstable_roots" in raw else None
    run["unstable_roots"] = None if unstable is None else [{
        "root": _get(u, "root", "str", f"{path}.unstable_roots[{i}]"),
        "condition": _get(u, "condition", "str", f"{path}.unstable_roots[{i}]", False) or "",
        "alpha": _get(u, "alpha", "num", f"{path}.unstable_roots[{i}]"),
        "omega": _get(u, "omega", "num", f"{path}.unstable_roots[{i}]", False),
        "constrained": _get(u, "constrained", "bool", f"{path}.unstable_roots[{i}]"),
        "constraint": _get(u, "constraint", "str", f"{path}.unstable_roots[{i}]", False) or "",
    } for i, u in enumerate(unstable)]
    return run


def read_data(path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise BadData("(file)", f"cannot read JSON: {e}") from None
    if not isinstance(data, dict):
        raise BadData("(top level)", f"expected an object, got {_type_name(data)}")
    if data.get("format", "rotoropt-report-data") != "rotoropt-report-data":
        raise BadData("format", "expected \"rotoropt-report-data\"")
    if data.get("version", 1) != 1:
        raise BadData("version", "only version 1 is understood")
    if data.get("kind", "optimization") != "optimization":  # sweeps, a study (report_study.py)
        return read_kind(data)
    raw_runs = _objects(data, "runs", "")
    if not raw_runs:
        raise BadData("runs", "no runs")
    return [read_run(r, f"runs[{i}]") for i, r in enumerate(raw_runs)]


# ---------------------------------------------------------------- helpers

def finite(x):
    return x is not None and isinstance(x, float) and math.isfinite(x)


def fmt_sig(x, digits=4, zeros=False):
    """digits significant digits; zeros keeps trailing zeros (0.8000)."""
    flag = "#" if zeros else ""
    return f"{x:{flag}.{digits}g}" if finite(x) else "&ndash;"


def fmt_fixed(x, decimals=4):
    return f"{x:.{decimals}f}" if finite(x) else "&ndash;"


def series(run, function):
    """(iterations, values) of one function over a run, NaNs left out."""
    its, vals = [], []
    for it in run["iterations"]:
        v = it["functions"].get(function)
        if finite(v) and finite(it["iteration"]):
            its.append(it["iteration"])
            vals.append(v)
    return np.array(its), np.array(vals)


def behaviour_function(run, function):
    """The run's name of a behaviour function: itself, or with several flight conditions
    function@<the first condition that records it> (the frequencies and autorotation of one condition)."""
    names = [c["name"] for c in run["conditions"]]
    if not names:
        return function
    recorded = {f for it in run["iterations"] for f in it["functions"]}
    return next((f"{function}@{c}" for c in names if f"{function}@{c}" in recorded),
                f"{function}@{names[0]}")


def damping_lines(run):
    """(root, function, condition index, condition) of each damping line: alpha_1L, alpha_1F and
    alpha_1T of a single condition; with several, every constrained alpha_<root>@<condition>."""
    if not run["conditions"]:
        return [(f[len("alpha_"):], f, 0, "") for f in DAMPING]
    index = {c["name"]: k for k, c in enumerate(run["conditions"])}
    out = {}
    for c in run["constraints"]:
        base, _, cond = c["function"].partition("@")
        if base.startswith("alpha_") and cond in index:
            out.setdefault(c["function"], (base[len("alpha_"):], c["function"], index[cond], cond))
    return list(out.values())


def hub_series(runs):
    """The bars' series: (label, loads, run index or None for the common
    baseline, is_baseline).  Each run's own baseline is shown only if the
    baselines differ (by more than 1e-9 relative)."""
    base = runs[0]["hub_loads_4p_initial"]
    own_baselines = any(
        not math.isclose(r["hub_loads_4p_initial"][h], base[h], rel_tol=1e-9,
                         abs_tol=0.0)
        for r in runs[1:] for h in HUB)
    if own_baselines:
        out = [(f"{r['plot_label']} baseline", r["hub_loads_4p_initial"], i, True)
               for i, r in enumerate(runs)]
    else:
        out = [("Baseline", base, None, True)]
    for i, r in enumerate(runs):
        label = f"{r['plot_label']} optimum" if len(runs) > 1 else "Optimum"
        out.append((label, r["hub_loads_4p_optimum"], i, False))
    return out


def quantities(runs):
    """Distinct design-variable quantities in order of appearance, with
    their unit (first seen)."""
    order = {}
    for r in runs:
        for dv in r["design_variables"]:
            order.setdefault(dv["quantity"], dv["unit"])
    return list(order.items())


# ---------------------------------------------------------------- html

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial,
       sans-serif; max-width: 1000px; margin: 1.5em auto; padding: 0 1em;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.55em; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
.unsafe { color: #b00000; font-weight: bold; } .kept { font-weight: bold; }
table.kv td:first-child { text-align: left; background: #f7f7f7; }
table.kv td { text-align: left; }
figure { margin: 1.2em 0 2em; }
figure img { width: 100%; max-width: 900px; height: auto; display: block;
             border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; margin-top: 0.4em; }
.note { font-size: 0.85em; color: #555; }
.warning, .stable { padding: 0.5em 1em; margin: 1em 0; border-radius: 4px; }
.warning { border: 2px solid #b00000; background: #fff0f0; }
.stable { border: 1px solid #2a7a2a; background: #f0fff0; }
.warning ul, .stable ul { margin: 0.3em 0; padding-left: 1.3em; }
.wide { overflow-x: auto; }
td b { color: #036; }
"""


def e(text):
    return html.escape(str(text))


def summary_rows(run):
    """(field, HTML cell) of a run's summary."""
    j0 = run["initial"].get("objective", math.nan)
    js = run["optimum"].get("objective", math.nan)
    counts, timing = run["counts"], run["timing_s"]
    term = ", ".join(f"{k} = {v}" for k, v in run["termination"].items())

    def count(key):
        v = counts.get(key, math.nan)
        return f"{v:.0f}" if finite(v) else "&ndash;"

    def secs(key):
        v = timing.get(key, math.nan)
        return f"{v:.2f} s" if finite(v) else "&ndash;"

    change = run["change"]
    kept = run.get("kept")
    if kept is None:
        kept_cell = "&ndash;"
    else:
        it = kept["iteration"]
        where = (f"iteration {it:.0f}" if it is not None and finite(it)
                 else "&ndash;")
        if kept["phase"] and kept["phase"] != "optimizer":
            where += f" ({e(kept['phase'])})"
        v = kept["max_violation"]
        viol = (f"largest scaled violation {v:.2e}"
                + (f" ({e(kept['constraint'])})" if kept["constraint"] else "")
                if v is not None and finite(v) else "")
        unsafe = kept["feasible"] is False
        kept_cell = (f'<span class="{"unsafe" if unsafe else "kept"}">'
                     f'{"NOT FEASIBLE: " if unsafe else ""}{where}</span>: '
                     f'{e(kept["reason"])}' + (f"; {viol}" if viol else ""))
    return [
        ("case", e(run["case"])), ("section", e(run["section"])),
        ("optimizer", e(run["optimizer"])),
        ("sensitivity method", e(run["sensitivity"])),
        ("status", e(run["status"])), ("message", e(run["message"])),
        ("termination tolerances", e(term) or "&ndash;"),
        ("iterations", count("iterations")),
        ("restoration iterations", count("restoration_iterations")),
        ("kept", kept_cell),
        ("analyses", count("analyses")),
        ("sensitivities", count("sensitivities")),
        ("failed points", count("failed_points")),
        ("replayed (--resume)", f"{count('replayed_analyses')} analyses, "
         f"{count('replayed_sensitivities')} sensitivities"),
        ("J<sub>0</sub>", fmt_sig(j0, 6)), ("J*", fmt_sig(js, 6)),
        ("change of J", f"{change:+.1f} %" if finite(change) else "&ndash;"),
        ("total time", secs("total")),
        ("&nbsp; analysis", secs("analysis")),
        ("&nbsp; sensitivity", secs("sensitivity")),
    ]


def summary_table(runs):
    """One column per run."""
    head = "".join(f"<th class=\"l\">{e(r['label'])}</th>" for r in runs)
    columns = [summary_rows(r) for r in runs]
    body = "".join(
        f'<tr><th class="l">{columns[0][k][0]}</th>'
        + "".join(f'<td class="l">{c[k][1]}</td>' for c in columns) + "</tr>"
        for k in range(len(columns[0])))
    return f'<table><tr><th class="l">run</th>{head}</tr>{body}</table>'


def fmt_function(function, value):
    if function.startswith("alpha"):
        return fmt_fixed(value, 4)
    return fmt_sig(value, 4, zeros=True)


def html_name(function):
    """The table label of a function: alpha_2L@hover -> &alpha;<sub>2L</sub> hover."""
    base, _, cond = function.partition("@")
    name = HTML_NAME.get(base) or (f"&alpha;<sub>{e(base[6:])}</sub>" if base.startswith("alpha_")
                                   else e(base))
    return f'{name} <span class="note">{e(cond)}</span>' if cond else name


def history_table(run):
    """Table 3-5 style: rows = functions, columns = iterations (in blocks); with several flight
    conditions the first condition's frequencies and every constrained damping."""
    to_function = {c["name"]: c["function"] for c in run["constraints"]}
    rows = [behaviour_function(run, f) for f in BEHAVIOUR] + [f for _, f, _, _ in damping_lines(run)]
    rows = [f for f in rows if len(series(run, f)[0])]
    its = [it for it in run["iterations"] if finite(it["iteration"])]
    if not its:
        return '<p class="note">No iterations recorded.</p>'
    any_active = False
    blocks = []
    for start in range(0, len(its), HISTORY_COLUMNS):
        block = its[start:start + HISTORY_COLUMNS]
        head = "".join(f"<th>{it['iteration']:.0f}</th>" for it in block)
        body = [f'<tr><th class="l">{HTML_NAME["objective"]}</th>' + "".join(
            f"<td>{fmt_sig(it['objective_scaled'], 4, zeros=True)}</td>" for it in block)
            + "</tr>"]
        for f in rows:
            cells = []
            for it in block:
                value = it["functions"].get(f, math.nan)
                active = finite(value) and any(
                    to_function.get(n) == f for n in it["active"])
                any_active |= active
                mark = "<sup>a</sup>" if active else ""
                cells.append(f"<td>{fmt_function(f, value)}{mark}</td>")
            body.append(f'<tr><th class="l">{html_name(f)}</th>'
                        + "".join(cells) + "</tr>")
        blocks.append(f'<table><tr><th class="l">Iteration</th>{head}</tr>'
                      + "".join(body) + "</table>")
    note = '<p class="note"><sup>a</sup> Active constraint.</p>' \
        if any_active else ""
    return "".join(blocks) + note


def hub_table(runs):
    bars = hub_series(runs)
    head = "".join(f"<th>{h}</th>" for h in HUB)
    body = "".join(
        f'<tr><th class="l">{e(label)}</th>'
        + "".join(f"<td>{fmt_sig(loads[h] * 1e3, 4, zeros=True)}</td>"
                  for h in HUB)
        + "</tr>" for label, loads, _, _ in bars)
    return (f'<table><tr><th class="l">4/rev hub loads (&times;10'
            f'<sup>&minus;3</sup>)</th>{head}</tr>{body}</table>')


def negligible(value, largest):
    """A J or load below 1e-9 of the largest of the run's conditions: numerically zero (hover's
    axisymmetric flow has no 4/rev loads)."""
    return finite(value) and finite(largest) and abs(value) <= 1e-9 * largest


def conditions_table(run):
    """Each flight condition's weight and J, initial -> optimum, and the combined objective."""
    largest = max([abs(c["objective_initial"]) for c in run["conditions"]
                   if finite(c["objective_initial"])], default=math.nan)
    any_zero = False

    def row(name, weight, j0, js, change):
        nonlocal any_zero
        zero = negligible(j0, largest) and negligible(js, largest)
        any_zero |= zero
        if zero:
            change = "&ndash; (J &asymp; 0)"
        else:
            change = f"{change:+.1f} %" if finite(change) else "&ndash;"
        return (f'<tr><th class="l">{name}</th><td>{weight}</td><td>{fmt_sig(j0, 4)} &rarr; '
                f"{fmt_sig(js, 4)}</td><td>{change}</td></tr>")

    rows = []
    for c in run["conditions"]:
        j0, js = c["objective_initial"], c["objective_optimum"]
        change = 100.0 * (js / j0 - 1.0) if finite(j0) and finite(js) and j0 > 0 else math.nan
        rows.append(row(e(c["name"]), fmt_sig(c["weight"], 4), j0, js, change))
    form = {"weighted": "weighted: &Sigma; w J", "worst": "worst: the largest J"}.get(
        run["objective_form"], e(run["objective_form"]) or "&ndash;")
    rows.append(row(f"combined ({form})", "", run["initial"].get("objective", math.nan),
                    run["optimum"].get("objective", math.nan), run["change"]))
    note = ('<p class="note">J &asymp; 0: below 10<sup>&minus;9</sup> of the largest condition\'s '
            "J (no 4/rev hub loads, as in hover); its change is round-off.</p>" if any_zero else "")
    return ('<table><tr><th class="l">condition</th><th>weight</th><th>J initial &rarr; optimum</th>'
            f'<th>change</th></tr>{"".join(rows)}</table>{note}')


def stability_block(runs):
    """The roots unstable at the optimum, said in words, or that every root is stable; nothing for
    runs of before the check (no unstable_roots)."""
    items, unstable = [], False
    for run in runs:
        roots = run["unstable_roots"]
        if roots is None:
            continue
        prefix = f"{e(run['label'])}: " if len(runs) > 1 else ""
        if not roots:
            every = "every root of every condition" if run["conditions"] else "every root"
            items.append(f"{prefix}{every} is stable at the optimum")
        for r in roots:
            unstable = True
            where = f" at {e(r['condition'])}" if r["condition"] else ""
            how = (f"constrained ({e(r['constraint'])})" if r["constraint"] else "constrained") \
                if r["constrained"] else "not constrained"
            omega = f" (frequency {r['omega']:.4g}/rev)" if finite(r["omega"]) else ""
            items.append(f"{prefix}{e(r['root'])} unstable at the optimum{where}: "
                         f"alpha = {r['alpha']:+.3g}/rev, {how}{omega}")
    if not items:
        return ""
    head = "<p><b>Unstable roots at the optimum</b> (Floquet damping &alpha; &gt; 0):</p>" \
        if unstable else ""
    body = "".join(f"<li>{t}</li>" for t in items)
    return (f'<div id="stability" class="{"warning" if unstable else "stable"}" role="status">'
            f"{head}<ul>{body}</ul></div>")


def at_bound(dv):
    """'L' or 'U' if the optimum sits on a side constraint."""
    tol = 1e-6 * max(abs(dv["upper"] - dv["lower"]), 1e-12)
    if finite(dv["optimum"]) and abs(dv["optimum"] - dv["lower"]) <= tol:
        return "L"
    if finite(dv["optimum"]) and abs(dv["optimum"] - dv["upper"]) <= tol:
        return "U"
    return ""


def dv_table(run):
    """Rows = quantities, columns = elements; each cell: initial, optimum
    (bold, marked if on a bound) and the bounds."""
    spans = sorted(run["elements"].items(), key=lambda kv: kv[1][0])
    head = "".join(f"<th>{k:.0f}<br><span class=\"note\">{a:.3g}&ndash;"
                   f"{b:.3g}</span></th>" for k, (a, b) in spans)
    rows = []
    for q, unit in quantities([run]):
        by_element = {d["element"]: d for d in run["design_variables"]
                      if d["quantity"] == q}
        cells = []
        for k, _ in spans:
            dv = by_element.get(k)
            if dv is None:
                cells.append("<td>&ndash;</td>")
                continue
            mark = at_bound(dv)
            # Round-off next to a bound of zero (2.8e-13 for 0) is shown as the bound itself.
            optimum = {"L": dv["lower"], "U": dv["upper"]}.get(mark, dv["optimum"])
            cells.append(
                f"<td>{fmt_sig(dv['initial'])}<br><b>{fmt_sig(optimum)}"
                f"</b>{f'<sup>{mark}</sup>' if mark else ''}<br>"
                f'<span class="note">[{fmt_sig(dv["lower"])}, '
                f"{fmt_sig(dv['upper'])}]</span></td>")
        rows.append(f'<tr><th class="l">{e(q)} ({e(unit)})</th>'
                    + "".join(cells) + "</tr>")
    return ('<div class="wide"><table><tr><th class="l">element<br>'
            f'<span class="note">r/R</span></th>{head}</tr>{"".join(rows)}'
            '</table></div><p class="note">Each cell: initial, '
            "<b>optimum</b>, [lower, upper]; <sup>L</sup>/<sup>U</sup>: "
            "optimum on the lower/upper side constraint.</p>")


def index_html(runs, figures, written, skipped):
    """The page; figures: (name, caption, alt) of each figure in order, written: those drawn."""
    labels = ", ".join(r["label"] for r in runs)
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>rotoropt report: {e(labels)}</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>rotoropt optimization report</h1>",
        f"<p>{len(runs)} run{'s' if len(runs) != 1 else ''}: {e(labels)}. "
        "Figures and tables follow Lim &amp; Chopra, &ldquo;Aeroelastic "
        "optimization of a helicopter rotor&rdquo;.</p>",
        stability_block(runs),
        "<h2>Summary</h2>", summary_table(runs),
    ]
    multi = [r for r in runs if r["conditions"]]
    if multi:
        parts.append("<h2>Flight conditions</h2>")
        for run in multi:
            if len(runs) > 1:
                parts.append(f"<h3>{e(run['label'])}</h3>")
            parts.append(conditions_table(run))
    parts.append("<h2>Figures</h2>")
    number = 0
    for name, caption, alt in figures:
        if name not in written:
            continue
        number += 1
        parts.append(
            f'<figure id="{name}"><img src="{name}.svg" alt="{e(alt)}" '
            f'style="width:100%;max-width:900px">'
            f"<figcaption>Figure {number}. {caption} "
            f'(<a href="{name}.png">PNG</a>, <a href="{name}.svg">SVG</a>)'
            "</figcaption></figure>")
    for name in skipped:
        parts.append(f'<p class="note">{e(name)}: not drawn, no run records '
                     "those functions.</p>")
    parts.append("<h2>Behaviour history (Table 3&ndash;5 style)</h2>")
    for run in runs:
        parts += [f"<h3>{e(run['label'])}</h3>", history_table(run)]
    parts += ["<h2>4/rev hub loads (Table 6 style)</h2>", hub_table(runs)]
    parts.append("<h2>Design variables</h2>")
    for run in runs:
        parts += [f"<h3>{e(run['label'])}</h3>", dv_table(run)]
    parts.append("</body></html>\n")
    return "\n".join(parts)
