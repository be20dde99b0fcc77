"""TM-78710's reference mode tables for the 737 and the comparison of jsblin's modes with them.

Two tables ship as package data under ``jsblin.aircraft_data/737/reference/``:

- ``boeing``: Table VII, characteristic modes from Boeing data;
- ``langley``: Table VIII, the modes of the linear models Langley extracted from its
  nonlinear simulation.

Both give conditions I-IX of Table VI at c.g. 0.10 and 0.30 MAC (18 rows). Values are
as printed, print errors included; the transcription's comments say where the source
looks wrong and :attr:`ReferenceRow.notes` carries them to the rows they concern.
"""

from __future__ import annotations

import csv
import io
import math
import re
import statistics
from dataclasses import asdict, dataclass
from importlib import resources
from typing import Any, Callable, Mapping

from jsblin.errors import UnknownNameError, UsageError

__all__ = [
    "REFERENCES",
    "REFERENCE_FIGURES",
    "Reference",
    "ReferenceRow",
    "Comparison",
    "ComparisonRow",
    "ComparisonSummary",
    "load_reference",
    "parse_reference",
    "ConsistencyIssue",
    "check_consistency",
    "compare_modes",
    "REFERENCE_CGS_MAC",
    "reference_mode_tables",
    "format_comparison",
    "comparison_csv",
]

#: Reference name -> (file under 737/reference/, source table).
REFERENCES = {
    "boeing": ("b737_modes_boeing_table_vii.csv", "TM-78710 Table VII (Boeing data)"),
    "langley": ("b737_modes_langley_table_viii.csv", "TM-78710 Table VIII (linear models of the Langley simulation)"),
}

#: CSV column -> (jsblin mode name, figure). The figure is a :class:`jsblin.modes.Mode`
#: attribute, or ``"root_1_s"`` (the real root) or ``"t_half_or_double_s"`` (the source
#: gives one time without saying which: jsblin's t_half if convergent, else t_double).
REFERENCE_FIGURES = {
    "sp_zeta": ("short_period", "damping_ratio"),
    "sp_period_s": ("short_period", "period_s"),
    "sp_t_half_s": ("short_period", "t_half_s"),
    "ph_zeta": ("phugoid", "damping_ratio"),
    "ph_period_s": ("phugoid", "period_s"),
    "ph_t_half_s": ("phugoid", "t_half_s"),
    "ph_t_double_s": ("phugoid", "t_double_s"),
    "dr_zeta": ("dutch_roll", "damping_ratio"),
    "dr_period_s": ("dutch_roll", "period_s"),
    "dr_t_half_s": ("dutch_roll", "t_half_s"),
    "spiral_root": ("spiral", "root_1_s"),
    "spiral_tau_s": ("spiral", "time_constant_s"),
    "spiral_t_s": ("spiral", "t_half_or_double_s"),
    "roll_root": ("roll", "root_1_s"),
    "roll_tau_s": ("roll", "time_constant_s"),
    "roll_t_half_s": ("roll", "t_half_s"),
}

_CG_TOL = 0.005

REFERENCE_CGS_MAC = (0.10, 0.30)
"""The c.g. positions, fractions of MAC, at which Tables VII and VIII give every condition."""


@dataclass(frozen=True)
class ReferenceRow:
    """One condition and c.g. of a reference table.

    Attributes
    ----------
    condition : str
        Roman numeral of TM-78710 Table VI (``"I"`` ... ``"IX"``).
    cg_mac : float
        Centre of gravity, fraction of the MAC (0.1 or 0.3).
    values : dict of str to float or None
        Printed value per CSV column of :data:`REFERENCE_FIGURES` in this table; None
        where the source prints nothing.
    phugoid_split : bool
        The source gives the phugoid as two real roots (Table VII/VIII note a).
    notes : tuple of str
        The transcription's comments about this row (print errors, odd entries).
    """

    condition: str
    cg_mac: float
    values: dict[str, float | None]
    phugoid_split: bool
    notes: tuple[str, ...]


