"""A sweep in the report (docs/sweep.md, docs/report.md): sweep.json read and checked, its page, and its
figures (J, every blade-frame root's damping and, with a multiblade stage, every multiblade root's
damping against the first swept parameter). One script with report_page.py
before it and figures.py after it (the program embeds the three in that order): the page and plotting
helpers it calls are theirs."""

# ---------------------------------------------------------------- reading

MULTIBLADE_TYPES = ("collective", "progressive", "regressive", "differential")


def multiblade_of(root):
    """(label, type) of a multiblade column suffix "<label>_<type>" (type collective, differential, or
    progressive/regressive with an optional harmonic: "1F_progressive2"), else None."""
    label, _, kind = root.rpartition("_")
    base = kind.rstrip("0123456789")
    if not label or base not in MULTIBLADE_TYPES or (base != kind and base in ("collective", "differential")):
        return None
    return label, kind


def split_roots(roots):
    """The blade-frame roots and the multiblade ones [(label, type, column suffix)] of a sweep's alpha_
    columns (docs/sweep.md): with multiblade columns, a bare label that is none of their blade modes
    is a fixed-frame state (type "fixed")."""
    multiblade = [(m[0], m[1], r) for r in roots for m in [multiblade_of(r)] if m]
    if not multiblade:
        return list(roots), []
    modes = {m[0] for m in multiblade}
    blade = [r for r in roots if not multiblade_of(r) and r in modes]
    fixed = [(r, "fixed", r) for r in roots if not multiblade_of(r) and r not in modes]
    return blade, multiblade + fixed


def read_sweep(raw, path):
    """A sweep of data.json (sweep.json of `rotoropt sweep`, docs/sweep.md), checked: its parameters
    (key, values) and points (the parameters' values, status, message, the numbers by column; null
    numbers become NaN)."""
    sweep = {"kind": "sweep", "label": _get(raw, "label", "str", path)}
    plot_label = sweep["label"].replace("$", r"\$")
    sweep["plot_label"] = " " + plot_label if plot_label.startswith("_") else plot_label
    for key in ["dir", "case", "condition", "program"]:
        sweep[key] = _get(raw, key, "str", path, required=False) or ""
    parameters = []
    for i, p in enumerate(_objects(raw, "parameters", path)):
        where = f"{path}.parameters[{i}]"
        values = _get(p, "values", "list", where)
        parameters.append({"key": _get(p, "key", "str", where),
                           "values": [_get({"v": v}, "v", "num", f"{where}.values[{j}]")
                                      for j, v in enumerate(values)]})
    if not parameters:
        raise BadData(f"{path}.parameters", "no parameters")
    sweep["parameters"] = parameters
    # A sweep study of python3 -m rotoropt.study: its study.json's kind and counts.
    study = _get(raw, "study", "dict", path, required=False)
    sweep["study"] = None if study is None else {
        "study": _get(study, "study", "str", f"{path}.study"), "unit": _get(study, "unit", "str", f"{path}.study"),
        **{k: int(_get(study, k, "num", f"{path}.study")) for k in ("size", "ok", "failed")}}
    columns = _get(raw, "columns", "list", path)
    for j, c in enumerate(columns):
        if not isinstance(c, str):
            raise BadData(f"{path}.columns[{j}]", f"expected a string, got {_type_name(c)}")
    keys = [p["key"] for p in parameters]
    numeric = [c for c in columns if c not in keys and c not in ("status", "exit_status", "message")]
    sweep["roots"], sweep["multiblade"] = split_roots([c[len("alpha_"):] for c in numeric
                                                       if c.startswith("alpha_")])
    points = []
    for i, pt in enumerate(_objects(raw, "points", path)):
        where = f"{path}.points[{i}]"
        point = {"values": [_get(pt, k, "num", where) for k in keys],
                 "status": _get(pt, "status", "str", where),
                 "message": _get(pt, "message", "str", where, required=False) or "",
                 "numbers": {c: _get(pt, c, "num", where, required=False) for c in numeric}}
        if not all(finite(v) for v in point["values"]):
            raise BadData(where, "a parameter value is missing or not a finite number")
        point["numbers"] = {c: math.nan if v is None else v for c, v in point["numbers"].items()}
        points.append(point)
    sweep["points"] = points
    return sweep


def read_sweeps(data):
    raw = _objects(data, "sweeps", "")
    if not raw:
        raise BadData("sweeps", "no sweeps")
    return [read_sweep(r, f"sweeps[{i}]") for i, r in enumerate(raw)]


