"""How linear is the simulation about a trim point: the modes of the 3-, 5- and 7-point models.

TM-78710 p. 9: comparing the linear models obtained with each Lagrange formula "gives a
general indication of the linearity of the simulation about the nominal trajectory";
for condition V the phugoid damping ratio varied by 36 percent and its frequency by 3
percent, so those models "would not be suitable for studies requiring precise
knowledge of the phugoid mode". :func:`linearity_report` takes the mode tables of the
same condition linearized with each formula and flags every mode whose damping ratio
or frequency (or real root) spreads by more than 5 %.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping

from jsblin.errors import UsageError

__all__ = ["LinearityRow", "LinearityReport", "linearity_report", "linearity_at", "linearity_of_model",
           "format_linearity"]

_POINTS = (3, 5, 7)

_SKIP = ("heading", "other")  # heading is the zero root of psi; "other" has no identity


@dataclass(frozen=True)
class LinearityRow:
    """One figure of one mode across the Lagrange formulas.

    Attributes
    ----------
    mode : str
        Mode name.
    figure : str
        ``"damping_ratio"``, ``"natural_frequency_rad_s"``, ``"root_1_s"`` (a real root,
        1/s) or, for a split mode without a damping ratio, ``"root_1_s"`` and
        ``"root_2_s"`` (its roots in increasing order); ``"character"`` when the mode is
        not the same kind of root in every model.
    values : dict of int to float or None
        Value per number of points.
    spread : float or None
        ``(max - min) / |value of the model with the most points|`` (TM-78710 quotes
        its 36 % this way); with a zero reference, relative to the largest |value|.
    flagged : bool
        ``spread > threshold``, or the mode changes character between the models.
    note : str
        Why a row is flagged without a spread.
    """

    mode: str
    figure: str
    values: dict[int, float | None]
    spread: float | None
    flagged: bool
    note: str


@dataclass(frozen=True)
class LinearityReport:
    """Spread of each mode across the 3-, 5- and 7-point linear models.

    Attributes
    ----------
    points : tuple of int
        The formulas compared, ascending.
    threshold : float
        Relative spread above which a mode is flagged (0.05).
    rows : tuple of LinearityRow
    flagged_modes : tuple of str
        Modes not well represented by a linear model, in table order.
    """

    points: tuple[int, ...]
    threshold: float
    rows: tuple[LinearityRow, ...]
    flagged_modes: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """The ``linearity`` part of ``linear_model.json`` and of ``jsblin modes --json``."""
        return {"points": list(self.points), "threshold": self.threshold, "flagged_modes": list(self.flagged_modes),
                "rows": [asdict(r) for r in self.rows]}


def _kind(mode: Any) -> str:
    if mode.split:
        return "split"
    return "pair" if mode.oscillatory else "real"


def linearity_report(tables_by_points: Mapping[int, Any], *, threshold: float = 0.05) -> LinearityReport:
    """Compare the modes of one condition linearized with different Lagrange formulas.

    Parameters
    ----------
    tables_by_points : mapping of int to ModeTable
        Mode table per formula (3, 5, 7 points); at least two.
    threshold : float
        Relative spread that flags a mode (default 5 %).

    Returns
    -------
    LinearityReport
    """
    if len(tables_by_points) < 2:
        raise UsageError(f"a linearity report compares at least two models, got {len(tables_by_points)}")
    if not threshold > 0:
        raise UsageError(f"threshold must be positive, got {threshold}")
    points = tuple(sorted(int(p) for p in tables_by_points))
    tables = {int(p): t for p, t in tables_by_points.items()}
    names: list[str] = []
    for p in points:
        for m in tables[p].modes:
            if m.name not in names and m.name not in _SKIP:
                names.append(m.name)
    rows: list[LinearityRow] = []
    for name in names:
        found = {p: tables[p].get(name) for p in points}
        missing = [p for p, m in found.items() if m is None]
        kinds = {p: _kind(m) for p, m in found.items() if m is not None}
        if missing or len(set(kinds.values())) > 1:
            parts = [f"missing in the {p}-point model" for p in missing]
            if len(set(kinds.values())) > 1:
                for k in dict.fromkeys(kinds.values()):
                    pts = ", ".join(str(p) for p in points if kinds.get(p) == k)
                    parts.append(f"{k} in the {pts}-point model")
            rows.append(LinearityRow(name, "character", {p: None for p in points}, None, True, "; ".join(parts)))
            continue
        kind = next(iter(kinds.values()))
        if kind == "real":
            figures = {"root_1_s": {p: m.eigenvalues[0].real for p, m in found.items()}}
        elif kind == "split" and any(m.damping_ratio is None for m in found.values()):
            figures = {
                "root_1_s": {p: min(x.real for x in m.eigenvalues) for p, m in found.items()},
                "root_2_s": {p: max(x.real for x in m.eigenvalues) for p, m in found.items()},
            }
        else:
            figures = {
                "damping_ratio": {p: m.damping_ratio for p, m in found.items()},
                "natural_frequency_rad_s": {p: m.natural_frequency_rad_s for p, m in found.items()},
            }
        for figure, values in figures.items():
            spread = _spread(values, points[-1])
            rows.append(LinearityRow(name, figure, {p: float(v) for p, v in values.items()}, spread,
                                     spread > threshold, ""))
    flagged = tuple(dict.fromkeys(r.mode for r in rows if r.flagged))
    return LinearityReport(points, float(threshold), tuple(rows), flagged)


def linearity_at(session: Any, trim_point: Any, *, step_scale: float = 1.0, axes: str = "body",
                 known: Mapping[int, Any] | None = None, steps: str = "adaptive") -> LinearityReport:
    """Linearize one trim point with the 3-, 5- and 7-point formulas and compare their modes.

    Parameters
    ----------
    session : jsblin.session.Session
    trim_point : jsblin.trim.TrimPoint
    step_scale : float
        Factor on the Appendix B steps, as :func:`jsblin.linearize.linearize` takes it.
    axes : {"body", "stability", "wind"}
        Axes of the models whose modes are named.
    known : mapping of int to ModeTable, optional
        Mode tables already computed at this point, by formula; those are not linearized again.
    steps : {"adaptive", "appendix-b"}
        Steps of the linearizations (:func:`jsblin.linearize.linearize`).

    Returns
    -------
    LinearityReport
    """
    from jsblin.linearize import linearize
    from jsblin.modes import modes

    known = known or {}
    return linearity_report({p: known[p] if p in known else
                             modes(linearize(session, trim_point, points=p, step_scale=step_scale, axes=axes,
                                                   steps=steps))
                             for p in _POINTS})


def linearity_of_model(doc: Mapping[str, Any], root: str | None = None) -> LinearityReport:
    """Trim again at a ``linear_model.json``'s condition and compare its 3-, 5- and 7-point modes.

    Parameters
    ----------
    doc : mapping
        A ``linear_model.json`` document (it needs ``aircraft``, ``condition`` and
        ``provenance``; ``provenance.fcs``, ``provenance.step_scale`` and
        ``provenance.step_mode`` are used: a document without ``step_mode``, from before
        ``--steps`` existed, was made with Appendix B's steps).
    root : str, optional
        The JSBSim root the model came from (default: the wheel's).

    Returns
    -------
    LinearityReport
        Of the body-axis models.
    """
    from jsblin.aircraft import condition_from_dict, resolve_config
    from jsblin.session import Session
    from jsblin.trim import trim

    for key in ("aircraft", "condition", "provenance"):
        if key not in doc:
            raise UsageError(f"the model document has no '{key}' (a linear_model.json from trim-and-linearize has)")
    config, jroot = resolve_config(doc["aircraft"], root)
    session = Session(config, jroot, condition_from_dict(config, doc["condition"]), doc["provenance"].get("fcs", "on"),
                      with_states=tuple(doc["provenance"].get("with_states") or ()))
    return linearity_at(session, trim(session), step_scale=float(doc["provenance"].get("step_scale", 1.0)),
                        steps=doc["provenance"].get("step_mode", "appendix-b"))


def _spread(values: dict[int, float], ref_points: int) -> float:
    vals = [float(v) for v in values.values()]
    ref = abs(float(values[ref_points]))
    if ref == 0:
        ref = max(abs(v) for v in vals)
    return 0.0 if ref == 0 else (max(vals) - min(vals)) / ref


def format_linearity(report: LinearityReport) -> str:
    """Aligned text: one line per mode and figure, values per formula, spread, flag."""
    header = ["mode", "figure", *(f"{p}-point" for p in report.points), "spread", "flag"]
    body = []
    for r in report.rows:
        cells = [r.mode, r.figure, *("-" if r.values[p] is None else f"{r.values[p]:.4g}" for p in report.points),
                 "-" if r.spread is None else f"{100 * r.spread:.1f}%",
                 ("NOT LINEAR" if r.flagged else "") + (f" ({r.note})" if r.note else "")]
        body.append(cells)
    widths = [max([len(header[k])] + [len(b[k]) for b in body]) for k in range(len(header))]
    right = set(range(2, 3 + len(report.points)))
    lines = ["  ".join(c.rjust(w) if k in right else c.ljust(w) for k, (c, w) in enumerate(zip(row, widths))).rstrip()
             for row in [header] + body]
    verdict = (f"not well represented by a linear model (spread > {100 * report.threshold:g} %): "
               + ", ".join(report.flagged_modes)) if report.flagged_modes else \
        f"every mode within {100 * report.threshold:g} % across the formulas"
    return "\n".join(lines + ["", verdict]) + "\n"
