"""results.csv's cells and text for the kinds that build their own table (docs/studies.md): a number
is its shortest round-trip repr, a missing one an empty cell, a flag true/false; a non-finite number
is a bug (ValueError), never a cell."""
from __future__ import annotations

import csv
import io
import math


def csv_cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"results.csv: a non-finite number {value!r}")
        return repr(value)
    return str(value)


def csv_text(header: list, rows) -> str:
    """The CSV text (RFC 4180 quoting, "\\n" line ends) of `header` and `rows` (lists of cells)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow(row)
    return out.getvalue()
