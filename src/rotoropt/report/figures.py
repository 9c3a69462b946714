"""Figures and index.html for `rotoropt report`.

Usage: python3 figures.py DATA_JSON OUT_DIR

DATA_JSON is the file `rotoropt report` gathers from the runs (format
"rotoropt-report-data", version 1; see docs/report.md).  Each figure is
written as PNG and SVG, then index.html last; one line per file on stdout.
Bad data: one line `error: DATA_JSON: <key path>: <problem>` on stderr,
exit 2, nothing written.  The C++ embeds this source and runs it with
`/usr/bin/python3 -c`, so it must not rely on __file__ or sibling files.
"""

import html
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

PNG_DPI = 110
DAMPING = ["alpha_1L", "alpha_1F", "alpha_1T"]
BEHAVIOUR = ["omega_1L", "omega_1F", "omega_1T", "autorotation"]
HUB = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
# Axis labels (mathtext) and table labels (HTML) of the behaviour functions.
TEX = {
    "objective": r"$J/J_0$",
    "omega_1L": r"$\omega_{1L}$ (/rev)", "omega_1F": r"$\omega_{1F}$ (/rev)",
    "omega_1T": r"$\omega_{1T}$ (/rev)", "autorotation": r"$I/I_b$",
    "alpha_1L": r"$\alpha_{1L}$ (/rev)", "alpha_1F": r"$\alpha_{1F}$ (/rev)",
    "alpha_1T": r"$\alpha_{1T}$ (/rev)",
}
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


def colour(i):
    return f"C{i % 10}"


def series(run, function):
    """(iterations, values) of one function over a run, NaNs left out."""
    its, vals = [], []
    for it in run["iterations"]:
        v = it["functions"].get(function)
        if finite(v) and finite(it["iteration"]):
            its.append(it["iteration"])
            vals.append(v)
    return np.array(its), np.array(vals)


def has_function(runs, function):
    return any(len(series(r, function)[0]) for r in runs)


def bounds_of(runs, function):
    """Distinct (bound, upper) of a function's constraints, with the runs
    (indices) that use each."""
    found = {}
    for i, run in enumerate(runs):
        for c in run["constraints"]:
            if c["function"] == function and finite(c["bound"]):
                found.setdefault((c["bound"], c["upper"]), []).append(i)
    return found


def set_limits_with_bounds(ax, values, bounds):
    """y limits covering the data and the bounds, with some air."""
    pts = [v for v in values if finite(float(v))] + [b for b, _ in bounds]
    if not pts:
        return
    lo, hi = min(pts), max(pts)
    pad = 0.08 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1e-3)
    ax.set_ylim(lo - pad, hi + pad)


def draw_bounds(ax, runs, function):
    """Dashed line per constraint bound; grey if every run plotting the
    function shares it (then its infeasible side is greyed too), else the
    run's colour.  Returns True if anything was drawn."""
    bounds = bounds_of(runs, function)
    plotted = [i for i, r in enumerate(runs) if len(series(r, function)[0])]
    values = np.concatenate([series(runs[i], function)[1] for i in plotted]
                            or [np.array([])])
    set_limits_with_bounds(ax, values, bounds)
    lo, hi = ax.get_ylim()
    for (bound, upper), users in bounds.items():
        shared = set(plotted) <= set(users)
        c = "0.35" if shared else colour(users[0])
        ax.axhline(bound, color=c, ls="--", lw=1.2, zorder=1)
        if shared:
            span = (bound, hi) if upper else (lo, bound)
            ax.axhspan(*span, color="0.5", alpha=0.12, lw=0, zorder=0)
    ax.set_ylim(lo, hi)
    return bool(bounds)


def run_handles(runs, **style):
    return [Line2D([], [], color=colour(i), label=r["plot_label"], **style)
            for i, r in enumerate(runs)]


def bottom_legend(fig, handles, ncol):
    """A legend below the axes (never over the data), then tight layout."""
    ncol = min(len(handles), ncol)
    fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=9,
               frameon=False)
    rows = math.ceil(len(handles) / ncol)
    fig.tight_layout(rect=(0, (0.1 + 0.22 * rows) / fig.get_figheight(), 1, 1))


def integer_ticks(ax):
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))


# ---------------------------------------------------------------- figures

