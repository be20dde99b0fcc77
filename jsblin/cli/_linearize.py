"""``jsblin trim-and-linearize AIRCRAFT CONDITION-FLAGS``: the project's main job."""

from __future__ import annotations

import argparse
import os

from jsblin._text import format_matrix
from jsblin.cli._common import (add_condition_flags, add_linearize_flags, add_output_dir, add_output_flags,
                                add_verbose_flag, format_table, note, print_json, progress, report_written)

_FORMATS = ("json", "npz", "mat")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "trim-and-linearize", help="trim, then the 9-state A and B by JACMAT (more states with --with)",
        description="Trim steady flight, then the body-axis A (9x9) and B (9 x controls) by the Lagrange "
                    "3/5/7-point formulas of NASA TM-78710 with Appendix B perturbation sizes; every entry "
                    "carries an error estimate (the spread between two formulas) and entries whose estimate "
                    "passes 1 % of their size are named in a warning.")
    add_condition_flags(p)
    add_verbose_flag(p)
    p.add_argument("--points", type=int, choices=(3, 5, 7), default=5, help="Lagrange formula (default 5)")
    p.add_argument("--axes", choices=("body", "stability", "wind"), default="body",
                   help="axes of the model (default body)")
    p.add_argument("--step-scale", type=float, default=1.0, metavar="K",
                   help="multiply every Appendix B perturbation by K (default 1)")
    add_linearize_flags(p)
    add_output_dir(p)
    p.add_argument("--format", default="json", metavar="LIST",
                   help="with -o: comma-separated formats among json,npz,mat (default json)")
    add_output_flags(p, "print the linear_model.json document on stdout (and nothing else)")
    p.add_argument("--outputs", metavar="LIST",
                   help="outputs of C and D, a comma list among the states and alpha, beta, gamma, vt (V), nz, ny, "
                        "h_dot (and nz_p, ny_p with --nz-at); default all")
    p.add_argument("--nz-at", metavar="X,Y,Z",
                   help="a point, m from the c.g. in body axes (x forward, y right, z down), whose load factors "
                        "are the outputs nz_p and ny_p")
    p.add_argument("--split", action="store_true",
                   help="also print the longitudinal and lateral blocks (A, B, C, D of each, with their inputs)")
    p.add_argument("--linearity", action="store_true",
                   help="also linearize with the 3-, 5- and 7-point formulas and report the spread of each "
                        "mode's damping and frequency (TM-78710 p. 9); spreads over 5 %% are flagged")
    p.add_argument("--validate", action="store_true",
                   help="also fly small inputs on every axis in JSBSim and in the body-axis model (as `jsblin "
                        "validate`), print the mismatch table and put it in the document under \"validation\"")
    p.set_defaults(func=_run)


def _formats(text: str) -> list[str]:
    from jsblin.errors import UsageError

    asked = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in asked if f not in _FORMATS]
    if bad or not asked:
        raise UsageError(f"--format takes a comma-separated list of {', '.join(_FORMATS)}; got {text!r}")
    return asked


