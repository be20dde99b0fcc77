"""Plain-text tables, shared by the commands and the sweep summary."""

from __future__ import annotations

__all__ = ["format_table"]


def format_table(headers: list[str], rows: list[list], align: str | None = None) -> str:
    """Aligned text table; ``align`` is a string of ``l``/``r`` per column (default: text
    left, numbers right)."""
    cells = [[str(h) for h in headers]] + [["" if v is None else str(v) for v in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    if align is None:
        align = "".join("r" if rows and isinstance(rows[0][i], (int, float)) else "l" for i in range(len(headers)))
    lines = []
    for k, r in enumerate(cells):
        parts = [c.rjust(w) if a == "r" else c.ljust(w) for c, w, a in zip(r, widths, align)]
        lines.append("  ".join(parts).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)