def fig_objective_history(runs):
    fig, ax = plt.subplots(figsize=(8.2, 4.6))
    any_infeasible = False
    any_kept = False
    for i, run in enumerate(runs):
        pts = [(it["iteration"], it["objective_scaled"], it["feasible"])
               for it in run["iterations"]
               if finite(it["iteration"]) and finite(it["objective_scaled"])]
        if not pts:
            continue
        x, y, ok = (np.array(v) for v in zip(*pts))
        ax.plot(x, y, color=colour(i), lw=1.6, marker="o", ms=4,
                label=run["plot_label"])
        bad = ~ok.astype(bool)
        if bad.any():
            any_infeasible = True
            ax.plot(x[bad], y[bad], ls="none", marker="o", ms=9, mfc="white",
                    mec=colour(i), mew=1.6, zorder=3)
        kept = run.get("kept") or {}
        at = [k for k, it in enumerate(x) if it == kept.get("iteration")]
        if at:
            any_kept = True
            ax.plot(x[at], y[at], ls="none", marker="*", ms=15,
                    mfc=colour(i), mec="black", mew=0.8, zorder=4)
    handles = run_handles(runs, marker="o", ms=4)
    if any_kept:
        handles.append(Line2D([], [], ls="none", marker="*", ms=12,
                              mfc="0.5", mec="black", mew=0.8,
                              label="reported (kept) iterate"))
    if any_infeasible:
        handles.append(Line2D([], [], ls="none", marker="o", ms=9,
                              mfc="white", mec="0.2", mew=1.6,
                              label="infeasible iterate"))
    ax.set_xlabel("Iteration")
    ax.set_ylabel(TEX["objective"])
    ax.set_title("Objective history")
    integer_ticks(ax)
    ax.grid(alpha=0.3)
    ax.legend(handles=handles, loc="best", fontsize=9)
    fig.tight_layout()
    return fig


def fig_function_history(runs, functions, title, ncols):
    present = [f for f in functions if has_function(runs, f)]
    if not present:
        return None
    ncols = min(ncols, len(present))
    nrows = math.ceil(len(present) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, sharex=True,
                             figsize=(8.2 if ncols == 1 else 9.5,
                                      0.6 + 2.5 * nrows))
    any_bound = False
    for ax, function in zip(axes.flat, present):
        for i, run in enumerate(runs):
            x, y = series(run, function)
            if len(x):
                ax.plot(x, y, color=colour(i), lw=1.6, marker="o", ms=3.5)
        any_bound |= draw_bounds(ax, runs, function)
        ax.set_ylabel(TEX.get(function, function))
        ax.grid(alpha=0.3)
        integer_ticks(ax)
    for ax in axes.flat[len(present):]:
        ax.set_visible(False)
    for ax in axes.flat[max(0, len(present) - ncols):len(present)]:
        ax.xaxis.set_tick_params(labelbottom=True)  # shared x, last in column
        ax.set_xlabel("Iteration")
    shown = [i for i, r in enumerate(runs)
             if any(len(series(r, f)[0]) for f in present)]
    handles = [h for i, h in enumerate(run_handles(runs, marker="o", ms=3.5))
               if i in shown]
    if any_bound:
        handles.append(Line2D([], [], color="0.35", ls="--",
                              label="constraint bound"))
    fig.suptitle(title)
    bottom_legend(fig, handles, 4)
    return fig


def fig_damping_history(runs):
    return fig_function_history(
        runs, DAMPING, "Floquet damping of the lowest lag, flap and torsion "
        "modes (negative = stable)", ncols=1)


def fig_frequency_history(runs):
    return fig_function_history(
        runs, BEHAVIOUR, "Rotating frequencies and autorotational inertia",
        ncols=2)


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


def fig_hub_loads(runs):
    bars = hub_series(runs)
    fig, ax = plt.subplots(figsize=(8.2, 4.6))
    width = 0.8 / len(bars)
    x = np.arange(len(HUB))
    for k, (label, loads, i, is_base) in enumerate(bars):
        vals = np.array([loads[h] * 1e3 for h in HUB])
        keep = np.isfinite(vals)
        if i is None:
            style = dict(color="0.6", edgecolor="0.3")
        elif is_base:
            style = dict(color="white", edgecolor=colour(i), hatch="//")
        else:
            style = dict(color=colour(i), edgecolor="0.2")
        ax.bar(x[keep] - 0.4 + width * (k + 0.5), vals[keep], width * 0.95,
               label=label, lw=0.8, **style)
    ax.set_xticks(x, ["$F_x$", "$F_y$", "$F_z$", "$M_x$", "$M_y$", "$M_z$"])
    ax.set_ylabel(r"4/rev hub load ($\times 10^{-3}$)")
    ax.set_title("4/rev hub loads, baseline and optimum")
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    ax.legend(fontsize=9, loc="upper right")
    ax.set_ylim(0, ax.get_ylim()[1] * (1.0 + 0.08 * len(bars)))
    fig.tight_layout()
    return fig


def quantities(runs):
    """Distinct design-variable quantities in order of appearance, with
    their unit (first seen)."""
    order = {}
    for r in runs:
        for dv in r["design_variables"]:
            order.setdefault(dv["quantity"], dv["unit"])
    return list(order.items())


