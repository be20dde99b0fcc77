"""One flight condition's results as one self-contained HTML page (issue 17's report).

:func:`build_report` trims nothing itself: given a session and its trim it linearizes
(body axes), names the modes, rates them by MIL-F-8785C, and flies :mod:`jsblin.validate`'s
inputs in JSBSim and in the model. :func:`render_html` turns that into one HTML document
with every figure embedded as a base64 PNG (no network, no script, no external file), laid
out for a screen and for print:

1. the condition asked (or the table's) and achieved, and where they depart, with why;
2. the trim: kind, states, alpha, beta, qbar, controls, thrust, residuals;
3. A and B with every entry's error estimate (in its tooltip) and the entries whose
   estimate passes 1 % of their size (the same rule and text as ``trim-and-linearize``'s
   warnings) marked;
4. the mode table and the MIL-F-8785C levels;
5. the s-plane map of the modes with lines of constant damping ratio;
6. linear against nonlinear on each control axis, with the mismatch table and verdict;
7. the provenance: versions, the runtime copy's patch, each column's perturbation step,
   and the steps jsblin took.

The module draws into memory and returns text; the command line writes it (atomically).
"""

from __future__ import annotations

import base64
import html
import io
import platform
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Report", "build_report", "render_html", "departures", "DEPARTURE_TOLERANCES"]

#: How far an achieved figure may be from the one asked (or tabulated) before the report marks
#: it as a departure, in the figure's own unit: a trim holds what it was asked to within its
#: Newton tolerance, far inside these.
DEPARTURE_TOLERANCES = {"altitude_m": 0.5, "mach": 5e-4, "vc_kt": 0.5, "gamma_deg": 0.01, "weight_kg": 0.5,
                        "cg_mac": 1e-3}
_CONDITION_ROWS = (("altitude_m", "altitude", "m", ".1f"), ("mach", "Mach", "", ".4f"),
                   ("vc_kt", "calibrated airspeed", "kt", ".1f"), ("gamma_deg", "flight-path angle", "deg", ".3f"),
                   ("weight_kg", "weight", "kg", ".1f"), ("cg_mac", "c.g.", "MAC", ".4f"))


@dataclass(frozen=True, eq=False)
class Report:
    """Everything the report shows, computed.

    Attributes
    ----------
    document : dict
        The ``linear_model.json`` document of the model (condition, trim, A, B, their
        error estimates, provenance, modes, flying qualities, error warnings).
    model : jsblin.linear.LinearModel
        The body-axis model.
    modes : jsblin.modes.ModeTable
        Its named modes.
    validation : jsblin.validate.Validation or None
        Linear against nonlinear on every control axis, with the time histories.
    steps : tuple of str
        What jsblin did, in order, one sentence each (for the provenance).
    versions : dict of str to str
        jsblin, JSBSim, Python, NumPy, matplotlib and the platform.
    command : str
        The command line that asked for it ('' when called from Python).
    """

    document: dict
    model: Any
    modes: Any
    validation: Any
    steps: tuple[str, ...]
    versions: dict = field(default_factory=dict)
    command: str = ""

    def to_dict(self) -> dict:
        """What the report shows as data: the ``linear_model.json`` document with ``validation``
        (``validation.json``'s document, None when not flown), ``steps``, ``versions`` and
        ``command`` (``jsblin report --json``)."""
        return {**self.document, "validation": None if self.validation is None else self.validation.to_dict(),
                "steps": list(self.steps), "versions": dict(self.versions), "command": self.command}