def write_s_plane(table, path: str):
    """Write the s-plane map of ``table`` (:func:`jsblin.plots.plot_modes`) to ``path`` atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsblin._io import write_atomic
    from jsblin.plots import plot_modes

    fig = plot_modes(table)["legend"][0].figure
    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=110))
    finally:
        plt.close(fig)


def _run(args: argparse.Namespace) -> int:
    from jsblin.cli._common import load_trimmed
    from jsblin.trim import format_trim
    from jsblin.errors import UsageError
    from jsblin.linearize import linearize

    from jsblin.perturbation import check_step_scale

    formats = _formats(args.format)
    if args.output is None and args.format != "json":
        raise UsageError("--format needs -o DIR")
    check_step_scale(args.step_scale)  # before the trim, which takes seconds
    from jsblin.extra_states import state_names
    from jsblin.outputs import parse_outputs, parse_point, resolve_outputs

    outputs = None if args.outputs is None else parse_outputs(args.outputs)
    nz_at = None if args.nz_at is None else parse_point(args.nz_at)
    resolve_outputs(state_names(args.with_states), outputs, nz_at)  # a bad name fails before the trim
    if args.output is not None:
        from jsblin._io import check_output_dir

        check_output_dir(args.output, [f"linear_model.{fmt}" for fmt in formats] + ["s_plane.png"])  # before the trim
    session, tp = load_trimmed(args)
    model = linearize(session, tp, points=args.points, step_scale=args.step_scale, axes=args.axes,
                      steps=args.steps, outputs=outputs, nz_at_m=nz_at)
    from jsblin.linearize import analyze_model
    from jsblin.modes import format_mode_table

    analysis = analyze_model(model, tp.condition)
    if args.linearity:
        from dataclasses import replace

        from jsblin.linearity import linearity_at

        analysis = replace(analysis, linearity=linearity_at(session, tp, step_scale=args.step_scale, axes=args.axes,
                                                           known={args.points: analysis.modes}, steps=args.steps))
    table, fq, warnings, report = analysis.modes, analysis.qualities, analysis.warnings, analysis.linearity
    extra = analysis.to_dict()
    validation = None
    if args.validate:
        from jsblin.validate import validate, validation_session

        body = model if model.axes == "body" else linearize(session, tp, points=args.points,
                                                             step_scale=args.step_scale, axes="body",
                                                             steps=args.steps)
        flight, flight_tp, step = validation_session(session, tp, body, strict=args.strict)
        with progress(args, f"validate {args.aircraft}") as bar:
            validation = validate(flight, flight_tp, body, step=step,
                                  progress=lambda k, n, axis: bar.update(k, n, f"flying the {axis}"))
        extra["validation"] = validation.to_dict()
    if args.json:
        print_json(model.to_dict(extra))
    else:
        print(format_trim(tp))
        print()
        rows = [f"{s}_dot" for s in model.states]
        print(f"linear model: {model.axes} axes, {model.points}-point Lagrange formula (TM-78710 Eq. "
              f"{ {3: 8, 5: 9, 7: 10}[model.points] }), Appendix B steps x {args.step_scale:g}"
              + (" (adaptive where the model is not smooth)" if args.steps == "adaptive" else ""))
        print("states: " + ", ".join(f"{s} [{u}]" for s, u in zip(model.states, model.state_units)))
        print("inputs: " + ", ".join(f"{s} [{u}]" for s, u in zip(model.inputs, model.input_units)))
        units = dict(zip(model.states + model.inputs, model.state_units + model.input_units))
        print("steps:  " + ", ".join(f"{n} {v:.4g} {units.get(n, '')}".rstrip() for n, v in model.steps.items()))
        print()
        print(format_matrix("A", model.A, rows, model.states))
        print()
        print(format_matrix("B", model.B, rows, model.inputs))
        print()
        extra_rows = [k for k, o in enumerate(model.outputs) if o not in model.states]
        if extra_rows:
            names = [model.outputs[k] for k in extra_rows]
            print("outputs: " + ", ".join(f"{o} [{u}]" for o, u in zip(model.outputs, model.output_units)))
            print(format_matrix("C", model.C[extra_rows], names, model.states))
            print()
            print(format_matrix("D", model.D[extra_rows], names, model.inputs))
            print()
        if args.split:
            for block in (model.longitudinal(), model.lateral()):
                print(f"{block.provenance['submodel']['axis']} block:")
                print(block)
                print()
        print("modes:")
        print(format_mode_table(table))
        print()
        print(f"flying qualities (MIL-F-8785C, Class III, category {fq.category}: {analysis.category_reason}):")
        print(format_table(["mode", "criterion", "value", "unit", "level", "limits (level 1 / 2 / 3)", "paragraph"],
                           [[c.mode, c.criterion, "-" if c.value is None else f"{c.value:.4g}", c.unit,
                             "none" if c.level is None else str(c.level), c.limits, c.paragraph]
                            for c in fq.checks], "llrlrll"))
        if report is not None:
            from jsblin.linearity import format_linearity

            print()
            print("linearity (TM-78710 p. 9): the same trim linearized with the 3-, 5- and 7-point formulas")
            print(format_linearity(report), end="")
        if validation is not None:
            print()
            print(validation)
    for w in warnings:
        note(args, f"warning: {w} (the linear model is not exact there: TM-78710 p. 9)")
    if args.output is not None:
        from jsblin._io import all_or_nothing, make_output_dir
        from jsblin.linear import save_json, save_mat, save_npz

        make_output_dir(args.output)
        written = []
        with all_or_nothing():  # every format or none
            for fmt in formats:
                path = os.path.join(args.output, f"linear_model.{fmt}")
                {"json": lambda p: save_json(model, p, extra), "npz": lambda p: save_npz(model, p),
                 "mat": lambda p: save_mat(model, p)}[fmt](path)
                written.append(path)
            written.append(str(write_s_plane(table, os.path.join(args.output, "s_plane.png"))))
        report_written(args, written)
    return 0