def steps(dvs, key):
    """x, y of a step curve over the elements' spans."""
    xs, ys = [], []
    for dv in sorted(dvs, key=lambda d: d["span"][0]):
        if finite(dv[key]):
            xs += [dv["span"][0], dv["span"][1]]
            ys += [dv[key], dv[key]]
        else:  # a gap, not a NaN on the plot
            xs.append(np.nan)
            ys.append(np.nan)
    return np.array(xs, float), np.array(ys, float)


def fig_design_variables(runs):
    qs = quantities(runs)
    if not qs:
        return None
    ncols = 1 if len(qs) == 1 else 2
    nrows = math.ceil(len(qs) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False,
                             figsize=(9.5 if ncols == 2 else 8.2,
                                      0.8 + 2.4 * nrows))
    for ax, (q, unit) in zip(axes.flat, qs):
        per_run = [(i, [d for d in run["design_variables"]
                        if d["quantity"] == q]) for i, run in enumerate(runs)]
        per_run = [(i, dvs) for i, dvs in per_run if dvs]
        curves = {}  # distinct side-constraint step curves
        for i, dvs in per_run:
            x, lo = steps(dvs, "lower")
            _, hi = steps(dvs, "upper")
            key = (tuple(x), tuple(lo), tuple(hi))
            curves.setdefault(key, (x, lo, hi, i))
            width = 2.6 - 0.5 * (i % 3)  # runs drawn later are thinner
            ax.plot(*steps(dvs, "initial"), color=colour(i), ls="--", lw=1.2)
            ax.plot(*steps(dvs, "optimum"), color=colour(i), lw=width)
        values = [v for x, lo, hi, _ in curves.values() for v in (*lo, *hi)]
        set_limits_with_bounds(ax, values, [])
        y0, y1 = ax.get_ylim()
        for x, lo, hi, i in curves.values():
            c = "0.45" if len(curves) == 1 else colour(i)
            ax.fill_between(x, y0, lo, color="0.5", alpha=0.15, lw=0)
            ax.fill_between(x, hi, y1, color="0.5", alpha=0.15, lw=0)
            ax.plot(x, lo, color=c, lw=0.8)
            ax.plot(x, hi, color=c, lw=0.8)
        ax.set_ylim(y0, y1)
        ax.set_ylabel(f"{q} ({unit})" if unit and unit != "-" else q)
        ax.set_xlim(0, 1)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(qs):]:
        ax.set_visible(False)
    for ax in axes.flat[max(0, len(qs) - ncols):len(qs)]:
        ax.set_xlabel("r/R")
    handles = (run_handles(runs, lw=2.0) if len(runs) > 1 else []) + [
        Line2D([], [], color="0.2", ls="--", lw=1.2, label="initial"),
        Line2D([], [], color="0.2", lw=2.0, label="optimum"),
        Patch(color="0.5", alpha=0.3, label="outside side constraints")]
    fig.suptitle("Spanwise design variables")
    bottom_legend(fig, handles, 6)
    return fig


def fig_time_per_iteration(runs):
    nrows = len(runs)
    fig, axes = plt.subplots(nrows, 1, squeeze=False,
                             figsize=(8.2, 0.9 + 2.0 * nrows))
    for ax, run in zip(axes[:, 0], runs):
        its = [it for it in run["iterations"] if finite(it["iteration"])]
        x = np.array([it["iteration"] for it in its])
        a = np.array([it["analysis_s"] for it in its])
        s = np.array([it["sensitivity_s"] for it in its])
        a0, s0 = np.where(np.isfinite(a), a, 0.0), np.where(np.isfinite(s), s, 0.0)
        ka, ks = np.isfinite(a), np.isfinite(s)
        ax.bar(x[ka], a0[ka], 0.75, color="C0", label="analysis")
        ax.bar(x[ks], s0[ks], 0.75, bottom=a0[ks], color="C1",
               label="sensitivity")
        if not (ka.any() or ks.any()):
            ax.text(0.5, 0.5, "no timing recorded", transform=ax.transAxes,
                    ha="center", va="center", color="0.4")
        ax.set_ylabel("time (s)")
        ax.set_title(run["plot_label"], fontsize=10, loc="left")
        ax.grid(axis="y", alpha=0.3)
        ax.set_axisbelow(True)
        integer_ticks(ax)
    axes[-1, 0].set_xlabel("Iteration")
    fig.suptitle("Time per iteration")
    bottom_legend(fig, [Patch(color="C0", label="analysis"),
                        Patch(color="C1", label="sensitivity")], 2)
    return fig


