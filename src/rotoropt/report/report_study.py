"""A study of `python3 -m rotoropt.study` in the report (docs/studies.md, docs/report.md "Studies"): a
multi-start's spread of optima and a Monte Carlo's distributions of J and of the constrained roots'
damping, read from data.json's "study" (study.json and results.csv, checked against each other by
report/study_data.cpp), their pages and figures. One script with report_page.py and report_sweep.py
before it and figures.py after it (the program embeds the four in that order): the page and plotting
helpers it calls are theirs."""

STUDY_KINDS = ("multistart", "montecarlo")


# ---------------------------------------------------------------- reading

def read_kind(data):
    """The report of data.json's "kind" other than an optimization: sweeps, or one study."""
    kind = data.get("kind")
    if kind == "sweep":
        return read_sweeps(data)
    if kind in STUDY_KINDS:
        return [read_study(_get(data, "study", "dict", ""), "study", kind)]
    raise BadData("kind", f"expected sweep, multistart or montecarlo, got {json.dumps(kind)}")


def _names(raw, key, path):
    items = _get(raw, key, "list", path)
    for j, s in enumerate(items):
        if not isinstance(s, str):
            raise BadData(f"{path}.{key}[{j}]", f"expected a string, got {_type_name(s)}")
    return items


def _maybe_bool(raw, key, path):
    """true, false or null (a failed unit's)."""
    return None if raw.get(key) is None else _get(raw, key, "bool", path)


def read_constraint(c, path):
    return {"name": _get(c, "name", "str", path), "function": _get(c, "function", "str", path),
            "bound": _get(c, "bound", "num", path), "upper": _get(c, "upper", "bool", path),
            "scale": _get(c, "scale", "num", path)}


def read_study(raw, path, kind):
    """The study of data.json, checked, with only the fields the report uses (numbers as float, null as
    NaN)."""
    if _get(raw, "kind", "str", path) != kind:
        raise BadData(f"{path}.kind", f"expected {kind!r} (data.json's kind)")
    study = {"kind": kind}
    for key in ["label", "dir", "case", "study", "unit"]:
        study[key] = _get(raw, key, "str", path)
    for key in ["size", "ok", "failed"]:
        study[key] = int(_get(raw, key, "num", path))
    seed = _get(raw, "seed", "num", path, required=False)
    study["seed"] = None if seed is None or not finite(seed) else int(seed)
    study["constraints"] = [read_constraint(c, f"{path}.constraints[{i}]")
                            for i, c in enumerate(_objects(raw, "constraints", path))]
    rows = []
    for i, r in enumerate(_objects(raw, "rows", path)):
        where = f"{path}.rows[{i}]"
        row = {"index": i, "status": _get(r, "status", "str", where),
               "message": _get(r, "message", "str", where), "J": _get(r, "J", "num", where)}
        if kind == "multistart":
            row["feasible"] = _maybe_bool(r, "feasible", where)
            for key in ["max_violation", "iterations", "analyses", "J_start", "J_over_J0"]:
                row[key] = _get(r, key, "num", where)
            row["active"] = _names(r, "active", where)
            row["optimum"] = _numbers(_get(r, "optimum_design", "dict", where), f"{where}.optimum_design")
        else:
            row["functions"] = _numbers(_get(r, "functions", "dict", where), f"{where}.functions")
            row["violated"] = _names(r, "violated", where)
        rows.append(row)
    if len(rows) != study["size"]:
        raise BadData(f"{path}.rows", f"{len(rows)} rows, but size {study['size']}")
    study["rows"] = rows
    if kind == "multistart":
        study["J0"] = _get(raw, "J0", "num", path)
        study["variables"] = [{"name": _get(v, "name", "str", p), "quantity": _get(v, "quantity", "str", p),
                               "unit": _get(v, "unit", "str", p), "element": int(_get(v, "element", "num", p)),
                               "lower": _get(v, "lower", "num", p), "upper": _get(v, "upper", "num", p)}
                              for i, v in enumerate(_objects(raw, "variables", path))
                              for p in [f"{path}.variables[{i}]"]]
        best = raw.get("best")
        if best is not None:
            p = f"{path}.best"
            best = {"start": int(_get(_get(raw, "best", "dict", path), "start", "num", p)),
                    "J": _get(best, "J", "num", p), "J_over_J0": _get(best, "J_over_J0", "num", p),
                    "rechecked": _get(best, "rechecked", "bool", p), "violations": _names(best, "violations", p)}
            if not 0 <= best["start"] < len(rows):
                raise BadData(f"{p}.start", "not a start of the study")
        study["best"] = best
    else:
        study["fractions"] = [{"name": _get(f, "name", "str", p), "fraction": _get(f, "fraction", "num", p),
                               "count": int(_get(f, "count", "num", p))}
                              for i, f in enumerate(_objects(raw, "fractions", path))
                              for p in [f"{path}.fractions[{i}]"]]
        if [f["name"] for f in study["fractions"]] != [c["name"] for c in study["constraints"]]:
            raise BadData(f"{path}.fractions", "not one per constraint, in the constraints' order")
        any_ = _get(raw, "violating_any", "dict", path)
        study["violating_any"] = {"fraction": _get(any_, "fraction", "num", f"{path}.violating_any"),
                                  "count": int(_get(any_, "count", "num", f"{path}.violating_any"))}
        study["nominal"] = _numbers(_get(raw, "nominal", "dict", path, required=False) or {}, f"{path}.nominal")
        scatter = _get(raw, "scatter", "dict", path, required=False) or {}
        study["scatter"] = {k: [_get({"v": v}, "v", "num", f"{path}.scatter.{k}[{j}]")
                                for j, v in enumerate(_get(scatter, k, "list", f"{path}.scatter"))]
                            for k in scatter}
    return study


