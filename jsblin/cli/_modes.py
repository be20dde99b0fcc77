"""``jsblin modes MODEL.json`` or ``jsblin modes --matrix FILE``: the named modes of an A matrix.

``MODEL.json`` is a ``linear_model.json`` (DESIGN.md): its ``states``, ``A`` and ``x0``
are read (the trim speed comes from ``x0``). ``--matrix`` takes a bare matrix: JSON with
``A`` and ``states`` (and optionally ``x0`` or ``trim_speed_m_s``), or CSV whose header
row names the states and whose rows are the rows of A (``#`` lines are comments). States
named as JSBSim's FGLinearization names them (``Vt, Alpha, Theta, Q, Beta, Phi, P, Psi, R,
Latitude, Longitude, Alt``) are taken in its units (ft/s, ft) and converted
(:mod:`jsblin.fglinearization`); its position states are left out.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import math
import sys
from pathlib import Path

from jsblin.cli._common import add_output_flags, note, print_json
from jsblin.errors import UsageError

__all__ = ["add_parser"]


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``jsblin modes``."""
    p = subparsers.add_parser(
        "modes",
        help="eigenvalues, figures and names of the modes of a linear model",
        description="Eigenvalues, damping, frequency, period, times to half/double amplitude and a name "
                    "for every mode of a saved linear model (linear_model.json) or a bare A matrix.",
    )
    p.add_argument("model", nargs="?", metavar="MODEL.json", help="a linear_model.json written by trim-and-linearize")
    p.add_argument("--matrix", metavar="FILE",
                   help="a bare A matrix: JSON with 'A' and 'states', or CSV with a header of state names")
    p.add_argument("--trim-speed-m-s", type=float, metavar="V",
                   help="trim speed, m/s, to scale u, w, v in the participation (default: from x0, "
                        "else estimated from A's kinematic terms)")
    p.add_argument("--linearity", action="store_true",
                   help="with MODEL.json: trim the aircraft again at the model's condition, linearize it with "
                        "the 3-, 5- and 7-point formulas and report the spread of each mode's damping and "
                        "frequency (TM-78710 p. 9); spreads over 5 %% are flagged")
    p.add_argument("--root", metavar="DIR", help="with --linearity: the JSBSim root the model came from")
    fmt = p.add_mutually_exclusive_group()
    add_output_flags(p, "print the mode records as JSON", json_group=fmt)
    fmt.add_argument("--csv", action="store_true", help="print the mode table as CSV")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from jsblin.modes import analyze_modes, format_mode_table, mode_table_csv, trim_speed_from_x0

    if (args.model is None) == (args.matrix is None):
        raise UsageError("give either MODEL.json or --matrix FILE (exactly one)")
    if args.linearity and args.model is None:
        raise UsageError("--linearity needs MODEL.json (a bare matrix has no aircraft to linearize again)")
    if args.trim_speed_m_s is not None and not (args.trim_speed_m_s > 0 and math.isfinite(args.trim_speed_m_s)):
        raise UsageError(f"--trim-speed-m-s must be a positive number of m/s, got {args.trim_speed_m_s}")
    if args.model is not None:
        doc = _read_json(args.model)
        for key in ("states", "A", "x0"):
            if key not in doc:
                raise UsageError(f"{args.model}: a linear_model.json needs '{key}', it has {', '.join(doc) or 'nothing'}")
        states, A, x0, speed = doc["states"], doc["A"], doc["x0"], None
    else:
        states, A, x0, speed = _read_matrix(args.matrix)
    states = _state_list(states, args.model or args.matrix)
    A = _square(A, len(states), args.model or args.matrix)
    from jsblin.fglinearization import convert_fgl_states, is_fgl_state_set

    if args.matrix is not None and is_fgl_state_set(states):
        # JSBSim's FGLinearization names and units (Vt ft/s, Alt ft): jsblin's names, SI.
        units = _read_json(args.matrix).get("state_units") if args.matrix.lower().endswith(".json") else None
        x0 = None if x0 is None else _floats(x0, "x0", args.matrix)
        new, A_si, x0_si, dropped = convert_fgl_states(states, A, x0, units, where=args.matrix)
        states, A = list(new), A_si.tolist()
        x0 = None if x0_si is None else x0_si.tolist()
        if dropped:
            note(args, f"note: {', '.join(dropped)} (FGLinearization's position states) left out; Vt and Alt in SI")
    source = "given"
    if args.trim_speed_m_s is not None:
        speed = args.trim_speed_m_s
    elif speed is None and x0 is not None:
        speed, source = trim_speed_from_x0(states, _floats(x0, "x0", args.model or args.matrix)), "x0"
    table = analyze_modes(A, states, trim_speed_m_s=speed)
    if table.trim_speed_source == "given" and source != "given":
        table = dataclasses.replace(table, trim_speed_source=source)
    report = _linearity(doc, args.root) if args.linearity else None
    if args.json:
        out = table.to_dict()
        if report is not None:
            out["linearity"] = report.to_dict()
        print_json(out)
    elif args.csv:
        sys.stdout.write(mode_table_csv(table))
    else:
        sys.stdout.write(format_mode_table(table))
    if report is not None and not args.json:
        from jsblin.linearity import format_linearity

        text = ("\nlinearity (TM-78710 p. 9): the same trim linearized with the 3-, 5- and 7-point formulas\n"
                + format_linearity(report))
        if args.csv:  # stdout holds the CSV alone
            note(args, text.rstrip("\n"))
        else:
            sys.stdout.write(text)
    return 0