# name, builder, caption (with the paper's figure/table), alt text
FIGURES = [
    ("objective_history", fig_objective_history,
     "Scaled objective J/J<sub>0</sub> (4/rev hub-load index) per iteration; "
     "hollow circles are infeasible iterates (some behaviour constraint "
     "exceeded by more than the feasibility tolerance of its scale: SLSQP "
     "moves along the active bounds from slightly outside); the star is the "
     "reported iterate, the lowest J within the tolerance. Cf. Lim &amp; "
     "Chopra Figs. 3, 7 and 8.", "Objective J over J0 versus iteration"),
    ("damping_history", fig_damping_history,
     "Floquet damping &alpha;<sub>1L</sub>, &alpha;<sub>1F</sub>, "
     "&alpha;<sub>1T</sub> (per rev, negative = stable) per iteration, with "
     "the stability margins dashed. Cf. Lim &amp; Chopra Fig. 6.",
     "Lag, flap and torsion damping versus iteration"),
    ("frequency_history", fig_frequency_history,
     "Rotating frequencies &omega;<sub>1L</sub>, &omega;<sub>1F</sub>, "
     "&omega;<sub>1T</sub> (/rev) and autorotational inertia "
     "I/I<sub>b</sub> per iteration; dashed lines are the constraint "
     "bounds, the infeasible side is shaded. Cf. Lim &amp; Chopra "
     "Tables 3&ndash;5.", "Frequencies and autorotation versus iteration"),
    ("hub_loads_4p", fig_hub_loads,
     "4/rev hub forces and moments (&times;10<sup>&minus;3</sup>), baseline "
     "and optimum. Cf. Lim &amp; Chopra Fig. 4 and Table 6.",
     "Baseline and optimum 4/rev hub loads"),
    ("design_variables", fig_design_variables,
     "Spanwise design variables: initial (dashed) and optimum (solid), side "
     "constraints shaded (the paper has no figure of them).",
     "Initial and optimum spanwise design variables"),
    ("time_per_iteration", fig_time_per_iteration,
     "Wall time per iteration, split into analysis and sensitivity. Cf. "
     "Lim &amp; Chopra Figs. 2 and 5 (CPU time of the sensitivities and "
     "of the optimization).",
     "Analysis and sensitivity time per iteration"),
]


# ---------------------------------------------------------------- writing

class Writer:
    """Writes files via a temporary name and os.replace; logs each one."""

    def __init__(self, out_dir):
        self.out_dir = out_dir
        os.makedirs(out_dir, exist_ok=True)

    def _commit(self, name, write):
        final = os.path.join(self.out_dir, name)
        tmp = os.path.join(self.out_dir, f".{name}.{os.getpid()}.tmp")
        try:
            write(tmp)
            os.replace(tmp, final)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
        print(final)

    def figure(self, name, fig):
        for ext in ("png", "svg"):
            self._commit(f"{name}.{ext}", lambda p, ext=ext: fig.savefig(
                p, format=ext, dpi=PNG_DPI, metadata=None if ext == "png"
                else {"Date": None}))
        plt.close(fig)

    def text(self, name, text):
        def write(p):
            with open(p, "w", encoding="utf-8") as f:
                f.write(text)
        self._commit(name, write)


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


def history_table(run):
    """Table 3-5 style: rows = functions, columns = iterations (in blocks)."""
    to_function = {c["name"]: c["function"] for c in run["constraints"]}
    rows = [f for f in BEHAVIOUR[:3] + ["autorotation"] + DAMPING
            if len(series(run, f)[0])]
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
            body.append(f'<tr><th class="l">{HTML_NAME[f]}</th>'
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


def index_html(runs, written, skipped):
    labels = ", ".join(r["label"] for r in runs)
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>rotoropt report: {e(labels)}</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>rotoropt optimization report</h1>",
        f"<p>{len(runs)} run{'s' if len(runs) != 1 else ''}: {e(labels)}. "
        "Figures and tables follow Lim &amp; Chopra, &ldquo;Aeroelastic "
        "optimization of a helicopter rotor&rdquo;.</p>",
        "<h2>Summary</h2>", summary_table(runs),
    ]
    parts.append("<h2>Figures</h2>")
    number = 0
    for name, _, caption, alt in FIGURES:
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


# ---------------------------------------------------------------- main

def main(argv):
    if len(argv) != 3:
        print("usage: figures.py DATA_JSON OUT_DIR", file=sys.stderr)
        return 2
    data_path, out_dir = argv[1], argv[2]
    try:
        runs = read_data(data_path)
    except BadData as err:
        print(f"error: {data_path}: {err}", file=sys.stderr)
        return 2
    try:
        writer = Writer(out_dir)
        written, skipped = [], []
        for name, build, _, _ in FIGURES:
            fig = build(runs)
            if fig is None:
                skipped.append(name)
                continue
            writer.figure(name, fig)
            written.append(name)
        writer.text("index.html", index_html(runs, written, skipped))
    except OSError as err:
        print(f"error: {out_dir}: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
