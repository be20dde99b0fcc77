"""``jsblin validate AIRCRAFT CONDITION-FLAGS``: how far the linear model follows JSBSim."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from jsblin.cli._common import (add_condition_flags, add_linearize_flags, add_output_dir, add_output_flags,
                                print_json, progress, report_written)
from jsblin.errors import UsageError

__all__ = ["add_parser", "write_validation"]


def add_parser(subparsers: Any) -> None:
    """Register ``jsblin validate``."""
    p = subparsers.add_parser(
        "validate", help="fly small inputs on every axis in JSBSim and in the linear model, and judge",
        description="Trim, linearize (body axes, 5-point), then fly from the trim a small doublet on each "
                    "control surface (elevator, aileron, rudder) and a throttle step in JSBSim and in the "
                    "linear model; print the normalized RMS mismatch per axis and state, and a verdict per "
                    "axis and overall with the reason when it fails. Bounds: 2 % on q and theta (elevator), "
                    "p and phi (aileron), r and phi (rudder); 5 % on u and theta (throttle). JSBSim flies at "
                    "the step whose own integration error, predicted on the linear model, is a tenth of "
                    "the bound (JSBSim's 1/120 s halved as needed, at most 65536 steps a run).",
        epilog="outputs with -o DIR: validation.json, validation.csv (mismatch per axis and state), "
               "validation.png (one panel per axis). Exit status 0 whatever the verdict; 1 when the "
               "trim fails, 2 for bad flags.")
    add_condition_flags(p)
    p.add_argument("--duration", type=float, default=15.0, metavar="S",
                   help="length of every run, s (default 15)")
    add_linearize_flags(p)
    add_output_dir(p)
    add_output_flags(p, "print validation.json on stdout instead of the table")
    p.set_defaults(func=_run)


def write_validation(validation: Any, out_dir: Path) -> list[Path]:
    """Write ``validation.json``, ``validation.csv`` and ``validation.png`` into ``out_dir`` (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsblin._io import all_or_nothing, make_output_dir, write_atomic, write_json_atomic, write_text_atomic
    from jsblin.plots import plot_validation

    make_output_dir(out_dir)
    fig = plot_validation(validation)["title"][0].figure
    try:
        with all_or_nothing():  # the three files or none
            written = [write_json_atomic(out_dir / "validation.json", validation.to_dict()),
                       write_text_atomic(out_dir / "validation.csv", validation.csv()),
                       write_atomic(out_dir / "validation.png", lambda tmp: fig.savefig(tmp, dpi=110))]
    finally:
        plt.close(fig)
    return written


def _run(args: argparse.Namespace) -> int:
    from jsblin.validate import DURATION_S

    if not (math.isfinite(args.duration) and args.duration > 2.0):
        raise UsageError(f"--duration must be more than 2 s (the inputs begin at 1 s), got {args.duration:g}")
    from jsblin.validate import check_duration

    check_duration(args.duration)  # and at most validate.MAX_DURATION_S, before the trim
    out_dir = Path(args.output) if args.output else None
    if out_dir is not None:
        from jsblin._io import check_output_dir

        check_output_dir(out_dir, ("validation.json", "validation.csv", "validation.png"))

    from jsblin.cli._common import load_trimmed
    from jsblin.linearize import linearize
    from jsblin.validate import validate, validation_session

    duration_s = args.duration if args.duration else DURATION_S
    session, trim_point = load_trimmed(args)
    model = linearize(session, trim_point, steps=args.steps)
    # The step of the flights follows from the model (jsblin.timestep); JSBSim is loaded again at it.
    session, trim_point, step = validation_session(session, trim_point, model, duration_s=duration_s,
                                                   strict=args.strict)
    with progress(args, f"validate {args.aircraft}") as bar:
        result = validate(session, trim_point, model, duration_s=duration_s, step=step,
                          progress=lambda k, n, axis: bar.update(k, n, f"flying the {axis}"))
    if args.json:
        print_json(result.to_dict())
    else:
        print(result)
    if out_dir is not None:
        written = write_validation(result, out_dir)
        report_written(args, written)
    return 0
