"""``jsblin response AIRCRAFT CONDITION-FLAGS --input SPEC``: linear against nonlinear responses."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from jsblin.cli._common import add_condition_flags, add_output_dir, parse_float_list
from jsblin.errors import UnknownNameError, UsageError

__all__ = ["add_parser"]

# Kept here rather than imported from jsblin.response so that `jsblin --help` stays light.
_STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")


def add_parser(subparsers: Any) -> None:
    """Register ``jsblin response``."""
    from jsblin.response import INPUT_GRAMMAR

    p = subparsers.add_parser(
        "response",
        help="overlay JSBSim's and the linear model's responses to an input",
        description="Fly inputs from the trim point in JSBSim and in the linear model (TM-78710\n"
                    "Eq. 12-16), overlay the time histories, print the mismatch per state and, with\n"
                    "--amplitudes, where the linear model stops holding.",
        epilog=INPUT_GRAMMAR + "\n\noutputs (SI; angles in rad): DIR/response.csv, DIR/response.png, "
               "DIR/response.svg;\nwith --amplitudes: DIR/response_xF.* per factor F and DIR/envelope.csv/.png/.svg.\n"
               "CSV columns: time_s, <state>_nonlinear and <state>_linear per state, the controls\n"
               "(<control>_<unit>), then <state>_reference (JSBSim without input, or the trim state).\n"
               "mismatch: RMS and peak of linear - nonlinear, each divided by the excursion, the largest\n"
               "distance of the nonlinear state from the reference; drift: how far the reference moved.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_condition_flags(p)
    p.add_argument("--input", action="append", required=True, metavar="SPEC", dest="inputs",
                   help="CONTROL:SHAPE:AMPLITUDE[:DURATION][@START], e.g. elevator:doublet:0.5deg:2s "
                        "(repeatable; grammar below)")
    p.add_argument("--duration", type=float, default=20.0, metavar="S", help="length of the run, s (default 20)")
    p.add_argument("--dt", type=float, default=1.0 / 120.0, metavar="S",
                   help="step of both simulations, s (default 1/120, JSBSim's rate)")
    p.add_argument("--states", metavar="LIST",
                   help="comma-separated states to plot and tabulate (default all: " + ",".join(_STATES) + ")")
    p.add_argument("--method", choices=("exact", "pade"), default="exact",
                   help="linear solution: exact matrix exponential or TM-78710 COEFF's Pade form (default exact)")
    p.add_argument("--input-rate", choices=("zero", "backward", "forward"), default="zero",
                   help="the du_dot term of Eq. 12: zero (input held over each step, as JSBSim is given it), "
                        "backward (Eq. 15) or forward difference (default zero)")
    p.add_argument("--reference", choices=("unforced", "trim"), default="unforced",
                   help="what the linear perturbation is added to: JSBSim's own run without input "
                        "(default; JSBSim's round Earth makes a level trim drift) or the trim state (Eq. 16)")
    p.add_argument("--points", type=int, choices=(3, 5, 7), default=5,
                   help="Lagrange formula of the linearization (default 5)")
    p.add_argument("--amplitudes", metavar="LIST",
                   help="comma-separated factors on every --input amplitude, e.g. 0.5,1,2,5: repeat the run "
                        "at each and report where the normalized RMS mismatch passes --threshold")
    p.add_argument("--threshold", type=float, default=0.10, metavar="F",
                   help="normalized RMS mismatch that ends the linear range, as a fraction (default 0.10)")
    add_output_dir(p)
    p.set_defaults(func=_run)


def _load_model(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    """Trim the aircraft and linearize it in body axes: (session, trim_point, model)."""
    from jsblin.cli._common import load_trimmed
    from jsblin.linearize import linearize

    session, trim_point = load_trimmed(args)
    model = linearize(session, trim_point, points=args.points, axes="body")
    return session, trim_point, model


def _newton_per_unit(model: Any) -> dict[str, float]:
    """Thrust per control unit for controls the model takes as a thrust (N) input."""
    imap = (getattr(model, "provenance", None) or {}).get("input_map", {}) or {}
    out = {}
    for inp, entry in imap.items():
        j = list(model.inputs).index(inp) if inp in model.inputs else None
        if j is not None and model.input_units[j] == "N" and entry.get("control") not in (None, inp):
            out[entry["control"]] = float(entry.get("per_control_unit", 0.0))
    return out


def _fmt(value: float, digits: int = 4) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}g}"


def _pct(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{100.0 * value:.2f} %"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    right = [i > 1 for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.rjust(w) if r else c.ljust(w) for c, w, r in zip(cells, widths, right)).rstrip()

    return "\n".join([line(header), line(["-" * w for w in widths]), *(line(r) for r in rows)])


def _mismatch_table(run: Any, mm: Sequence[Any], states: Sequence[str]) -> str:
    drift = np.max(np.abs(run.x_reference - run.x_reference[0]), axis=0)
    rows = [[m.state, m.unit, _fmt(m.excursion), _fmt(m.rms), _fmt(m.peak), _pct(m.normalized_rms),
             _pct(m.normalized_peak), _fmt(float(drift[j]), 3)] for j, m in enumerate(mm) if m.state in states]
    return _table(["state", "unit", "excursion", "rms", "peak", "rms/excursion", "peak/excursion", "drift"], rows)


def _envelope_table(env: Any) -> str:
    header = ["state", "status"] + [f"x{s:g}" for s in env.scales] + [f"{100 * env.threshold:g} % at x"]
    rows = []
    for j, name in enumerate(env.states):
        cells = [name, env.status[j]] + [_pct(v) for v in env.normalized_rms[:, j]]
        cells.append(_fmt(env.limit_scale[j], 3) if env.status[j] == "crosses" else
                     {"holds": f"> {env.scales[-1]:g}", "fails": f"< {env.scales[0]:g}"}.get(env.status[j], "-"))
        rows.append(cells)
    return _table(header, rows)


def _response_csv(run: Any) -> str:
    cols = ["time_s"]
    for s in run.states:
        cols += [f"{s}_nonlinear", f"{s}_linear"]
    cols += [f"{c}_{u}" for c, u in zip(run.controls, run.control_units)]
    cols += [f"{s}_reference" for s in run.states]
    lines = [",".join(cols)]
    for k in range(run.t_s.size):
        vals = [run.t_s[k]]
        for j in range(len(run.states)):
            vals += [run.x_nonlinear[k, j], run.x_linear[k, j]]
        vals += list(run.u[k])
        vals += list(run.x_reference[k])
        lines.append(",".join(f"{v:.10g}" for v in vals))
    return "\n".join(lines) + "\n"


def _envelope_csv(env: Any) -> str:
    lines = ["scale," + ",".join(f"{s}_normalized_rms,{s}_normalized_peak" for s in env.states)]
    for i, scale in enumerate(env.scales):
        vals = []
        for j in range(len(env.states)):
            vals += [env.normalized_rms[i, j], env.normalized_peak[i, j]]
        lines.append(f"{scale:g}," + ",".join(f"{v:.6g}" for v in vals))
    return "\n".join(lines) + "\n"


def _save_figure(fig: Any, out_dir: Path, stem: str) -> list[Path]:
    from jsblin._io import write_atomic

    written = []
    for suffix, kw in ((".png", {"dpi": 120}), (".svg", {})):
        written.append(write_atomic(out_dir / f"{stem}{suffix}", lambda tmp, kw=kw: fig.savefig(tmp, **kw)))
    return written


def _run(args: argparse.Namespace) -> int:
    if not (args.duration > 0.0 and math.isfinite(args.duration)):
        raise UsageError(f"--duration must be a positive number of seconds, got {args.duration:g}")
    if not (args.dt > 0.0 and args.dt <= args.duration / 2.0):
        raise UsageError(f"--dt must be > 0 s and at most half of --duration, got {args.dt:g} s")
    states = _STATES
    if args.states:
        states = tuple(s.strip() for s in args.states.split(",") if s.strip())
        bad = [s for s in states if s not in _STATES]
        if bad or not states:
            raise UnknownNameError(f"--states takes names from {','.join(_STATES)}, got {args.states!r}")
    scales = None
    if args.amplitudes:
        scales = sorted(set(parse_float_list(args.amplitudes, "--amplitudes")))
        if not all(s > 0.0 and math.isfinite(s) for s in scales):
            raise UsageError(f"--amplitudes must be positive factors, got {args.amplitudes!r}")
    if not (0.0 < args.threshold < math.inf):
        raise UsageError(f"--threshold must be a positive fraction such as 0.1, got {args.threshold:g}")
    out_dir = Path(args.output) if args.output else None
    if out_dir is not None:
        if out_dir.exists() and not out_dir.is_dir():
            raise UsageError(f"-o {args.output!r} exists and is not a directory")

    from jsblin.response import parse_input_spec, run_mismatch, run_response, validity_envelope

    session, trim_point, model = _load_model(args)
    newton = _newton_per_unit(model)
    specs = [parse_input_spec(text, session.controls, newton_per_unit=newton) for text in args.inputs]

    unforced = None
    runs = {}
    for factor in scales or [1.0]:
        run = run_response(session, trim_point, model, [s.scaled(factor) for s in specs], args.duration,
                           args.dt, method=args.method, input_rate_kind=args.input_rate,
                           reference=args.reference, x_unforced=unforced)
        if args.reference == "unforced":
            unforced = run.x_reference  # the same for every amplitude
        runs[factor] = run
    about = "JSBSim's run without input" if args.reference == "unforced" else "the trim state"
    for factor, run in runs.items():
        label = f", amplitude x{factor:g}" if scales else ""
        print(f"mismatch of the linear model ({run.method}) against JSBSim over {args.duration:g} s{label}, "
              f"about {about}:")
        print(_mismatch_table(run, run_mismatch(run), states))
        print()
    env = validity_envelope(runs, threshold=args.threshold, states=states) if scales else None
    if env is not None:
        print(f"validity envelope: normalized RMS mismatch by amplitude factor "
              f"(threshold {100 * args.threshold:g} %):")
        print(_envelope_table(env))

    if out_dir is None:
        return 0
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsblin._io import write_text_atomic
    from jsblin.plots._response import plot_envelope, plot_response

    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for factor, run in runs.items():
        stem = "response" if not scales else f"response_x{factor:g}"
        written.append(write_text_atomic(out_dir / f"{stem}.csv", _response_csv(run)))
        fig = plot_response(run, states=states)[states[0]][0].figure
        written += _save_figure(fig, out_dir, stem)
        plt.close(fig)
    if env is not None:
        written.append(write_text_atomic(out_dir / "envelope.csv", _envelope_csv(env)))
        fig, ax = plt.subplots(figsize=(7.0, 4.6))
        plot_envelope(env, ax=ax)
        written += _save_figure(fig, out_dir, "envelope")
        plt.close(fig)
    print("wrote " + " ".join(str(p) for p in written))
    return 0
