"""Figures and index.html for `rotoropt report`.

Usage: python3 figures.py DATA_JSON OUT_DIR

DATA_JSON is the file `rotoropt report` gathers from the runs (format
"rotoropt-report-data", version 1; see docs/report.md).  Each figure is
written as PNG and SVG, then index.html last; one line per file on stdout.
Bad data: one line `error: DATA_JSON: <key path>: <problem>` on stderr,
exit 2, nothing written.  The C++ embeds report_page.py and this source as
one script and runs it with `/usr/bin/python3 -c`; run as a file, this
script imports report_page.py from beside it.
"""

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
# Axis labels (mathtext) of the behaviour functions.
TEX = {
    "objective": r"$J/J_0$",
    "omega_1L": r"$\omega_{1L}$ (/rev)", "omega_1F": r"$\omega_{1F}$ (/rev)",
    "omega_1T": r"$\omega_{1T}$ (/rev)", "autorotation": r"$I/I_b$",
    "alpha_1L": r"$\alpha_{1L}$ (/rev)", "alpha_1F": r"$\alpha_{1F}$ (/rev)",
    "alpha_1T": r"$\alpha_{1T}$ (/rev)",
}

# The data, page, sweep and study helpers (report_page.py, report_sweep.py, report_study.py): embedded
# before this file in the program; run as a file, read from beside it into the same namespace.
if "read_data" not in globals():
    _here = os.path.dirname(os.path.abspath(__file__))
    for _name in ("report_page.py", "report_sweep.py", "report_study.py"):
        with open(os.path.join(_here, _name), encoding="utf-8") as _f:
            exec(compile(_f.read(), _name, "exec"), globals())


def colour(i):
    return f"C{i % 10}"


def line_style(runs, i, k):
    """Colour and line style of run i's line of condition k (0 without conditions): with one run each
    condition has its colour; with several each run has its colour and each condition its style."""
    if len(runs) == 1:
        return colour(k), "-"
    return colour(i), ["-", "--", ":", "-."][k % 4]


def set_limits_with_bounds(ax, values, bounds):
    """y limits covering the data and the bounds, with some air."""
    pts = [v for v in values if finite(float(v))] + [b for b, _ in bounds]
    if not pts:
        return
    lo, hi = min(pts), max(pts)
    pad = 0.08 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1e-3)
    ax.set_ylim(lo - pad, hi + pad)


def draw_bounds(ax, runs, lines):
    """Dashed line per constraint bound of the panel's lines (run, function, condition index, name);
    grey if every line shares it (then its infeasible side is greyed too), else the colour of the
    first line bound by it.  Returns True if anything was drawn."""
    bounds = {}
    for n, (i, function, _, _) in enumerate(lines):
        for c in runs[i]["constraints"]:
            if c["function"] == function and finite(c["bound"]):
                bounds.setdefault((c["bound"], c["upper"]), []).append(n)
    values = np.concatenate([series(runs[i], f)[1] for i, f, _, _ in lines] or [np.array([])])
    set_limits_with_bounds(ax, values, bounds)
    lo, hi = ax.get_ylim()
    for (bound, upper), users in bounds.items():
        shared = len(set(users)) == len(lines)
        i, _, k, _ = lines[users[0]]
        c = "0.35" if shared else line_style(runs, i, k)[0]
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


