#!/usr/bin/python3
"""Step-size study of whole-analysis finite differences against the direct analytical derivatives
(docs/sensitivity.md): |g_fd(h) - g_direct| / |g_direct| for J, alpha_1L and omega_1F against the
relative step h, forward and central, log-log. Usage:
    /usr/bin/python3 scripts/step_size_study.py [--cli build/rotoropt] [--case cases/boxbeam.toml]
        [--variable t_b[3]] [--out docs/figures/step_size_study.png]
"""
import argparse
import json
import os
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FUNCTIONS = ["objective", "alpha_1L", "omega_1F"]
LABELS = {"objective": "objective J (Eq. 22)", "alpha_1L": r"$\alpha_{1L}$", "omega_1F": r"$\omega_{1F}$"}


def run(cli, case, method, step=None):
    cmd = [cli, "sensitivity", case, "--method", method, "--functions", ",".join(FUNCTIONS), "--json", "-"]
    if step is not None:
        cmd += ["--step", repr(step)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.path.join(root, "build", "rotoropt"))
    ap.add_argument("--case", default=os.path.join(root, "cases", "boxbeam.toml"))
    ap.add_argument("--out", default=os.path.join(root, "docs", "figures", "step_size_study.png"))
    args = ap.parse_args()

    ref = run(args.cli, args.case, "direct")
    names = ref["design_variables"]
    steps = np.logspace(-9, -1, 17)
    err = {m: {f: [] for f in FUNCTIONS} for m in ("fd", "fd-central")}
    # Each function's error, relative to its largest gradient entry, worst over the variables.
    for h in steps:
        for m in err:
            res = run(args.cli, args.case, m, h)
            for f in FUNCTIONS:
                g = np.array(ref["functions"][f]["gradient"])
                d = np.array(res["functions"][f]["gradient"])
                err[m][f].append(np.max(np.abs(d - g)) / np.max(np.abs(g)))
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    colors = {"objective": "C0", "alpha_1L": "C1", "omega_1F": "C2"}
    for m, style in (("fd", "--"), ("fd-central", "-")):
        for f in FUNCTIONS:
            ax.loglog(steps, np.maximum(err[m][f], 1e-16), style, marker="o", ms=3, color=colors[f],
                      label=f"{LABELS[f]}, {'forward' if m == 'fd' else 'central'}")
    ax.set_xlabel("step h (times each variable's scale factor)")
    ax.set_ylabel("max |g_fd - g_direct| / max |g_direct|")
    ax.set_title(f"{os.path.basename(args.case)}: {len(names)} design variables")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(args.out))
    os.close(fd)
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, args.out)
    table = os.path.splitext(args.out)[0] + ".json"
    with open(table + ".tmp", "w") as fh:
        json.dump({"steps": steps.tolist(), "error": err}, fh, indent=1)
    os.replace(table + ".tmp", table)
    for m in err:
        for f in FUNCTIONS:
            i = int(np.argmin(err[m][f]))
            print(f"{m:10s} {f:10s} best step {steps[i]:.1e}: error {err[m][f][i]:.2e}")


if __name__ == "__main__":
    main()