# ---------------------------------------------------------------- words and tables

def percent(fraction):
    return f"{100.0 * fraction:.3g} %" if finite(fraction) else "&ndash;"


def study_kind_name(study):
    return {"multistart": "multi-start", "montecarlo": "Monte Carlo"}[study["kind"]]


def feasible_rows(study):
    return [r for r in study["rows"] if r["feasible"] is True and finite(r["J"])]


def best_words(study):
    """The multi-start's best start in words, a block of class stable (re-check passed) or warning."""
    best, n = study["best"], study["size"]
    if best is None:
        return (f'<div id="best" class="warning">No start of the {n} reached a feasible optimum '
                f"({study['ok']} ok, {study['failed']} failed): there is no best design.</div>")
    feasible = len(feasible_rows(study))
    said = (f"The best of the {n} starts is start {best['start']}: J/J<sub>0</sub> = "
            f"{fmt_sig(best['J_over_J0'], 4)} (J = {fmt_sig(best['J'], 4)}); {feasible} of the {n} starts "
            "ended feasible.")
    if best["rechecked"]:
        return f'<div id="best" class="stable">{said} Its re-check (best.toml analysed again) passed.</div>'
    why = f": it violates {e(', '.join(best['violations']))}" if best["violations"] else ""
    return (f'<div id="best" class="warning">{said} Its re-check (best.toml analysed again) '
            f'<span class="unsafe">did not pass</span>{why}.</div>')


def violation_words(study):
    """Each constraint's violated fraction in words, one line each, and the share violating any."""
    n, failed = study["ok"], study["failed"]
    lines = [f"{percent(f['fraction'])} of the {n} sampled blades violate {e(f['name'])}"
             for f in study["fractions"]] if n else []
    if not n:
        lines.append("no sample was analysed: no fraction to give")
    elif study["fractions"]:
        lines.append(f"{percent(study['violating_any']['fraction'])} of the {n} sampled blades violate at "
                     "least one constraint")
    else:
        lines.append("the case has no [optimization] constraints: no fraction to give")
    note = (f'<p class="note">{failed} of the {study["size"]} samples failed (no analysis): '
            f'{"it is" if failed == 1 else "they are"} not counted.</p>' if failed else "")
    cls = "warning" if study["violating_any"]["count"] else "stable"
    return (f'<div id="fractions" class="{cls}"><ul>' + "".join(f"<li>{line}</li>" for line in lines)
            + f"</ul>{note}</div>")