@dataclass(frozen=True)
class Reference:
    """A reference table: its name, source, comment lines and rows."""

    name: str
    source: str
    comments: tuple[str, ...]
    columns: tuple[str, ...]
    rows: tuple[ReferenceRow, ...]

    def row(self, condition: str, cg_mac: float) -> ReferenceRow | None:
        """The row of a condition and c.g., or None."""
        for r in self.rows:
            if r.condition == condition and abs(r.cg_mac - cg_mac) <= _CG_TOL:
                return r
        return None


def load_reference(name: str) -> Reference:
    """Read a shipped reference table (``"boeing"`` or ``"langley"``).

    Raises
    ------
    UnknownNameError
        For another name.
    """
    key = str(name).strip().lower()
    if key not in REFERENCES:
        raise UnknownNameError(f"reference {name!r} is unknown; allowed: {', '.join(REFERENCES)}")
    filename, source = REFERENCES[key]
    text = (resources.files("jsblin.aircraft_data") / "737" / "reference" / filename).read_text(encoding="utf-8")
    return parse_reference(text, name=key, source=source)


def parse_reference(text: str, *, name: str, source: str) -> Reference:
    """Parse a reference CSV: ``#`` comment lines, a header, one row per condition and c.g."""
    comments = tuple(line[1:].strip() for line in text.splitlines() if line.startswith("#"))
    body = "\n".join(line for line in text.splitlines() if line.strip() and not line.startswith("#"))
    reader = csv.DictReader(io.StringIO(body))
    columns = tuple(c for c in (reader.fieldnames or ()) if c in REFERENCE_FIGURES)
    rows = []
    for raw in reader:
        condition = raw["condition"].strip()
        cg = float(raw["cg_mac"])
        values = {c: _number(raw.get(c, ""), c, condition) for c in columns}
        notes = tuple(c for c in comments if _comment_is_about(c, condition, cg))
        rows.append(ReferenceRow(condition, cg, values, raw.get("ph_split", "").strip().lower() == "yes", notes))
    return Reference(name, source, comments, columns, tuple(rows))


def _number(text: str, column: str, condition: str) -> float | None:
    text = (text or "").strip()
    if not text:
        return None
    try:
        return float(text)
    except ValueError:
        raise UsageError(f"reference column {column} of condition {condition} is not a number: {text!r}") from None


def _comment_is_about(comment: str, condition: str, cg: float) -> bool:
    m = re.search(r"condition\s+([IVX]+)\s+cg\s+([0-9.]+)", comment)
    return bool(m) and m.group(1) == condition and abs(float(m.group(2)) - cg) <= _CG_TOL


@dataclass(frozen=True)
class ConsistencyIssue:
    """A reference row whose time to half amplitude disagrees with its own zeta and period.

    For a damped pair ``t_half = ln 2 / (zeta omega_n)`` with ``omega_n = 2 pi /
    (period sqrt(1 - zeta^2))``: a printed t_half far from this implied value is a print
    error in one of the three (Table VII condition II c.g. 0.3 is the noted one).
    """

    condition: str
    cg_mac: float
    mode: str
    printed_t_half_s: float
    implied_t_half_s: float
    relative_difference: float
    noted: bool


def check_consistency(reference: Reference, tolerance: float = 0.10) -> tuple[ConsistencyIssue, ...]:
    """Rows whose printed t_half differs from the one implied by zeta and period by > tolerance.

    ``noted`` tells whether the transcription's comments already remark on that row and mode.
    """
    issues = []
    for row in reference.rows:
        for prefix, mode_name in (("sp", "short_period"), ("ph", "phugoid"), ("dr", "dutch_roll")):
            zeta, period, t_half = (row.values.get(f"{prefix}_{k}") for k in ("zeta", "period_s", "t_half_s"))
            if zeta is None or period is None or t_half is None or not 0 < zeta < 1:
                continue
            wn = 2.0 * math.pi / (period * math.sqrt(1.0 - zeta * zeta))
            implied = math.log(2.0) / (zeta * wn)
            rel = (t_half - implied) / implied
            if abs(rel) > tolerance:
                noted = any(_note_concerns(n.lower(), f"{prefix}_t_half_s", mode_name) for n in row.notes)
                issues.append(ConsistencyIssue(row.condition, row.cg_mac, mode_name, t_half, implied, rel, noted))
    return tuple(issues)