def build_report(session: Any, trim_point: Any, *, points: int = 5, steps: str = "adaptive",
                 validate: bool = True, duration_s: float | None = None, strict: bool = False,
                 command: str = "", progress: Any = None) -> Report:
    """Linearize ``trim_point``, name and rate its modes, validate the model against JSBSim.

    Parameters
    ----------
    session : jsblin.session.Session
        The loaded aircraft at the condition.
    trim_point : jsblin.trim.TrimPoint
        Its trim (:func:`jsblin.trim.trim`).
    points : {3, 5, 7}
        Lagrange formula of the Jacobian.
    steps : {"adaptive", "appendix-b"}
        Perturbation steps (:func:`jsblin.linearize.linearize`).
    validate : bool
        Fly :mod:`jsblin.validate`'s inputs (about 20 s on the 737); without it the
        report says the overlays were not asked for.
    duration_s : float, optional
        Length of each validation run, s (default :data:`jsblin.validate.DURATION_S`).
    strict : bool
        Passed to the validation session's trim (the step of its flights reloads JSBSim).
    command : str
        The command line, recorded in the provenance.
    progress : callable, optional
        Passed to :func:`jsblin.validate.validate`: ``progress(done_before, total, axis)``
        before each axis is flown.

    Returns
    -------
    Report
    """
    import numpy as np

    from jsblin import __version__
    from jsblin.linearize import analyze_model, linearize

    model = linearize(session, trim_point, points=points, steps=steps)
    analysis = analyze_model(model, trim_point.condition)
    document = model.to_dict(analysis.to_dict())
    done = [f"trimmed: {trim_point.how}, {trim_point.iterations} Newton iterations (JSBSim's own trim: "
            f"{trim_point.jsbsim_trim})",
            f"linearized in body axes by the {model.points}-point Lagrange formula (TM-78710 Eq. "
            f"{ {3: 8, 5: 9, 7: 10}[model.points] }), steps {steps}, {model.provenance.get('evaluations', '?')} "
            "evaluations of f(x, u)",
            f"named the modes and rated them by MIL-F-8785C, Class III, category "
            f"{analysis.qualities.category if analysis.qualities is not None else '-'}"]
    validation = None
    if validate:
        from jsblin.validate import DURATION_S, validate as validate_model, validation_session

        duration = DURATION_S if duration_s is None else duration_s
        flight, flight_tp, step = validation_session(session, trim_point, model, duration_s=duration, strict=strict)
        validation = validate_model(flight, flight_tp, model, duration_s=duration, step=step, progress=progress)
        done.append(f"flew a doublet on each control surface and a throttle step, {duration:g} s each, in JSBSim at "
                    f"1/{1.0 / validation.dt_s:.4g} s and in the linear model: verdict {validation.verdict}")
    import matplotlib

    versions = {"jsblin": __version__, "jsbsim": str(model.provenance.get("jsbsim", "?")),
                "python": platform.python_version(), "numpy": np.__version__, "matplotlib": matplotlib.__version__,
                "platform": platform.platform()}
    return Report(document=document, model=model, modes=analysis.modes, validation=validation, steps=tuple(done),
                  versions=versions, command=command)


# ----------------------------------------------------------------------------- rendering

_CSS = """
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em auto; max-width: 1100px;
       padding: 0 1em; color: #1b1b1b; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; border-bottom: 1px solid #bbb;
     margin-top: 1.6em; } h3 { font-size: 1em; }
table { border-collapse: collapse; margin: 0.6em 0; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
.matrix { font-size: 12px; } .wide { overflow-x: auto; max-width: 100%; }
.warn { background: #ffe2b3; } .departs { background: #ffe2b3; } .fail { color: #a00; font-weight: bold; }
.pass { color: #060; font-weight: bold; }
.note { color: #444; font-size: 0.92em; } ul.warnings li { font-family: monospace; font-size: 12px; }
figure { margin: 0.8em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
pre { white-space: pre-wrap; font-size: 12px; }
@media print { body { max-width: none; margin: 0; font-size: 11px; } .matrix { font-size: 9px; }
  figure, table, ul { break-inside: avoid; } h2, h3 { break-after: avoid; } .wide { overflow: visible; } }
@page { size: A4; margin: 12mm; }
"""


def render_html(report: Report) -> str:
    """The report as one self-contained HTML document (figures embedded, no script, no link).

    Parameters
    ----------
    report : Report
        From :func:`build_report`.

    Returns
    -------
    str
        The HTML text (UTF-8).
    """
    doc = report.document
    cond = doc["condition"]
    title = f"{doc['aircraft']}: " + (f"condition {cond['id']}, " if cond.get("id") else "") + cond["description"]
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
             f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>",
             f"<h1>{_e(title)}</h1>",
             f"<p class=\"note\">jsblin {_e(report.versions.get('jsblin', ''))} with JSBSim "
             f"{_e(report.versions.get('jsbsim', ''))}; fcs {_e(str(doc['provenance'].get('fcs', '')))}"
             + (f"; <code>{_e(report.command)}</code>" if report.command else "") + "</p>",
             _condition_section(doc), _trim_section(doc), _matrix_section(report), _modes_section(report),
             _validation_section(report), _provenance_section(report), "</body></html>\n"]
    return "\n".join(parts)