def study_summary_table(study):
    rows = [("study", e(study["study"])), ("case", e(study["case"])), ("kind", e(study["kind"])),
            (study["unit"], str(study["size"])), ("ok", str(study["ok"])), ("failed", str(study["failed"]))]
    if study["seed"] is not None:
        rows.append(("seed", str(study["seed"])))
    if study["kind"] == "multistart":
        rows += [("feasible optima", str(len(feasible_rows(study)))), ("J<sub>0</sub>", fmt_sig(study["J0"], 6)),
                 ("free variables", str(len(study["variables"])))]
    else:
        js = np.array([r["J"] for r in study["rows"] if r["status"] == "ok" and finite(r["J"])], float)
        if js.size:
            rows.append(("J of the ok samples", f"mean {fmt_sig(float(js.mean()), 4)}, standard deviation "
                         f"{fmt_sig(float(js.std()), 4)}, {fmt_sig(float(js.min()), 4)} &ndash; "
                         f"{fmt_sig(float(js.max()), 4)}"))
        for prop, sd in study["scatter"].items():
            rows.append((f"scatter of {e(prop)}", "relative standard deviation by element: "
                         + ", ".join(fmt_sig(s, 3) for s in sd)))
    body = "".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="kv">{body}</table>'


def starts_table(study):
    """One row per start; a failure's message on the row below it; the best start bold."""
    best = study["best"]["start"] if study["best"] else None
    head = ('<tr><th>start</th><th class="l">status</th><th class="l">feasible</th><th>J</th>'
            '<th>J/J<sub>0</sub></th><th>J<sub>start</sub>/J<sub>0</sub></th><th>max violation</th>'
            '<th>iterations</th><th class="l">active constraints</th></tr>')
    rows = []
    for r in study["rows"]:
        ok = r["status"] == "ok"
        feasible = {True: "yes", False: '<span class="unsafe">no</span>', None: "&ndash;"}[r["feasible"]]
        j_start = r["J_start"] / study["J0"] if finite(study["J0"]) and study["J0"] > 0 else math.nan
        mark = " &#9733; best" if r["index"] == best else ""
        cls = ' class="kept"' if r["index"] == best else ""
        rows.append(f"<tr{cls}><td style=\"white-space:nowrap\">{r['index']}{mark}</td>"
                    f"<td class=\"l{'' if ok else ' unsafe'}\">{e(r['status'])}</td>"
                    f"<td class=\"l\">{feasible}</td><td>{fmt_sig(r['J'], 6)}</td>"
                    f"<td>{fmt_sig(r['J_over_J0'], 4)}</td><td>{fmt_sig(j_start, 4)}</td>"
                    f"<td>{fmt_sig(r['max_violation'], 3)}</td><td>{fmt_sig(r['iterations'], 6)}</td>"
                    f"<td class=\"l\">{e('; '.join(r['active'])) or '&ndash;'}</td></tr>")
        if r["message"] and not ok:
            rows.append(f'<tr><td class="l note" colspan="9">{e(r["message"])}</td></tr>')
    return f'<div class="wide"><table>{head}{"".join(rows)}</table></div>'


def bound_text(c):
    return f"{'&le;' if c['upper'] else '&ge;'} {fmt_sig(c['bound'], 6)}"