def fig_function_history(runs, panels, title, ncols):
    """panels: (y label, [(run, function, condition index, condition)]) of each panel; the lines
    without data left out, the panels without lines too."""
    present = [(label, [ln for ln in lines if len(series(runs[ln[0]], ln[1])[0])])
               for label, lines in panels]
    present = [(label, lines) for label, lines in present if lines]
    if not present:
        return None
    ncols = min(ncols, len(present))
    nrows = math.ceil(len(present) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, sharex=True,
                             figsize=(8.2 if ncols == 1 else 9.5,
                                      0.6 + 2.5 * nrows))
    any_bound = False
    for ax, (label, lines) in zip(axes.flat, present):
        for i, function, k, _ in lines:
            x, y = series(runs[i], function)
            c, ls = line_style(runs, i, k)
            ax.plot(x, y, color=c, ls=ls, lw=1.6, marker="o", ms=3.5)
        any_bound |= draw_bounds(ax, runs, lines)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        integer_ticks(ax)
    for ax in axes.flat[len(present):]:
        ax.set_visible(False)
    for ax in axes.flat[max(0, len(present) - ncols):len(present)]:
        ax.xaxis.set_tick_params(labelbottom=True)  # shared x, last in column
        ax.set_xlabel("Iteration")
    drawn = [ln for _, lines in present for ln in lines]
    shown = sorted({ln[0] for ln in drawn})
    conditions = dict.fromkeys((k, name) for _, _, k, name in drawn if name)
    if len(runs) == 1 and conditions:  # each condition its colour
        handles = [Line2D([], [], color=colour(k), marker="o", ms=3.5, label=name)
                   for k, name in conditions]
    else:
        handles = [h for i, h in enumerate(run_handles(runs, marker="o", ms=3.5)) if i in shown]
        handles += [Line2D([], [], color="0.3", ls=line_style(runs, 0, k)[1], label=name)
                    for k, name in conditions]
    if any_bound:
        handles.append(Line2D([], [], color="0.35", ls="--",
                              label="constraint bound"))
    fig.suptitle(title)
    bottom_legend(fig, handles, 4)
    return fig


def condition_index(run, name):
    return next((k for k, c in enumerate(run["conditions"]) if c["name"] == name), 0)


def fig_damping_history(runs):
    panels = {}
    for i, run in enumerate(runs):
        for root, function, k, name in damping_lines(run):
            panels.setdefault(root, []).append((i, function, k, name))
    multi = any(r["conditions"] for r in runs)
    return fig_function_history(
        runs, [(TEX.get(f"alpha_{root}", rf"$\alpha_{{{root}}}$ (/rev)"), lines)
               for root, lines in panels.items()],
        "Floquet damping of the constrained roots at each flight condition (negative = stable)"
        if multi else "Floquet damping of the lowest lag, flap and torsion modes (negative = stable)",
        ncols=2 if multi else 1)


def fig_frequency_history(runs):
    panels = []
    for f in BEHAVIOUR:
        lines = []
        for i, run in enumerate(runs):
            name = behaviour_function(run, f).partition("@")[2]
            lines.append((i, behaviour_function(run, f), condition_index(run, name), name))
        panels.append((TEX[f], lines))
    return fig_function_history(runs, panels, "Rotating frequencies and autorotational inertia", ncols=2)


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


def condition_label(c):
    return f"{c['name']} (w = {c['weight']:.3g})".replace("$", r"\$")


def fig_objective_by_condition(runs):
    """Each condition's J per iteration and the combined objective, log scale; a condition whose J is
    numerically zero (hover) is named in the legend, not drawn."""
    multi = [r for r in runs if r["conditions"]]
    if not multi:
        return None
    fig, axes = plt.subplots(len(multi), 1, squeeze=False, figsize=(8.2, 1.0 + 3.8 * len(multi)))
    for ax, run in zip(axes[:, 0], multi):
        lines = [(f"objective@{c['name']}", condition_label(c), colour(k), 1.4, 3)
                 for k, c in enumerate(run["conditions"])]
        form = run["objective_form"] or "weighted"
        lines.append(("objective", f"combined ({form})", "black", 2.4, 4.5))
        data = [(series(run, f), label, c, lw, ms) for f, label, c, lw, ms in lines]
        top = max([y.max() for (_, y), *_ in data if len(y) and np.isfinite(y).any()], default=math.nan)
        handles = []
        for (x, y), label, c, lw, ms in data:
            if not len(x):
                continue
            if all(negligible(float(v), top) or v <= 0 for v in y):
                handles.append(Line2D([], [], color=c, lw=lw, ls=":",
                                      label=f"{label}: J \u2248 0, not drawn"))
                continue
            y = np.where(y > 0, y, np.nan)  # log scale
            handles += ax.plot(x, y, color=c, lw=lw, marker="o", ms=ms, label=label)
        ax.set_yscale("log")
        ax.set_ylabel(r"$J$ (4/rev hub-load index)")
        ax.set_xlabel("Iteration")
        if len(multi) > 1:
            ax.set_title(run["plot_label"], fontsize=10, loc="left")
        integer_ticks(ax)
        ax.grid(alpha=0.3, which="both")
        ax.legend(handles=handles, fontsize=8, loc="best")
    fig.suptitle("Objective of each flight condition")
    fig.tight_layout()
    return fig


