"""Plain-text and CSV tables (the command line and reports use these)."""

from __future__ import annotations

import csv
import io
import math
from typing import Iterable, Sequence

__all__ = ["format_table", "csv_text", "fmt"]


def fmt(value, digits: int = 6) -> str:
    """A cell: floats with ``digits`` significant digits, NaN as '-'."""
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        return f"{value:.{digits}g}"
    return str(value)


def format_table(headers: Sequence[str], rows: Iterable[Sequence], digits: int = 6) -> str:
    """A column-aligned text table a person can scan."""
    body = [[fmt(v, digits) for v in row] for row in rows]
    widths = [max(len(h), *(len(r[i]) for r in body)) if body else len(h) for i, h in enumerate(headers)]
    line = "  ".join(h.rjust(w) for h, w in zip(headers, widths))
    rule = "  ".join("-" * w for w in widths)
    out = [line, rule] + ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in body]
    return "\n".join(out)


def csv_text(headers: Sequence[str], rows: Iterable[Sequence]) -> str:
    """CSV with full float precision."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(headers)
    for row in rows:
        w.writerow([repr(v) if isinstance(v, float) else v for v in row])
    return buf.getvalue()