# --------------------------------------------------------------------------- comparison


@dataclass(frozen=True)
class ComparisonRow:
    """One figure of one mode at one condition: jsblin beside the reference.

    Attributes
    ----------
    condition, cg_mac : str, float
        The condition and c.g. (fraction of MAC).
    mode, figure : str
        jsblin's mode name and figure (see :data:`REFERENCE_FIGURES`).
    column : str
        The reference table's column.
    jsblin, reference : float or None
        The two values (figure units: s, rad/s, 1/s, or none for a damping ratio).
    difference : float or None
        ``jsblin - reference``.
    relative_difference : float or None
        ``difference / |reference|`` (None when the reference is 0).
    note : str
        Why a value is missing, or the source's remark about this entry.
    """

    condition: str
    cg_mac: float
    mode: str
    figure: str
    column: str
    jsblin: float | None
    reference: float | None
    difference: float | None
    relative_difference: float | None
    note: str


@dataclass(frozen=True)
class ComparisonSummary:
    """Agreement of one mode (``figure == "*"``: all its figures pooled) or one figure.

    Attributes
    ----------
    mode, figure : str
    count : int
        Rows with both values.
    median_abs_relative_difference : float or None
    worst_abs_relative_difference : float or None
    worst_condition : str
        ``"V cg 0.3"`` of the worst row, ``""`` when count is 0.
    """

    mode: str
    figure: str
    count: int
    median_abs_relative_difference: float | None
    worst_abs_relative_difference: float | None
    worst_condition: str


@dataclass(frozen=True)
class Comparison:
    """jsblin's modes against a reference table, row per condition, c.g., mode and figure."""

    reference: str
    source: str
    rows: tuple[ComparisonRow, ...]
    by_figure: tuple[ComparisonSummary, ...]
    by_mode: tuple[ComparisonSummary, ...]
    comments: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """The comparison as JSON-ready data: ``reference``, ``source``, ``rows`` (the columns of
        :func:`comparison_csv`), ``by_figure``, ``by_mode`` and ``comments``."""
        return {"reference": self.reference, "source": self.source, "rows": [asdict(r) for r in self.rows],
                "by_figure": [asdict(s) for s in self.by_figure], "by_mode": [asdict(s) for s in self.by_mode],
                "comments": list(self.comments)}


def _figure_value(mode: Any, figure: str) -> float | None:
    if mode is None:
        return None
    if figure == "root_1_s":
        return float(mode.eigenvalues[0].real) if len(mode.eigenvalues) == 1 else None
    if figure == "t_half_or_double_s":
        return mode.t_half_s if mode.t_half_s is not None else mode.t_double_s
    value = getattr(mode, figure)
    return None if value is None else float(value)