def _e(text: Any) -> str:
    return html.escape(str(text), quote=True)


def _num(x: Any, spec: str = ".6g") -> str:
    return "-" if x is None else format(x, spec)


def _table(header: list[str], rows: list[list[str]], left: int | str = 1, cls: str = "",
           row_classes: list[str] | None = None) -> str:
    """An HTML table; cells are HTML already (escape before). ``left``: the number of leading columns
    aligned left, or one letter per column, ``l`` or ``r`` (as :func:`jsblin._text.format_table`)."""
    if isinstance(left, int):
        left = "l" * left + "r" * max(0, len(header) - left)
    lefts = {k for k, a in enumerate(left) if a == "l"}
    head = "".join(f"<th class=\"l\">{h}</th>" if k in lefts else f"<th>{h}</th>" for k, h in enumerate(header))
    body = []
    for i, r in enumerate(rows):
        rc = f" class=\"{row_classes[i]}\"" if row_classes and row_classes[i] else ""
        body.append(f"<tr{rc}>" + "".join(f"<td class=\"l\">{c}</td>" if k in lefts else f"<td>{c}</td>"
                                          for k, c in enumerate(r)) + "</tr>")
    return (f"<div class=\"wide\"><table class=\"{cls}\"><thead><tr>{head}</tr></thead><tbody>"
            + "".join(body) + "</tbody></table></div>")


def departures(condition: dict) -> list[str]:
    """The figures where the achieved condition is more than :data:`DEPARTURE_TOLERANCES` from the one
    asked (or the table's), as ``"name: asked -> achieved"``; ``condition`` as ``linear_model.json``'s."""
    out = []
    for key, label, unit, spec in _CONDITION_ROWS:
        asked, achieved = _asked(condition, key), condition["achieved"].get(key)
        if asked is not None and achieved is not None and abs(achieved - asked) > DEPARTURE_TOLERANCES[key]:
            out.append(f"{label}: {format(asked, spec)} -> {format(achieved, spec)} {unit}".rstrip())
    return out


def _asked(condition: dict, key: str) -> float | None:
    if key == "mach":
        return condition.get("table_mach") if condition.get("table_mach") is not None else condition.get("mach")
    if key == "vc_kt":
        return condition.get("table_vc_kt") if condition.get("table_vc_kt") is not None else condition.get("vc_kt")
    return condition.get(key)


def _condition_section(doc: dict) -> str:
    c = doc["condition"]
    held = {"mach": "Mach", "vc": "calibrated airspeed"}.get(c.get("hold", "mach"), c.get("hold"))
    rows, classes = [], []
    for key, label, unit, spec in _CONDITION_ROWS:
        asked, achieved = _asked(c, key), c["achieved"].get(key)
        if asked is None and achieved is None:
            continue
        off = asked is not None and achieved is not None and abs(achieved - asked) > DEPARTURE_TOLERANCES[key]
        rows.append([_e(label), _e(unit), _num(asked, spec), _num(achieved, spec),
                     _num(achieved - asked, "+" + spec) if off else ""])
        classes.append("departs" if off else "")
    asked_head = "table" if c.get("id") else "asked"
    out = ["<section id=\"condition\"><h2>1. Flight condition</h2>",
           f"<p>{_e(_configuration(c))}; the trim holds the {_e(held)}.</p>",
           _table(["", "unit", asked_head, "achieved", "departs by"], rows, left=2, row_classes=classes)]
    notes = list(c.get("notes") or [])
    trim = doc["trim"]
    if "descent_at_thrust_limit" in str(trim.get("how", "")).split("+"):
        notes.insert(0, f"not level: level flight needs more thrust than the engines give (u_dot "
                        f"{trim.get('level_deficit_m_s2', 0.0):+.3f} m/s^2 left at full throttle); the trim is the "
                        f"steady descent at full throttle, gamma {trim['gamma_deg']:.2f} deg")
    off = departures(c)
    if off or notes:
        out.append("<h3>Where it departs from the " + ("table" if c.get("id") else "request") + "</h3><ul>")
        if off:
            out.append(f"<li>achieved differs: {_e('; '.join(off))}</li>")
        out += [f"<li>{_e(n)}</li>" for n in notes]
        out.append("</ul>")
    else:
        out.append("<p>The trim achieves the condition asked.</p>")
    out.append("</section>")
    return "\n".join(out)


