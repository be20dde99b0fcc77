"""``jsblin response AIRCRAFT CONDITION-FLAGS --input SPEC``: linear against nonlinear responses."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from jsblin.cli._common import (add_condition_flags, add_linearize_flags, add_output_dir, add_output_flags, note,
                                parse_float_list, print_json, progress, report_written)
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
    p.add_argument("--dt", type=float, default=None, metavar="S",
                   help="step of both simulations, s (default: JSBSim's 1/120 s, halved until |lambda|max dt <= "
                        "0.1 and JSBSim's own integration error, predicted on the linear model for these inputs, "
                        "is at most 0.2 %% on the states shown, at most 65536 steps; a given step that breaks the "
                        "rule is kept, with a warning)")
    p.add_argument("--states", metavar="LIST",
                   help="comma-separated states to plot and tabulate (default all: " + ",".join(_STATES)
                        + ", and h with --with altitude)")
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
    add_linearize_flags(p)
    p.add_argument("--amplitudes", metavar="LIST",
                   help="comma-separated factors on every --input amplitude, e.g. 0.5,1,2,5: repeat the run "
                        "at each and report where the normalized RMS mismatch passes --threshold")
    p.add_argument("--threshold", type=float, default=0.10, metavar="F",
                   help="normalized RMS mismatch that ends the linear range, as a fraction (default 0.10)")
    add_output_dir(p)
    add_output_flags(p, "print the mismatch document as JSON: the step flown, per amplitude factor the run's "
                        "description and its mismatch per state shown, and the envelope with --amplitudes "
                        "(the time histories are response.csv, with -o)")
    p.set_defaults(func=_run)


def _load_model(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    """Trim the aircraft and linearize it in body axes, in a session loaded for the step of
    the flight: (session, trim_point, model).

    The step is fixed when JSBSim loads the model (its FCS keeps the step of loading), and
    the default step follows from the linear model and the inputs (:mod:`jsblin.timestep`):
    when it must be finer than JSBSim's 1/120 s, the aircraft is loaded again at that step,
    trimmed and linearized again (the zero-dt trim and model do not depend on the step).
    """
    from jsblin.cli._common import load_trimmed
    from jsblin.linearize import linearize
    from jsblin.session import DEFAULT_DT_S

    session, trim_point = load_trimmed(args, dt_s=args.dt if args.dt is not None else DEFAULT_DT_S)
    model = linearize(session, trim_point, points=args.points, axes="body", steps=args.steps)
    step = _step(args, session, model, args.dt)
    if step.dt_s != session.dt_s:
        session, trim_point = load_trimmed(args, dt_s=step.dt_s)
        model = linearize(session, trim_point, points=args.points, axes="body", steps=args.steps)
    return session, trim_point, model


def _shown_states(args: argparse.Namespace, model: Any = None) -> tuple[str, ...]:
    from jsblin.engine_states import is_engine_state
    from jsblin.extra_states import state_names

    # The engine states' names depend on the aircraft: the model's, once it is loaded.
    known = tuple(model.states) if model is not None else state_names(args.with_states)
    engines = "engines" in args.with_states
    states = known
    if args.states:
        states = tuple(s.strip() for s in args.states.split(",") if s.strip())
        bad = [s for s in states if s not in known and not (engines and model is None and is_engine_state(s))]
        if bad or not states:
            raise UnknownNameError(f"--states takes names from {','.join(known)}, got {args.states!r}")
    return states


def _step(args: argparse.Namespace, session: Any, model: Any, dt_s: float | None) -> Any:
    """The step rule of :mod:`jsblin.timestep` for the inputs, judged on the states shown by the
    project's 2 % criterion (JSBSim's own integration error held to a tenth of it)."""
    from jsblin.response import input_signal, parse_input_spec, thrust_per_control_unit, to_model_inputs
    from jsblin.timestep import Excitation, choose_time_step

    newton = thrust_per_control_unit(model)
    specs = [parse_input_spec(text, session.controls, newton_per_unit=newton) for text in args.inputs]
    controls = session.controls
    shown = tuple(s for s in _shown_states(args) if s in model.states)
    inputs = Excitation(label="the inputs", states=shown, bound=0.02,
                        du_model=lambda t_s: to_model_inputs(model, controls, input_signal(specs, controls, t_s)))
    return choose_time_step(model, dt_s, excitations=(inputs,), duration_s=args.duration)


def _save_figure(fig: Any, out_dir: Path, stem: str) -> list[Path]:
    from jsblin._io import write_atomic

    written = []
    for suffix, kw in ((".png", {"dpi": 120}), (".svg", {})):
        written.append(write_atomic(out_dir / f"{stem}{suffix}", lambda tmp, kw=kw: fig.savefig(tmp, **kw)))
    return written


def _run(args: argparse.Namespace) -> int:
    from jsblin.response import check_timing

    check_timing(args.duration, args.dt if args.dt is not None else 1.0 / 120.0)
    states = _shown_states(args)
    scales = None
    if args.amplitudes:
        scales = sorted(set(parse_float_list(args.amplitudes, "--amplitudes")))
        if not all(s > 0.0 and math.isfinite(s) for s in scales):
            raise UsageError(f"--amplitudes must be positive factors, got {args.amplitudes!r}")
    if not (0.0 < args.threshold < math.inf):
        raise UsageError(f"--threshold must be a positive fraction such as 0.1, got {args.threshold:g}")
    out_dir = Path(args.output) if args.output else None
    if out_dir is not None:
        from jsblin._io import check_output_dir

        check_output_dir(out_dir, ("response.csv", "response.png", "response.svg", "envelope.csv"))

    from jsblin.response import (format_envelope, format_mismatch, parse_input_spec, run_mismatch, run_responses,
                                 thrust_per_control_unit, validity_envelope)

    session, trim_point, model = _load_model(args)
    states = _shown_states(args, model)
    step = _step(args, session, model, args.dt)
    flown = getattr(session, "dt_s", step.dt_s)
    if flown != step.dt_s:  # the session was loaded for another step: check the one it flies
        step = _step(args, session, model, flown)
    check_timing(args.duration, step.dt_s)
    newton = thrust_per_control_unit(model)
    specs = [parse_input_spec(text, session.controls, newton_per_unit=newton) for text in args.inputs]
    with progress(args, f"response {args.aircraft}") as bar:
        runs = run_responses(session, trim_point, model, specs, args.duration, step.dt_s, scales=scales,
                             method=args.method, input_rate_kind=args.input_rate, reference=args.reference,
                             progress=lambda k, n, factor: bar.update(k, n, f"amplitude x{factor:g}"))
    if not step.ok:  # after the runs, which refuse a bad input first
        note(args, f"jsblin response: warning: {step.message}")
    about = "JSBSim's run without input" if args.reference == "unforced" else "the trim state"
    if not args.json:
        for factor, run in runs.items():
            label = f", amplitude x{factor:g}" if scales else ""
            print(f"mismatch of the linear model ({run.method}) against JSBSim over {args.duration:g} s{label}, "
                  f"about {about}; {step.message}:")
            print(format_mismatch(run, run_mismatch(run), states))
            print()
    env = validity_envelope(runs, threshold=args.threshold, states=states) if scales else None
    if args.json:
        print_json(_document(runs, states, step, env, scaled=scales is not None))
    elif env is not None:
        print(f"validity envelope: normalized RMS mismatch by amplitude factor "
              f"(threshold {100 * args.threshold:g} %):")
        print(format_envelope(env))

    if out_dir is None:
        return 0
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsblin._io import all_or_nothing, make_output_dir, write_text_atomic
    from jsblin.plots._response import plot_envelope, plot_response

    make_output_dir(out_dir)
    written: list[Path] = []
    with all_or_nothing():  # every file or none
        for factor, run in runs.items():
            stem = "response" if not scales else f"response_x{factor:g}"
            written.append(write_text_atomic(out_dir / f"{stem}.csv", run.to_csv()))
            # without --states the figure shows the states that move; the table above has them all
            fig = plot_response(run, states=states if args.states else None)["legend"][0].figure
            written += _save_figure(fig, out_dir, stem)
            plt.close(fig)
        if env is not None:
            written.append(write_text_atomic(out_dir / "envelope.csv", env.to_csv()))
            fig, ax = plt.subplots(figsize=(7.0, 4.6))
            plot_envelope(env, ax=ax)
            written += _save_figure(fig, out_dir, "envelope")
            plt.close(fig)
    report_written(args, written)
    return 0


def _document(runs: dict, states: tuple[str, ...], step: Any, env: Any, *, scaled: bool) -> dict:
    """``response --json``: the step flown (:meth:`StepChoice.to_dict`), per run its
    :meth:`ResponseRun.to_dict` without the time histories (they are ``response.csv``), its
    amplitude factor and its :class:`Mismatch` per state shown, and the :class:`Envelope`."""
    from jsblin.response import run_mismatch

    docs = []
    for factor, run in runs.items():
        doc = {k: v for k, v in run.to_dict().items() if k != "columns"}
        doc["amplitude_factor"] = factor if scaled else 1.0
        doc["mismatch"] = [m.to_dict() for m in run_mismatch(run) if m.state in states]
        docs.append(doc)
    return {"step": step.to_dict(), "states": list(states), "runs": docs,
            "envelope": None if env is None else env.to_dict()}
