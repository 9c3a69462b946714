"""optimum.toml of box-beam case 3 as an edit of the user's case file (docs/optimization.md): `diff`
against cases/boxbeam-case3.toml shows only design lines and keeps every comment. That it loads to the
analysis of the optimizer's design is test_module.py's test_a_given_design_is_the_design_of_the_optimum_file."""
import difflib
import re

from conftest import ROOT

# The keys that carry the design of a box-beam case: [design] and the spar's dimensions, plus the
# baseline_ keys that keep m0 (the baseline spar's mass) when the spar changes (docs/input.md).
DESIGN_KEYS = {"m_ns", "y_ns", "b_s", "h_s", "t_b", "t_h",
               "baseline_b_s", "baseline_h_s", "baseline_t_b", "baseline_t_h"}


def changed_lines(a, b):
    """The lines removed from `a` and added in `b` (a line-by-line diff, as `diff` prints it)."""
    out = []
    for line in difflib.unified_diff(a.splitlines(), b.splitlines(), lineterm="", n=0):
        if line.startswith(("---", "+++", "@@")):
            continue
        out.append(line)
    return out


def test_case3_optimum_differs_from_the_input_only_in_design_lines(paper_runs):
    source = (ROOT / "cases/boxbeam-case3.toml").read_text()
    written = (paper_runs["boxbeam-case3"] / "optimum.toml").read_text()
    lines = changed_lines(source, written)
    assert lines, "the optimum is the initial design: nothing to compare"
    # The file opens with its provenance in comment lines (the optimum, the kept iteration); after them,
    # every difference is a design line.
    header = written.splitlines()[:2]
    assert all(h.startswith("# ") for h in header) and "kept" in header[0], header
    for line in lines:
        if line[1:] in header:
            continue
        m = re.match(r"[-+]([A-Za-z_]+)\s*=", line)
        assert m and m.group(1) in DESIGN_KEYS, f"a non-design line changed: {line!r}"
    # Every comment of the input is still there, in order, after the header.
    comments = [l for l in source.splitlines() if l.lstrip().startswith("#")]
    kept = [l for l in written.splitlines()[2:] if l.lstrip().startswith("#")]
    assert kept == comments