def compare_modes(tables_by_condition: Mapping[tuple[str, float], Any], reference: Reference) -> Comparison:
    """Set jsblin's mode figures beside a reference table's.

    Parameters
    ----------
    tables_by_condition : mapping of (condition, cg_mac) to ModeTable or None
        jsblin's mode table per condition (``"I"`` ... ``"IX"``) and c.g. fraction;
        None (or a missing key) for a condition that could not be trimmed.
    reference : Reference
        From :func:`load_reference`.

    Returns
    -------
    Comparison
        A row for every reference row and column where either side has a value (all
        of them for a condition without a table), in the reference's order.
    """
    tables = {}
    for key, table in tables_by_condition.items():
        try:
            condition, cg = key
            tables[(str(condition), round(float(cg), 2))] = table
        except (TypeError, ValueError):
            raise UsageError(f"tables_by_condition keys must be (condition, cg_mac), got {key!r}") from None
    rows = []
    for ref_row in reference.rows:
        table = _lookup(tables, ref_row.condition, ref_row.cg_mac)
        for column in reference.columns:
            mode_name, figure = REFERENCE_FIGURES[column]
            mode = None if table is None else table.get(mode_name)
            ours = _figure_value(mode, figure)
            theirs = ref_row.values[column]
            if ours is None and theirs is None and table is not None:
                continue  # a figure neither side has (t_double of a convergent phugoid)
            note = _note(table, mode, mode_name, column, ref_row)
            diff = rel = None
            if ours is not None and theirs is not None:
                diff = ours - theirs
                rel = diff / abs(theirs) if theirs != 0 else None
            rows.append(ComparisonRow(ref_row.condition, ref_row.cg_mac, mode_name, figure, column,
                                      ours, theirs, diff, rel, note))
    by_figure = []
    for column in reference.columns:
        mode_name, figure = REFERENCE_FIGURES[column]
        by_figure.append(_summary(mode_name, figure, [r for r in rows if r.column == column]))
    by_mode = []
    for mode_name in dict.fromkeys(REFERENCE_FIGURES[c][0] for c in reference.columns):
        by_mode.append(_summary(mode_name, "*", [r for r in rows if r.mode == mode_name]))
    return Comparison(reference.name, reference.source, tuple(rows), tuple(by_figure), tuple(by_mode),
                      reference.comments)


def reference_mode_tables(aircraft: str, *, points: int = 5, fcs: str | None = None,
                          progress: Callable[[int, int, str, float], None] | None = None,
                          steps: str = "adaptive",
                          ) -> tuple[dict[tuple[str, float], Any], tuple[str, ...]]:
    """Trim, linearize and name the modes of every named condition at :data:`REFERENCE_CGS_MAC`.

    Parameters
    ----------
    aircraft : str
        An aircraft with a jsblin folder (the 737 for Tables VII and VIII).
    points : {3, 5, 7}
        Lagrange formula.
    fcs : {"on", "off"}, optional
        Default: the aircraft's own (off for the 737: the tables are bare-airframe data).
    progress : callable, optional
        Called as ``progress(done_before, total, condition, cg_mac)`` before each point.
    steps : {"adaptive", "appendix-b"}
        Steps of the linearizations (:func:`jsblin.linearize.linearize`).

    Returns
    -------
    tables : dict of (condition, cg_mac) to ModeTable or None
        For :func:`compare_modes`; None where the point could not be trimmed.
    failures : tuple of str
        ``"V c.g. 0.30: <why>"`` per point that failed.
    """
    from jsblin.aircraft import load_config, named_condition, resolve_config
    from jsblin.errors import JsblinError
    from jsblin.linearize import linearize
    from jsblin.modes import modes
    from jsblin.session import Session
    from jsblin.trim import trim

    config = load_config(aircraft)
    config, root = resolve_config(config.name)
    fcs = fcs or config.default_fcs
    tables: dict[tuple[str, float], Any] = {}
    failures = []
    ids = config.condition_ids()
    for n, cid in enumerate(ids):
        for k, cg in enumerate(REFERENCE_CGS_MAC):
            if progress is not None:
                progress(n * len(REFERENCE_CGS_MAC) + k, len(ids) * len(REFERENCE_CGS_MAC), cid, cg)
            condition = named_condition(config, cid, cg=f"{cg}")
            try:
                session = Session(config, root, condition, fcs)
                model = linearize(session, trim(session), points=points, steps=steps)
            except JsblinError as exc:
                failures.append(f"{cid} c.g. {cg:.2f}: {exc}")
                tables[(cid, cg)] = None
                continue
            tables[(cid, cg)] = modes(model)
    return tables, tuple(failures)


def _lookup(tables, condition, cg):
    for (c, g), table in tables.items():
        if c == condition and abs(g - cg) <= _CG_TOL:
            return table
    return None


def _note(table, mode, mode_name, column, ref_row):
    parts = []
    if table is None:
        parts.append("no jsblin model for this condition")
    elif mode is None:
        parts.append(f"jsblin found no {mode_name} mode")
    elif mode_name == "phugoid" and mode.split != ref_row.phugoid_split:
        parts.append("reference phugoid is split into two real roots, jsblin's is oscillatory"
                     if ref_row.phugoid_split else "jsblin's phugoid is split into two real roots, the reference's is not")
    for n in ref_row.notes:
        if _note_concerns(n.lower(), column, mode_name):
            parts.append(n)
    return "; ".join(parts)