def _linearity(doc: dict, root: str | None):
    """Trim again at the document's condition and compare the 3-, 5- and 7-point modes."""
    from jsblin.linearity import linearity_of_model

    for key in ("aircraft", "condition", "provenance"):
        if key not in doc:
            raise UsageError(f"--linearity needs the model's '{key}' (a linear_model.json from trim-and-linearize)")
    return linearity_of_model(doc, root)


def _read_text(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{path}: cannot be read ({exc.__class__.__name__}: {exc})") from None


def _read_json(path: str) -> dict:
    try:
        doc = json.loads(_read_text(path))
    except json.JSONDecodeError as exc:
        raise UsageError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(doc, dict):
        raise UsageError(f"{path}: expected a JSON object, got a {type(doc).__name__}")
    return doc


def _read_matrix(path: str):
    if path.lower().endswith(".json"):
        doc = _read_json(path)
        for key in ("A", "states"):
            if key not in doc:
                raise UsageError(f"{path}: a matrix file needs '{key}', it has {', '.join(doc) or 'nothing'}")
        speed = doc.get("trim_speed_m_s")
        if speed is not None:
            speed = _floats([speed], "trim_speed_m_s", path)[0]
        return doc["states"], doc["A"], doc.get("x0"), speed
    text = _read_text(path)
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise UsageError(f"{path}: empty CSV; expected a header of state names and the rows of A")
    rows = list(csv.reader(io.StringIO("\n".join(lines))))
    states = [s.strip() for s in rows[0]]
    A = [[_cell(c, path, i + 2) for c in row] for i, row in enumerate(rows[1:])]
    return states, A, None, None


def _cell(text: str, path: str, line: int) -> float:
    try:
        return float(text)
    except ValueError:
        raise UsageError(f"{path}: row {line} has {text!r}, expected a number") from None


def _state_list(states, path):
    if not isinstance(states, list) or not all(isinstance(s, str) for s in states) or not states:
        raise UsageError(f"{path}: 'states' must be a list of state names, got {states!r}")
    return states


def _floats(values, what, path):
    try:
        out = [float(v) for v in values]
    except (TypeError, ValueError):
        raise UsageError(f"{path}: {what} must be numbers, got {values!r}") from None
    return out


def _square(A, n, path):
    if not isinstance(A, list) or not all(isinstance(r, list) for r in A):
        raise UsageError(f"{path}: A must be a list of rows")
    widths = sorted({len(r) for r in A})
    if len(A) != n or widths != [n]:
        cols = "/".join(map(str, widths)) or "0"
        raise UsageError(f"{path}: A must be {n}x{n} (a row and a column per state), got {len(A)} rows of {cols} columns")
    return [_floats(r, "A", path) for r in A]