def fractions_table(study):
    n = study["ok"]
    if not study["constraints"]:
        return '<p class="note">The case has no [optimization] constraints.</p>'
    head = ('<tr><th class="l">constraint</th><th class="l">function</th><th class="l">bound</th>'
            '<th>nominal</th><th>violating samples</th><th>fraction</th></tr>')
    rows = []
    for c, f in zip(study["constraints"], study["fractions"]):
        nominal = study["nominal"].get(c["function"], math.nan)
        rows.append(f'<tr><td class="l">{e(c["name"])}</td><td class="l">{e(c["function"])}</td>'
                    f'<td class="l">{bound_text(c)}</td><td>{fmt_sig(nominal, 4)}</td>'
                    f"<td>{f['count']} of {n}</td><td>{percent(f['fraction'])}</td></tr>")
    a = study["violating_any"]
    rows.append(f'<tr><td class="l" colspan="4">at least one</td><td>{a["count"]} of {n}</td>'
                f"<td>{percent(a['fraction'])}</td></tr>")
    return f"<table>{head}{''.join(rows)}</table>"


def failed_samples_table(study):
    failed = [r for r in study["rows"] if r["status"] != "ok"]
    if not failed:
        return '<p class="note">Every sample was analysed.</p>'
    body = "".join(f'<tr><td>{r["index"]}</td><td class="l unsafe">{e(r["status"])}</td>'
                   f'<td class="l">{e(r["message"])}</td></tr>' for r in failed)
    return f'<table><tr><th>sample</th><th class="l">status</th><th class="l">message</th></tr>{body}</table>'


def study_index_html(studies, figures, written):
    """The page of a multi-start or Monte Carlo study; figures: (name, caption, alt), written: those
    drawn."""
    study = studies[0]
    kind = study_kind_name(study)
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>rotoropt {e(study['kind'])} study report: {e(study['label'])}</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>rotoropt {kind} study report</h1>",
        f"<p>{e(study['label'])}: a {e(study['kind'])} study of <code>python3 -m rotoropt.study</code> "
        f"({e(study['study'])}, case {e(study['case'])}): {study['size']} {e(study['unit'])}, "
        f"{study['ok']} ok, {study['failed']} failed.</p>",
        best_words(study) if study["kind"] == "multistart" else violation_words(study),
        "<h2>Summary</h2>", study_summary_table(study), "<h2>Figures</h2>"]
    number = 0
    for name, caption, alt in figures:
        if name not in written:
            parts.append(f'<p class="note" id="{name}">Not drawn: {e(alt)} ({NOT_DRAWN[name]}).</p>')
            continue
        number += 1
        parts.append(
            f'<figure id="{name}"><img src="{name}.svg" alt="{e(alt)}" style="width:100%;max-width:900px">'
            f"<figcaption>Figure {number}. {caption} "
            f'(<a href="{name}.png">PNG</a>, <a href="{name}.svg">SVG</a>)</figcaption></figure>')
    if study["kind"] == "multistart":
        parts += ["<h2>Starts</h2>", starts_table(study)]
    else:
        parts += ["<h2>Violated constraints</h2>", fractions_table(study), "<h2>Failed samples</h2>",
                  failed_samples_table(study)]
    parts.append("</body></html>\n")
    return "\n".join(parts)


NOT_DRAWN = {"multistart_design": "no start ended feasible, or the study has no free variables",
             "montecarlo_damping": "the case constrains no root's damping alpha_",
             "multistart_optima": "no start has an optimum", "montecarlo_objective": "no sample was analysed"}


# ---------------------------------------------------------------- figures

