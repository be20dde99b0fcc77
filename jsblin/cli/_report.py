"""``jsblin report AIRCRAFT CONDITION-FLAGS -o DIR``: one self-contained report.html."""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import Any

from jsblin.cli._common import (add_condition_flags, add_linearize_flags, add_output_flags, note, print_json, progress,
                                report_written)

__all__ = ["add_parser"]


def add_parser(subparsers: Any) -> None:
    """Register ``jsblin report``."""
    p = subparsers.add_parser(
        "report", help="one self-contained report.html: condition, trim, A and B, modes, s-plane, validation",
        description="Trim, linearize (body axes), name the modes and rate them by MIL-F-8785C, fly small inputs "
                    "on every control axis in JSBSim and in the linear model (as `jsblin validate`), and write "
                    "DIR/report.html: one page with every figure embedded (no network, printable) holding the "
                    "condition asked and achieved and where it departs, the trim, A and B with their error "
                    "warnings, the mode table with its levels, the s-plane map, the linear-against-nonlinear "
                    "overlays with their mismatch, and the provenance.",
        epilog="Exit status 0 whatever the validation's verdict; 1 when the trim fails, 2 for bad flags.")
    add_condition_flags(p)
    p.add_argument("--points", type=int, choices=(3, 5, 7), default=5, help="Lagrange formula (default 5)")
    p.add_argument("--duration", type=float, default=15.0, metavar="S",
                   help="length of every validation run, s (default 15)")
    p.add_argument("--no-validate", dest="validate", action="store_false",
                   help="leave out the flights in JSBSim (the overlays section says so)")
    add_linearize_flags(p)
    p.add_argument("-o", "--output", metavar="DIR", required=True, help="directory to write report.html into (created)")
    add_output_flags(p, "print the report's data on stdout (linear_model.json's document with the validation's)")
    p.set_defaults(func=_run)


def _command_line() -> str:
    """The process's command line when it is this command (``jsblin report ...``); '' when the
    command was called in-process by other code, whose own arguments would mislead."""
    argv = sys.argv[1:]
    return "jsblin " + " ".join(shlex.quote(a) for a in argv) if argv[:1] == ["report"] else ""


def _run(args: argparse.Namespace) -> int:
    from jsblin._io import check_output_dir, make_output_dir
    from jsblin.validate import check_duration

    if args.validate:
        check_duration(args.duration)  # more than 2 s, at most validate's bound, before the trim
    out_dir = check_output_dir(args.output, ["report.html"])
    import matplotlib

    matplotlib.use("Agg")
    from jsblin._io import write_text_atomic
    from jsblin.cli._common import load_trimmed
    from jsblin.report import build_report, render_html

    session, trim_point = load_trimmed(args)
    with progress(args, f"report {args.aircraft}") as bar:
        report = build_report(session, trim_point, points=args.points, steps=args.steps, validate=args.validate,
                              duration_s=args.duration, strict=args.strict,
                              command=_command_line(),
                              progress=lambda k, n, axis: bar.update(k, n, f"flying the {axis}"))
    text = render_html(report)  # before the directory: a failure leaves nothing behind
    make_output_dir(out_dir)
    path = write_text_atomic(out_dir / "report.html", text)
    for w in report.document.get("error_warnings") or []:
        note(args, f"warning: {w} (the linear model is not exact there: TM-78710 p. 9)")
    if args.json:
        print_json(report.to_dict())
    else:
        verdict = report.validation.verdict if report.validation is not None else "not flown"
        print(f"report of {report.document['aircraft']}: {len(report.document['modes'])} modes, "
              f"{len(report.document.get('error_warnings') or [])} error warnings, validation {verdict}")
    report_written(args, [path])
    return 0