def fig_hub_loads_by_condition(runs):
    """One panel per condition (of each run with several): the six 4/rev loads, initial (hatched) and
    optimum (solid) in the condition's colour; a shared y axis, numerically zero loads said in words."""
    panels = [(run, k, c) for run in runs for k, c in enumerate(run["conditions"])]
    if not panels:
        return None
    ncols = 1 if len(panels) == 1 else 2
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, sharey=True,
                             figsize=(8.2 if ncols == 1 else 9.5, 1.0 + 2.6 * nrows))
    keys = ("hub_loads_4p_initial", "hub_loads_4p_optimum")
    top = max([abs(c[key][h]) for _, _, c in panels for key in keys for h in HUB if finite(c[key][h])],
              default=math.nan)
    x = np.arange(len(HUB))
    several = len({id(run) for run, _, _ in panels}) > 1
    for ax, (run, k, c) in zip(axes.flat, panels):
        for key, dx, style in [(keys[0], -0.2, dict(color="white", edgecolor=colour(k), hatch="//")),
                               (keys[1], 0.2, dict(color=colour(k), edgecolor="0.2"))]:
            vals = np.array([c[key][h] * 1e3 for h in HUB])
            keep = np.isfinite(vals)
            ax.bar(x[keep] + dx, vals[keep], 0.38, lw=0.8, **style)
        loads = [c[key][h] for key in keys for h in HUB]
        if all(negligible(v, top) for v in loads if finite(v)):
            ax.text(0.5, 0.6, "4/rev loads \u2248 0", transform=ax.transAxes, ha="center", color="0.35")
        title = condition_label(c) + (f" \u2014 {run['plot_label']}" if several else "")
        ax.set_title(title, fontsize=10, loc="left")
        ax.set_xticks(x, ["$F_x$", "$F_y$", "$F_z$", "$M_x$", "$M_y$", "$M_z$"])
        ax.grid(axis="y", alpha=0.3)
        ax.set_axisbelow(True)
    for ax in axes[:, 0]:
        ax.set_ylabel(r"4/rev ($\times 10^{-3}$)")
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    fig.suptitle("4/rev hub loads of each flight condition, initial and optimum")
    bottom_legend(fig, [Patch(facecolor="white", edgecolor="0.3", hatch="//", label="initial"),
                        Patch(facecolor="0.45", edgecolor="0.2", label="optimum")], 2)
    return fig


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
    ("objective_by_condition", fig_objective_by_condition,
     "Objective J (4/rev hub-load index) of each flight condition per iteration, log scale, and the "
     "combined objective the optimizer minimizes (the weighted sum, or the worst condition's J); the "
     "legend gives each condition's weight.", "Objective of each flight condition versus iteration"),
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
     "and optimum; with several flight conditions, those of the condition of the largest weight. "
     "Cf. Lim &amp; Chopra Fig. 4 and Table 6.",
     "Baseline and optimum 4/rev hub loads"),
    ("hub_loads_by_condition", fig_hub_loads_by_condition,
     "4/rev hub forces and moments (&times;10<sup>&minus;3</sup>) of each flight condition, initial "
     "(hatched) and optimum (solid), on one scale.", "Initial and optimum 4/rev hub loads of each "
     "flight condition"),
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


CONDITION_FIGURES = {"objective_by_condition", "hub_loads_by_condition"}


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
        if runs[0].get("kind") in PAGES:  # sweeps or a study (report_sweep.py, report_study.py)
            figures, page = PAGES[runs[0]["kind"]]
            for name, build, _, _ in figures:
                fig = build(runs)
                if fig is not None:
                    writer.figure(name, fig)
                    written.append(name)
            writer.text("index.html", page(runs, [(n, c, a) for n, _, c, a in figures], written))
            return 0
        for name, build, _, _ in FIGURES:
            fig = build(runs)
            if fig is None:
                if name not in CONDITION_FIGURES:  # of several flight conditions: absent otherwise
                    skipped.append(name)
                continue
            writer.figure(name, fig)
            written.append(name)
        writer.text("index.html", index_html(runs, [(n, c, a) for n, _, c, a in FIGURES], written, skipped))
    except OSError as err:
        print(f"error: {out_dir}: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