def fig_multistart_optima(studies):
    """Each start's optimum J/J0 against the start index: feasible filled, infeasible hollow, failed
    (no optimum) marked x above the axis, the best a star; each start's own J/J0 a grey dot joined to
    its optimum."""
    study = studies[0]
    rows, j0 = study["rows"], study["J0"]
    x = np.array([r["index"] for r in rows], float)
    y = np.array([r["J_over_J0"] for r in rows], float)
    if not np.isfinite(y).any():
        return None
    y0 = np.array([r["J_start"] / j0 if finite(j0) and j0 > 0 else math.nan for r in rows], float)
    feasible = np.array([r["feasible"] is True for r in rows]) & np.isfinite(y)
    infeasible = ~feasible & np.isfinite(y)
    failed = ~np.isfinite(y)
    fig, ax = plt.subplots(figsize=(8.2, 4.6))
    handles = []
    both = np.isfinite(y0) & np.isfinite(y)
    if both.any():
        ax.vlines(x[both], y0[both], y[both], color="0.75", lw=0.9, zorder=1)
        ax.plot(x[np.isfinite(y0)], y0[np.isfinite(y0)], ls="none", marker=".", color="0.55", zorder=2)
        handles.append(Line2D([], [], ls="none", marker=".", color="0.55",
                              label="start's J/J0 (joined to its optimum)"))
    if feasible.any():
        ax.plot(x[feasible], y[feasible], ls="none", marker="o", ms=7, color="C0", zorder=3)
        handles.append(Line2D([], [], ls="none", marker="o", ms=7, color="C0", label="feasible optimum"))
    if infeasible.any():
        ax.plot(x[infeasible], y[infeasible], ls="none", marker="o", ms=9, mfc="none", mew=1.8, color="C3",
                zorder=3)
        handles.append(Line2D([], [], ls="none", marker="o", ms=9, mfc="none", mew=1.8, color="C3",
                              label="infeasible optimum"))
    if failed.any():
        ax.plot(x[failed], np.full(int(failed.sum()), 0.04), ls="none", marker="x", ms=9, mew=2, color="C3",
                transform=ax.get_xaxis_transform(), clip_on=False, zorder=4)
        handles.append(Line2D([], [], ls="none", marker="x", ms=9, mew=2, color="C3", label="failed (no optimum)"))
    if study["best"] is not None:
        b = study["best"]["start"]
        ax.plot([x[b]], [y[b]], ls="none", marker="*", ms=19, color="gold", mec="k", mew=0.8, zorder=5)
        handles.append(Line2D([], [], ls="none", marker="*", ms=15, color="gold", mec="k", mew=0.8,
                              label=f"best (start {b})"))
    ax.axhline(1.0, color="0.35", ls="--", lw=1.0, zorder=0)
    handles.append(Line2D([], [], color="0.35", ls="--", lw=1.0, label="initial design (J = J0)"))
    values = np.concatenate([y[np.isfinite(y)], y0[np.isfinite(y0)], [1.0]])
    if values.min() > 0 and values.max() > 30 * values.min():
        ax.set_yscale("log")
    ax.set_xlabel("start")
    ax.set_ylabel(TEX["objective"])
    integer_ticks(ax)
    ax.set_title(f"Optima of the {study['size']} starts")
    ax.grid(alpha=0.3)
    bottom_legend(fig, handles, 3)
    return fig


def element_steps(elements, values):
    """A value per element as a piecewise-constant line, element k over [k - 1/2, k + 1/2]."""
    x = np.repeat(np.asarray(elements, float), 2) + np.tile([-0.5, 0.5], len(elements))
    return x, np.repeat(np.asarray(values, float), 2)