_MODE_WORDS = {
    "short_period": ("short period", "short_period"),
    "phugoid": ("phugoid",),
    "dutch_roll": ("dutch roll", "dutch_roll"),
    "spiral": ("spiral",),
    "roll": ("roll subsidence", "roll root", "roll mode"),
}


def _stem(column):
    return column[:-2] if column.endswith("_s") else column


def _note_concerns(note, column, mode_name):
    # A remark naming columns concerns those columns; one naming only a mode, all of
    # that mode's columns.
    named = [c for c in REFERENCE_FIGURES if _stem(c) in note]
    if named:
        return column in named
    return any(word in note for word in _MODE_WORDS.get(mode_name, ()))


def _summary(mode_name, figure, rows):
    both = [r for r in rows if r.relative_difference is not None]
    if not both:
        return ComparisonSummary(mode_name, figure, 0, None, None, "")
    worst = max(both, key=lambda r: abs(r.relative_difference))
    return ComparisonSummary(
        mode_name, figure, len(both),
        statistics.median(abs(r.relative_difference) for r in both),
        abs(worst.relative_difference),
        f"{worst.condition} cg {worst.cg_mac:g}",
    )


# --------------------------------------------------------------------------- formatting


def _fmt(x: float | None, pct: bool = False) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{100 * x:+.1f}%" if pct else f"{x:.4g}"


def format_comparison(comparison: Comparison) -> str:
    """Aligned text: one line per condition, c.g., mode and figure, then the summaries."""
    header = ["cond", "cg", "mode", "figure", "jsblin", "reference", "diff", "rel", "note"]
    body = [[r.condition, f"{r.cg_mac:g}", r.mode, r.figure, _fmt(r.jsblin), _fmt(r.reference),
             _fmt(r.difference), _fmt(r.relative_difference, pct=True), r.note] for r in comparison.rows]
    lines = [f"jsblin against {comparison.source}", ""] + _align(header, body, right=(4, 5, 6, 7))
    lines += ["", "agreement per figure (|relative difference|)"]
    lines += _align(["mode", "figure", "n", "median", "worst", "worst at"], _summary_rows(comparison.by_figure),
                    right=(2, 3, 4))
    lines += ["", "agreement per mode (all figures pooled)"]
    lines += _align(["mode", "n", "median", "worst", "worst at"],
                    [[r[0]] + r[2:] for r in _summary_rows(comparison.by_mode)], right=(1, 2, 3))
    return "\n".join(lines) + "\n"


def _summary_rows(summaries):
    return [[s.mode, s.figure, str(s.count),
             "-" if s.median_abs_relative_difference is None else f"{100 * s.median_abs_relative_difference:.1f}%",
             "-" if s.worst_abs_relative_difference is None else f"{100 * s.worst_abs_relative_difference:.1f}%",
             s.worst_condition] for s in summaries]


def _align(header, rows, right=()):
    widths = [max([len(header[k])] + [len(r[k]) for r in rows]) for k in range(len(header))]

    def line(cells):
        return "  ".join(c.rjust(w) if k in right else c.ljust(w) for k, (c, w) in enumerate(zip(cells, widths))).rstrip()

    return [line(header)] + [line(r) for r in rows]


def comparison_csv(comparison: Comparison) -> str:
    """The comparison rows as CSV (empty cells for missing values)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["condition", "cg_mac", "mode", "figure", "reference_column", "jsblin", "reference",
                     "difference", "relative_difference", "note"])
    for r in comparison.rows:
        writer.writerow([r.condition, f"{r.cg_mac:g}", r.mode, r.figure, r.column,
                         *("" if v is None else repr(float(v))
                           for v in (r.jsblin, r.reference, r.difference, r.relative_difference)),
                         r.note])
    return buf.getvalue()