# ---------------------------------------------------------------- sweeps

def sweep_lines(sweep):
    """The lines of a sweep's figures: one per combination of the parameters after the first, each
    (label suffix, [(x, point)] in increasing x)."""
    groups = {}
    for point in sweep["points"]:
        groups.setdefault(tuple(point["values"][1:]), []).append((point["values"][0], point))
    keys = [p["key"] for p in sweep["parameters"][1:]]
    return [(", ".join(f"{k} = {v:.6g}" for k, v in zip(keys, rest)), sorted(pts, key=lambda t: t[0]))
            for rest, pts in groups.items()]


def sweep_summary_table(sweeps):
    head = "".join(f'<th class="l">{e(s["label"])}</th>' for s in sweeps)

    def values(p):
        v = p["values"]
        return f"{len(v)} values, {min(v):.6g} &ndash; {max(v):.6g}" if len(v) > 2 else \
            ", ".join(f"{x:.6g}" for x in v)

    rows = [("case", lambda s: e(s["case"])),
            ("condition", lambda s: e(s["condition"]) or "&ndash;"),
            ("parameters", lambda s: "<br>".join(f"{e(p['key'])}: {values(p)}" for p in s["parameters"])),
            ("points", lambda s: str(len(s["points"]))),
            ("ok", lambda s: str(sum(p["status"] == "ok" for p in s["points"]))),
            ("failed", lambda s: str(sum(p["status"] != "ok" for p in s["points"]))),
            ("program", lambda s: e(s["program"]) or "&ndash;")]
    body = "".join(f'<tr><th class="l">{name}</th>' + "".join(f'<td class="l">{cell(s)}</td>' for s in sweeps)
                   + "</tr>" for name, cell in rows)
    return f'<table><tr><th class="l">sweep</th>{head}</tr>{body}</table>'


def sweep_points_table(sweep):
    """One row per point: the parameters, status, J, every root's damping (blade frame, then
    multiblade); a failure's message on the row below it."""
    keys = [p["key"] for p in sweep["parameters"]]
    roots = sweep["roots"] + [m[2] for m in sweep["multiblade"]]
    names = [f"&alpha;<sub>{e(r)}</sub>" for r in sweep["roots"]] + [
        f"&alpha;<sub>{e(label)}</sub> {e(kind)}" for label, kind, _ in sweep["multiblade"]]
    head = "".join(f'<th>{e(k)}</th>' for k in keys) + '<th class="l">status</th><th>J</th>' + "".join(
        f"<th>{n}</th>" for n in names)
    width = len(keys) + 2 + len(roots)
    rows = []
    for p in sweep["points"]:
        ok = p["status"] == "ok"
        cells = "".join(f"<td>{v:.6g}</td>" for v in p["values"])
        cells += f'<td class="l{"" if ok else " unsafe"}">{e(p["status"])}</td>'
        cells += f"<td>{fmt_sig(p['numbers'].get('J', math.nan), 6)}</td>"
        cells += "".join(f"<td>{fmt_fixed(p['numbers'].get('alpha_' + r, math.nan), 5)}</td>"
                         for r in roots)
        rows.append(f"<tr>{cells}</tr>")
        if p["message"]:  # the failure (or a warning), on a row of its own below the point
            rows.append(f'<tr><td class="l note" colspan="{width}">{e(p["message"])}</td></tr>')
    return f'<div class="wide"><table><tr>{head}</tr>{"".join(rows)}</table></div>'


def sweep_index_html(sweeps, figures, written):
    """The page of a sweep report; figures: (name, caption, alt) in order, written: those drawn."""
    labels = ", ".join(s["label"] for s in sweeps)
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>rotoropt sweep report: {e(labels)}</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>rotoropt sweep report</h1>",
        f"<p>{len(sweeps)} sweep{'s' if len(sweeps) != 1 else ''}: {e(labels)}. Each point is the "
        "analysis of <code>rotoropt analyze</code> with stability; failed points are gaps in the lines, "
        "marked &times; just above the x axis.</p>",
        *[f'<p class="study">{e(s["label"])} is a study of <code>python3 -m rotoropt.study</code> (kind sweep, '
          f'{e(s["study"]["study"])}): {s["study"]["size"]} {e(s["study"]["unit"])}, {s["study"]["ok"]} ok, '
          f'{s["study"]["failed"]} failed.</p>' for s in sweeps if s["study"]],
        "<h2>Summary</h2>", sweep_summary_table(sweeps), "<h2>Figures</h2>"]
    number = 0
    for name, caption, alt in figures:
        if name not in written:
            continue
        number += 1
        parts.append(
            f'<figure id="{name}"><img src="{name}.svg" alt="{e(alt)}" style="width:100%;max-width:900px">'
            f"<figcaption>Figure {number}. {caption} "
            f'(<a href="{name}.png">PNG</a>, <a href="{name}.svg">SVG</a>)</figcaption></figure>')
    parts.append("<h2>Points</h2>")
    for sweep in sweeps:
        parts += [f"<h3>{e(sweep['label'])}</h3>", sweep_points_table(sweep)]
    parts.append("</body></html>\n")
    return "\n".join(parts)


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