def fig_multistart_design(studies):
    """The best design's variables by element, one panel per quantity, against the band (min to max)
    of every feasible optimum, with the side constraints dashed."""
    study = studies[0]
    feasible = feasible_rows(study)
    if not feasible or not study["variables"]:
        return None
    best = study["rows"][study["best"]["start"]] if study["best"] is not None else None
    order = list(dict.fromkeys((v["quantity"], v["unit"]) for v in study["variables"]))
    ncols = 1 if len(order) <= 2 else 2
    nrows = math.ceil(len(order) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, figsize=(8.2 if ncols == 1 else 9.5, 1.0 + 2.4 * nrows))
    for ax, (quantity, unit) in zip(axes.flat, order):
        dvs = sorted((v for v in study["variables"] if v["quantity"] == quantity), key=lambda v: v["element"])
        el = np.array([v["element"] for v in dvs], float)
        values = np.array([[r["optimum"].get(v["name"], math.nan) for v in dvs] for r in feasible], float)
        known = np.isfinite(values).any(axis=0)  # nanmin of no value warns: NaN there
        lo = np.where(known, np.min(np.where(np.isfinite(values), values, np.inf), axis=0), math.nan)
        hi = np.where(known, np.max(np.where(np.isfinite(values), values, -np.inf), axis=0), math.nan)
        x, band_lo = element_steps(el, lo)
        ax.fill_between(x, band_lo, element_steps(el, hi)[1], color="C0", alpha=0.25, lw=0)
        for key in ("lower", "upper"):
            ax.plot(*element_steps(el, [v[key] for v in dvs]), color="0.4", ls="--", lw=1.0)
        if best is not None:
            y = [best["optimum"].get(v["name"], math.nan) for v in dvs]
            ax.plot(*element_steps(el, y), color="C1", lw=2)
            ax.plot(el, y, ls="none", color="C1", marker="o", ms=4)
        name, _, sub = quantity.replace("$", "").partition("_")
        symbol = rf"${name}_{{{sub}}}$" if sub and name else quantity.replace("$", r"\$")
        ax.set_ylabel(f"{symbol} ({unit})" if unit != "-" else symbol)
        ax.set_xlabel("element (1 = root)")
        ax.set_xticks(el)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(order):]:
        ax.set_visible(False)
    handles = [Patch(color="C0", alpha=0.25, label=f"feasible optima, min to max ({len(feasible)} starts)"),
               Line2D([], [], color="0.4", ls="--", lw=1.0, label="side constraints")]
    if best is not None:
        handles.insert(0, Line2D([], [], color="C1", lw=2, marker="o", ms=4, label=f"best (start {best['index']})"))
    fig.suptitle("Spanwise design variables of the optima")
    bottom_legend(fig, handles, 3)
    return fig


def ok_values(study, function):
    key = (lambda r: r["J"]) if function == "J" else (lambda r: r["functions"].get(function, math.nan))
    v = np.array([key(r) for r in study["rows"] if r["status"] == "ok"], float)
    return v[np.isfinite(v)]


def histogram_bins(values):
    return int(min(30, max(5, round(math.sqrt(values.size)))))


def edges_through(values, point):
    """Histogram bin edges over the values, one of them at `point` (a bound: no bin straddles it)."""
    lo, hi = float(values.min()), float(values.max())
    width = (hi - lo) / histogram_bins(values) if hi > lo else max(abs(hi), 1e-6) * 0.05
    first = math.floor((lo - point) / width)
    count = max(1, math.ceil((hi - point) / width) - first)
    return point + width * np.arange(first, first + count + 1)


def violates(c, f):
    """The study's violation of a constraint: (upper ? f - bound : bound - f) / scale > 0."""
    return ((f - c["bound"]) if c["upper"] else (c["bound"] - f)) / c["scale"] > 0


def fig_montecarlo_objective(studies):
    study = studies[0]
    js = ok_values(study, "J")
    if not js.size:
        return None
    fig, ax = plt.subplots(figsize=(8.2, 4.4))
    ax.hist(js, bins=histogram_bins(js), color="C0", alpha=0.75, edgecolor="white")
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    handles = [Patch(color="C0", alpha=0.75, label=f"{js.size} analysed samples")]
    nominal = study["nominal"].get("J", study["nominal"].get("objective", math.nan))
    if finite(nominal):
        ax.axvline(nominal, color="k", ls="--", lw=1.4)
        handles.append(Line2D([], [], color="k", ls="--", lw=1.4, label=f"nominal blade, J = {nominal:.4g}"))
    ax.axvline(float(js.mean()), color="C1", lw=1.4)
    handles.append(Line2D([], [], color="C1", lw=1.4, label=f"mean, J = {js.mean():.4g}"))
    ax.set_xlabel(r"$J$ (4/rev hub-load index)")
    ax.set_ylabel("samples")
    ax.set_title("Distribution of the objective over the scattered blades")
    ax.grid(alpha=0.3)
    bottom_legend(fig, handles, 3)
    return fig


