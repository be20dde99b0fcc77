"""Plain-text and HTML tables, shared by the commands, the sweep summary and the results'
``__str__`` / ``_repr_html_`` (a notebook shows the same tables the command line prints)."""

from __future__ import annotations

import html

__all__ = ["format_table", "format_matrix", "matrix_block", "html_table", "render_blocks"]


def format_table(headers: list[str], rows: list[list], align: str | None = None) -> str:
    """Aligned text table; ``align`` is a string of ``l``/``r`` per column (default: text
    left, numbers right)."""
    cells = [[str(h) for h in headers]] + [["" if v is None else str(v) for v in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    if align is None:
        align = _default_align(headers, rows)
    lines = []
    for k, r in enumerate(cells):
        parts = [c.rjust(w) if a == "r" else c.ljust(w) for c, w, a in zip(r, widths, align)]
        lines.append("  ".join(parts).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _default_align(headers: list[str], rows: list[list]) -> str:
    return "".join("r" if rows and isinstance(rows[0][i], (int, float)) else "l" for i in range(len(headers)))


def _matrix_rows(matrix, rows) -> list[list[str]]:
    return [[r] + [f"{v:.6g}" for v in line] for r, line in zip(rows, matrix)]


def format_matrix(name: str, matrix, rows, cols) -> str:
    """A matrix with row and column labels, as aligned text (``name:`` on the first line)."""
    return f"{name}:\n" + format_table([""] + list(cols), _matrix_rows(matrix, rows), "l" + "r" * len(cols))


def html_table(headers: list[str], rows: list[list], align: str | None = None, caption: str = "") -> str:
    """The table of :func:`format_table` as an HTML ``<table>`` (cells escaped)."""
    if align is None:
        align = _default_align(headers, rows)
    side = {"l": "left", "r": "right"}

    def cells(tag: str, values) -> str:
        return "".join(f'<{tag} style="text-align:{side[a]}">{html.escape("" if v is None else str(v))}</{tag}>'
                       for v, a in zip(values, align))

    head = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    body = "".join(f"<tr>{cells('td', r)}</tr>" for r in rows)
    return f"<table>{head}<thead><tr>{cells('th', headers)}</tr></thead><tbody>{body}</tbody></table>"


def matrix_block(name: str, matrix, rows, cols) -> tuple:
    """A labelled matrix as a table block for :func:`render_blocks`."""
    return (name, [""] + list(cols), _matrix_rows(matrix, rows), "l" + "r" * len(cols))


def render_blocks(blocks, html_output: bool = False, separator: str = "\n\n") -> str:
    """Text or HTML of a result made of blocks: strings (lines of prose) and tables
    ``(caption, headers, rows, align)``; the text form is what the command line prints."""
    if not html_output:
        out = []
        for b in blocks:
            if isinstance(b, str):
                out.append(b)
            else:
                caption, headers, rows, align = b
                out.append((f"{caption}:\n" if caption else "") + format_table(headers, rows, align))
        return separator.join(out)
    parts = []
    for b in blocks:
        if isinstance(b, str):
            parts.append(f"<p>{html.escape(b).replace(chr(10), '<br>')}</p>")
        else:
            caption, headers, rows, align = b
            parts.append(html_table(headers, rows, align, caption))
    return "<div>" + "".join(parts) + "</div>"