LINE_STYLES = ["-", "--", ":", "-."]
TYPE_MARKERS = {"collective": "o", "progressive": "^", "regressive": "v", "differential": "s", "fixed": "D"}


def fig_sweep_multiblade(sweeps):
    """Every multiblade root's damping against the first parameter: one panel per blade mode (a line
    per multiblade type, coloured by type) and per fixed-frame state; the sweeps and values of the
    other parameters by line style. None without multiblade columns."""
    panels = list(dict.fromkeys(label for s in sweeps for label, _, _ in s["multiblade"]))
    if not panels:
        return None
    kinds = list(dict.fromkeys(kind for s in sweeps for _, kind, _ in s["multiblade"]))
    curves = sweep_curves(sweeps)
    ncols = 1 if len(panels) <= 3 else 2
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, sharex=True,
                             figsize=(8.2 if ncols == 1 else 9.5, 1.2 + 2.2 * nrows))
    failed = False
    for ax, label in zip(axes.flat, panels):
        fixed = False
        for i, _, sweep, pts in curves:
            x = np.array([p[0] for p in pts], float)
            for kind in kinds:
                column = next((c for lb, k, c in sweep["multiblade"] if lb == label and k == kind), None)
                if column is None:
                    continue
                fixed |= kind == "fixed"
                y = np.array([p[1]["numbers"].get(f"alpha_{column}", math.nan) if p[1]["status"] == "ok"
                              else math.nan for p in pts], float)
                ax.plot(x, y, color=colour(kinds.index(kind)), ls=LINE_STYLES[i % len(LINE_STYLES)], lw=1.4,
                        marker=TYPE_MARKERS.get(kind.rstrip("0123456789"), "o"), ms=3.5, mfc="none")
                bad = ~np.isfinite(y)
                if bad.any():
                    failed = True
                    ax.plot(x[bad], np.full(int(bad.sum()), 0.03 + 0.05 * (i % 8)), ls="none", marker="x", ms=8,
                            mew=1.8, color="0.2", transform=ax.get_xaxis_transform(), clip_on=False, zorder=4)
        ax.axhline(0.0, color="0.35", ls="--", lw=1.0, zorder=1)
        name = label.replace("$", r"\$")
        ax.set_ylabel(r"$\alpha$ (/rev)")
        ax.set_title(f"{name} (fixed-frame state)" if fixed else f"{name} (multiblade)", fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax in axes.flat[max(0, len(panels) - ncols):len(panels)]:
        ax.xaxis.set_tick_params(labelbottom=True)
        ax.set_xlabel(sweep_xlabel(sweeps))
    handles = [Line2D([], [], color=colour(j), marker=TYPE_MARKERS.get(k.rstrip("0123456789"), "o"), ms=3.5,
                      mfc="none", label=k) for j, k in enumerate(kinds)]
    handles += [Line2D([], [], color="0.2", ls=LINE_STYLES[i % len(LINE_STYLES)], label=label)
                for i, label, _, _ in curves if label]
    if failed:
        handles.append(Line2D([], [], ls="none", marker="x", ms=8, mew=1.8, color="0.2",
                              label="failed point (no value)"))
    handles.append(Line2D([], [], color="0.35", ls="--", lw=1.0, label="stability boundary"))
    fig.suptitle("Multiblade Floquet damping over the sweep (negative = stable)")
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
    ("sweep_multiblade", fig_sweep_multiblade,
     "Multiblade Floquet damping &alpha; (per rev; negative = stable) of every multiblade root against "
     "the first swept parameter: a panel per blade mode, one line per multiblade type (collective, "
     "progressive, regressive, differential), and a panel per fixed-frame state; without fixed-frame "
     "states each type has its blade-frame root's &alpha;, so the lines coincide.",
     "Damping of every multiblade root versus the swept parameter"),
]