def fig_montecarlo_damping(studies):
    """A histogram of each constrained root's damping, its bound a line and its infeasible side shaded."""
    study = studies[0]
    panels = [(c, f) for c, f in zip(study["constraints"], study["fractions"]) if c["function"].startswith("alpha_")]
    if not panels:
        return None
    ncols = 1 if len(panels) <= 2 else 2
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, figsize=(8.2 if ncols == 1 else 9.5, 1.2 + 2.6 * nrows))
    for ax, (c, f) in zip(axes.flat, panels):
        values = ok_values(study, c["function"])
        if values.size:
            bad = np.array([violates(c, v) for v in values], bool)
            ax.hist([values[~bad], values[bad]], bins=edges_through(values, c["bound"]), stacked=True,
                    color=["C0", "C3"], alpha=0.75, edgecolor="white")
        ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        lo, hi = ax.get_xlim()
        lo, hi = min(lo, c["bound"]), max(hi, c["bound"])
        pad = 0.05 * (hi - lo) if hi > lo else 1e-3
        lo, hi = lo - pad, hi + pad
        ax.axvspan(*((c["bound"], hi) if c["upper"] else (lo, c["bound"])), color="C3", alpha=0.1)
        ax.axvline(c["bound"], color="C3", ls="--", lw=1.6)
        nominal = study["nominal"].get(c["function"], math.nan)
        if finite(nominal):
            ax.axvline(nominal, color="k", ls=":", lw=1.4)
        ax.set_xlim(lo, hi)
        ax.set_xlabel(TEX.get(c["function"], rf"$\alpha_{{{c['function'][6:]}}}$ (/rev)"))
        ax.set_ylabel("samples")
        ax.set_title(f"{c['name'].replace('$', chr(92) + '$')}: {100 * f['fraction']:.3g} % violate", fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    handles = [Patch(color="C0", alpha=0.75, label="samples meeting the constraint"),
               Patch(color="C3", alpha=0.75, label="samples violating it"),
               Line2D([], [], color="C3", ls="--", lw=1.6, label="constraint bound (infeasible side shaded)"),
               Line2D([], [], color="k", ls=":", lw=1.4, label="nominal blade")]
    fig.suptitle("Floquet damping of the constrained roots over the scattered blades (negative = stable)")
    bottom_legend(fig, handles, 3)
    return fig


MULTISTART_FIGURES = [
    ("multistart_optima", fig_multistart_optima,
     "Each start's optimum J/J<sub>0</sub> (J<sub>0</sub> the case's initial design) against the start "
     "index: feasible optima filled, infeasible ones hollow red, failed starts &times; above the axis, the "
     "best feasible optimum a star; each start's own J/J<sub>0</sub> a grey dot joined to its optimum.",
     "Optimum J/J0 of each start"),
    ("multistart_design", fig_multistart_design,
     "The best start's free design variables by element (1 at the root), one panel per quantity, against "
     "the band from the smallest to the largest value of every feasible optimum; the side constraints "
     "dashed.", "Design variables of the best optimum and the spread of the feasible optima"),
]

MONTECARLO_FIGURES = [
    ("montecarlo_objective", fig_montecarlo_objective,
     "Histogram of the objective J (Eq. 22, the 4/rev hub-load index) of the analysed samples; the "
     "nominal (unscattered) blade's J dashed, the mean solid.", "Histogram of J over the samples"),
    ("montecarlo_damping", fig_montecarlo_damping,
     "Histogram of each constrained root's Floquet damping &alpha; (per rev, negative = stable) over the "
     "analysed samples; the constraint's bound dashed red, its infeasible side shaded, the nominal blade "
     "dotted; each panel's title gives the fraction of samples violating it.",
     "Histograms of the constrained roots' damping over the samples"),
]

# The figures and the page of each kind of report but the optimization runs'.
PAGES = {"sweep": (SWEEP_FIGURES, sweep_index_html), "multistart": (MULTISTART_FIGURES, study_index_html),
         "montecarlo": (MONTECARLO_FIGURES, study_index_html)}
