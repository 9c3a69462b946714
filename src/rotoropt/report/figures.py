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

# The data and page helpers (report_page.py).
if "read_data" not in globals():  # run as a file, not embedded after report_page.py
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from report_page import (BEHAVIOUR, DAMPING, HUB, BadData, finite, hub_series,  # noqa: F401
                             quantities, read_data, series, index_html, sweep_index_html, sweep_lines)


def colour(i):
    return f"C{i % 10}"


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


# ---------------------------------------------------------------- sweeps

def sweep_curves(sweeps):
    """(colour index, legend label, sweep, [(x, point)]) of every line: one per sweep and value of the
    parameters after the first."""
    curves = []
    for sweep in sweeps:
        for suffix, pts in sweep_lines(sweep):
            label = sweep["plot_label"] if len(sweeps) > 1 or not suffix else ""
            label = ", ".join(t for t in (label, suffix) if t)
            curves.append((len(curves), label, sweep, pts))
    return curves


def draw_sweep_column(ax, curves, column):
    """A sweep quantity against the first parameter: the failed points (no value) are gaps in the lines,
    marked x just above the x axis.  Returns True if a failed point was marked."""
    marked = False
    for i, _, _, pts in curves:
        x = np.array([p[0] for p in pts], float)
        y = np.array([p[1]["numbers"].get(column, math.nan) if p[1]["status"] == "ok" else math.nan
                      for p in pts], float)
        ax.plot(x, y, color=colour(i), lw=1.6, marker="o", ms=3.5)
        bad = ~np.isfinite(y)
        if bad.any():
            marked = True
            # Stacked up from the axis, one row per line, so that no line's marks hide another's.
            ax.plot(x[bad], np.full(int(bad.sum()), 0.03 + 0.05 * (i % 8)), ls="none", marker="x", ms=8, mew=1.8,
                    color=colour(i), transform=ax.get_xaxis_transform(), clip_on=False, zorder=4)
    return marked


def sweep_handles(curves, any_failed):
    handles = [Line2D([], [], color=colour(i), marker="o", ms=3.5, label=label)
               for i, label, _, _ in curves if label]
    if any_failed:
        handles.append(Line2D([], [], ls="none", marker="x", ms=8, mew=1.8, color="0.2",
                              label="failed point (no value)"))
    return handles


def sweep_xlabel(sweeps):
    return " / ".join(dict.fromkeys(s["parameters"][0]["key"] for s in sweeps))


def fig_sweep_objective(sweeps):
    curves = sweep_curves(sweeps)
    fig, ax = plt.subplots(figsize=(8.2, 4.6))
    failed = draw_sweep_column(ax, curves, "J")
    ys = [p[1]["numbers"].get("J", math.nan) for c in curves for p in c[3]]
    ys = [y for y in ys if finite(y)]
    if ys and min(ys) > 0 and max(ys) > 30 * min(ys):
        ax.set_yscale("log")
    ax.set_xlabel(sweep_xlabel(sweeps))
    ax.set_ylabel(r"$J$ (4/rev hub-load index)")
    ax.set_title("Objective over the sweep")
    ax.grid(alpha=0.3)
    handles = sweep_handles(curves, failed)
    if handles:
        bottom_legend(fig, handles, 3)
    else:
        fig.tight_layout()
    return fig


def fig_sweep_damping(sweeps):
    roots = list(dict.fromkeys(r for s in sweeps for r in s["roots"]))
    if not roots:
        return None
    curves = sweep_curves(sweeps)
    ncols = 1 if len(roots) <= 3 else 2
    nrows = math.ceil(len(roots) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, sharex=True,
                             figsize=(8.2 if ncols == 1 else 9.5, 0.9 + 2.2 * nrows))
    failed = False
    for ax, root in zip(axes.flat, roots):
        failed |= draw_sweep_column(ax, curves, f"alpha_{root}")
        ax.axhline(0.0, color="0.35", ls="--", lw=1.0, zorder=1)
        ax.set_ylabel(TEX.get(f"alpha_{root}", rf"$\alpha_{{{root}}}$ (/rev)"))
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(roots):]:
        ax.set_visible(False)
    for ax in axes.flat[max(0, len(roots) - ncols):len(roots)]:
        ax.xaxis.set_tick_params(labelbottom=True)
        ax.set_xlabel(sweep_xlabel(sweeps))
    handles = sweep_handles(curves, failed) + [
        Line2D([], [], color="0.35", ls="--", lw=1.0, label="stability boundary")]
    fig.suptitle("Floquet damping of every root over the sweep (negative = stable)")
    bottom_legend(fig, handles, 3)
    return fig


SWEEP_FIGURES = [
    ("sweep_objective", fig_sweep_objective,
     "Objective J (Eq. 22, the 4/rev hub-load index) against the first swept parameter, one line per "
     "sweep and value of the other parameters; &times; marks a point that did not converge or was "
     "refused.", "Objective J versus the swept parameter"),
    ("sweep_damping", fig_sweep_damping,
     "Floquet damping &alpha; (per rev, real part of each root; negative = stable) of every root "
     "against the first swept parameter.", "Damping of every Floquet root versus the swept parameter"),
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
        if runs[0].get("kind") == "sweep":
            for name, build, _, _ in SWEEP_FIGURES:
                fig = build(runs)
                if fig is not None:
                    writer.figure(name, fig)
                    written.append(name)
            writer.text("index.html", sweep_index_html(runs, [(n, c, a) for n, _, c, a in SWEEP_FIGURES], written))
            return 0
        for name, build, _, _ in FIGURES:
            fig = build(runs)
            if fig is None:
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