def _configuration(c: dict) -> str:
    """The condition's description, c.g., flaps and gear, leaving out what the condition does not set."""
    parts = [c["description"], f"c.g. {c.get('cg') or 'stock'}"]
    if c.get("flap_deg") is not None:
        parts.append(f"flaps {c['flap_deg']:g} deg")
    if c.get("gear") is not None:
        parts.append(f"gear {c['gear']}")
    return ", ".join(parts)


def _trim_section(doc: dict) -> str:
    t = doc["trim"]
    units = dict(zip(doc["states"], doc["state_units"]))
    srows = [[_e(n), _num(v), _e(units.get(n, ""))] for n, v in t["states"].items()]
    srows += [["alpha", _num(t["alpha_deg"]), "deg"], ["beta", _num(t["beta_deg"]), "deg"],
              ["V<sub>T</sub>", _num(t["vt_m_s"]), "m/s"], ["qbar", _num(t["qbar_pa"], ".1f"), "Pa"]]
    crows = [[_e(n), _num(v), _e(t["control_units"].get(n, ""))] for n, v in t["controls"].items()]
    crows += [[f"thrust engine {i}", _num(v, ".1f"), "N"] for i, v in enumerate(t.get("thrust_per_engine_n") or [])]
    tol = t.get("tolerances") or {}
    rrows = []
    for n, v in t["residuals"].items():
        unit = t["residual_units"].get(n, "")
        bound = tol.get("linear_m_s2") if unit == "m/s^2" else tol.get("angular_rad_s2")
        rrows.append([_e(n), f"{v:+.2e}", _e(unit), _num(bound, ".0e")])
    steady = t.get("steady") or {}
    flown = [[_e(k), _num(v, ".4g")] for k, v in steady.items() if k != "asked" and isinstance(v, (int, float))]
    # the table's figures against the achieved ones are section 1's
    notes = [n for n in t.get("notes") or [] if not n.startswith("table:")]
    return "\n".join([
        "<section id=\"trim\"><h2>2. Trim</h2>",
        f"<p>{_e(t['how'])}, gamma {t['gamma_deg']:.3f} deg, {t['iterations']} Newton iterations "
        f"(JSBSim's own trim: {_e(t['jsbsim_trim'])}); converged: {_e(t['converged'])}.</p>",
        "<div style=\"display:flex;flex-wrap:wrap;gap:2em\">",
        _table(["state", "value", "unit"], srows), _table(["control", "value", "unit"], crows),
        _table(["residual", "value", "unit", "bound"], rrows),
        _table(["steady flight", "value"], flown) if flown else "", "</div>",
        ("<ul class=\"note\">" + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul>") if notes else "",
        "</section>"])


def _flagged(model: Any) -> set[tuple[str, str, str]]:
    """``(matrix, row, column)`` of the entries whose estimate passes 1 % (the entries
    ``trim-and-linearize`` warns about)."""
    from jsblin.linearize import large_error_entries

    return {(name, f.row, f.col) for name, f in large_error_entries(model, rel_tol=0.01)}


def _matrix_table(name: str, value: Any, error: Any, rows: list[str], cols: list[str], units: list[str],
                  flagged: set) -> str:
    body = []
    for i, r in enumerate(rows):
        cells = [_e(r)]
        for j, c in enumerate(cols):
            v, err = float(value[i, j]), float(error[i, j])
            rel = f" ({100 * err / abs(v):.2g} %)" if v != 0.0 else ""
            tip = _e(f"{name}[{r}, {c}] = {v:.6g}, estimated error {err:.2g}{rel}")
            cls = " class=\"warn\"" if (name, r, c) in flagged else ""
            cells.append(f"<span title=\"{tip}\"{cls}>{v:.4g}</span>")
        body.append(cells)
    header = [""] + [f"{_e(c)}<br><span class=\"note\">[{_e(u)}]</span>" for c, u in zip(cols, units)]
    return _table(header, body, cls="matrix")


def _matrix_section(report: Report) -> str:
    m, doc = report.model, report.document
    rows = [f"{s}_dot" for s in m.states]
    flagged = _flagged(m)
    warnings = doc.get("error_warnings") or []
    out = ["<section id=\"matrices\"><h2>3. Linear model: A and B</h2>",
           f"<p>{_e(m.axes)} axes, {m.points}-point Lagrange formula, steps "
           f"{_e(m.provenance.get('step_mode', ''))}; states in SI units (angles in rad), inputs in their columns' "
           "units. "
           "Hover an entry for its error estimate; entries marked <span class=\"warn\">like this</span> have an "
           "estimate above 1 % of their size.</p>",
           "<h3>A</h3>", _matrix_table("A", m.A, m.A_error, rows, list(m.states), list(m.state_units), flagged),
           "<h3>B</h3>", _matrix_table("B", m.B, m.B_error, rows, list(m.inputs), list(m.input_units), flagged)]
    if warnings:
        out.append(f"<h3>Error warnings ({len(warnings)})</h3><p>The linear model is not exact at these entries "
                   "(TM-78710 p. 9):</p><ul class=\"warnings\">"
                   + "".join(f"<li>{_e(w)}</li>" for w in warnings) + "</ul>")
    else:
        out.append("<p>No entry has an error estimate above 1 % of its size.</p>")
    out.append("</section>")
    return "\n".join(out)


def _modes_section(report: Report) -> str:
    from jsblin.modes import mode_table_rows

    header, rows = mode_table_rows(report.modes)
    out = ["<section id=\"modes\"><h2>4. Modes and flying qualities</h2>",
           _table([_e(h) for h in header], [[_e(c) for c in r] for r in rows], left=2)]
    fq = report.document.get("flying_qualities")
    if fq:
        qrows, classes = [], []
        for c in fq["checks"]:
            level = "none" if c["level"] is None else str(c["level"])
            qrows.append([_e(c["mode"]), _e(c["criterion"]), _num(c["value"], ".4g"), _e(c["unit"]), level,
                          _e(c["limits"]), _e(c["paragraph"])])
            classes.append("" if c["level"] == 1 else "departs")
        out += [f"<h3>{_e(fq['specification'])}, Class {_e(fq['aircraft_class'])}, category {_e(fq['category'])}"
                f"</h3><p class=\"note\">category {_e(fq['category'])}: {_e(fq['category_reason'])}</p>",
                _table(["mode", "criterion", "value", "unit", "level", "limits", "paragraph"], qrows, left="llrlrll",
                       row_classes=classes)]
    out += ["<h3>s-plane map</h3>",
            _figure(_s_plane_png(report.modes), "The roots of A with lines of constant damping ratio ζ; "
                                               "the inset zooms on the roots near the origin."),
            "</section>"]
    return "\n".join(out)


def _validation_section(report: Report) -> str:
    v = report.validation
    out = ["<section id=\"validation\"><h2>5. Linear against nonlinear</h2>"]
    if v is None:
        out.append("<p>Not flown (asked without validation).</p></section>")
        return "\n".join(out)
    out.append(f"<p>From the trim, each input flown in JSBSim and in the linear model for {v.duration_s:g} s at "
               f"1/{1.0 / v.dt_s:.4g} s. Mismatch: normalized RMS, rms(linear - JSBSim) / max|JSBSim - JSBSim "
               "unforced|, in %; judged states in bold.</p>")
    head = ["axis", "input"] + [_e(s) for s in v.states] + ["bound", "verdict"]
    rows = []
    for a in v.axes:
        p = a.plan
        flown = (f"{p.shape} {p.amplitude:+.3g} {p.unit}" + (f", {p.duration_s:.3g} s" if p.duration_s else "")
                 + f" at {p.start_s:g} s")
        cells = [_e(p.axis), _e(flown if a.mismatch else "not flown: " + (p.skip or "-"))]
        by_state = {m.state: m for m in a.mismatch}
        for s in v.states:
            m = by_state.get(s)
            text = "-" if m is None else f"{100 * m.normalized_rms:.2f}"
            cells.append(f"<b>{text}</b>" if s in a.plan.states else text)
        cls = "pass" if a.verdict == "pass" else "fail"
        cells += [f"{100 * a.plan.bound:g} %", f"<span class=\"{cls}\">{_e(a.verdict)}</span>"]
        rows.append(cells)
    out.append(_table(head, rows, left=2))
    cls = "pass" if v.verdict == "pass" else "fail"
    out.append(f"<p>Verdict: <span class=\"{cls}\">{_e(v.verdict)}</span></p>")
    notes = ([v.step.message] if v.step is not None else []) + [f"{a.plan.axis}: {r}" for a in v.axes
                                                               for r in a.reasons]
    if notes:
        out.append("<ul class=\"note\">" + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul>")
    if any(a.run is not None for a in v.axes):
        out.append(_figure(_validation_png(v), "Each axis's judged states as their move from JSBSim's unforced "
                                               "run: JSBSim solid, linear model dashed."))
    out.append("</section>")
    return "\n".join(out)


def _provenance_section(report: Report) -> str:
    doc, m = report.document, report.model
    prov = m.provenance
    versions = [[_e(k), _e(v)] for k, v in report.versions.items()]  # left-aligned: platform strings are long
    runtime = prov.get("runtime_model") or {}
    patch = runtime.get("patch") or {}
    prows = []
    for k, v in patch.items():
        if isinstance(v, dict):
            v = ", ".join(f"{kk} {vv:.6g}" if isinstance(vv, float) else
                          f"{kk} [{', '.join(f'{x:.6g}' for x in vv)}]" if isinstance(vv, list) else f"{kk} {vv}"
                          for kk, vv in v.items())
        elif isinstance(v, list):
            v = "; ".join(str(x) for x in v) or "none"
        prows.append([_e(k), _e(v)])
    units = dict(zip(list(m.states) + list(m.inputs), list(m.state_units) + list(m.input_units)))
    crows = []
    for name, rec in (prov.get("columns") or {}).items():
        crows.append([_e(name), _num(rec.get("base_step"), ".4g"), _num(rec.get("step"), ".4g"),
                      _e(units.get(name, "")), _e(rec.get("formula", "")), _e(rec.get("reason") or "")])
    return "\n".join([
        "<section id=\"provenance\"><h2>6. Provenance</h2>",
        "<h3>What jsblin did</h3><ol>" + "".join(f"<li>{_e(s)}</li>" for s in report.steps) + "</ol>",
        "<h3>Versions</h3>", _table(["", "version"], versions, left=2),
        f"<h3>Runtime copy of the model</h3><p class=\"note\">{_e(runtime.get('root', ''))}</p>",
        _table(["patch", "what"], prows, left=2) if prows else "<p>No patch.</p>",
        "<h3>Perturbation steps</h3>",
        _table(["column", "base step", "step", "unit", "formula", "why"], crows, left="lrrlll") if crows else
        "<p>" + _e(", ".join(f"{k} {v:.4g}" for k, v in doc["jacobian"]["steps"].items())) + "</p>",
        "</section>"])


# ----------------------------------------------------------------------------- figures

def _figure(data_uri: str, caption: str) -> str:
    return f"<figure><img src=\"{data_uri}\" alt=\"{_e(caption)}\"><figcaption>{_e(caption)}</figcaption></figure>"


def _png(fig: Any) -> str:
    """``fig`` as a ``data:image/png;base64`` URI (the figure is closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=100)
    finally:
        plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _s_plane_png(table: Any) -> str:
    from jsblin.plots import plot_modes

    return _png(plot_modes(table)["legend"][0].figure)


def _validation_png(validation: Any) -> str:
    from jsblin.plots import plot_validation

    return _png(plot_validation(validation)["title"][0].figure)
