"""``jsblin sweep AIRCRAFT ... -o DIR``: trim and linearize many points, resumably."""

from __future__ import annotations

import argparse
import os
import sys

from jsblin.cli._common import (add_linearize_flags, add_output_flags, add_steady_flags, print_json, progress,
                                report_written)

__all__ = ["add_parser"]


def add_parser(sub) -> None:
    p = sub.add_parser(
        "sweep", help="trim and linearize many points (conditions, c.g., weights, grids) in parallel",
        description="Trim and linearize every point of a sweep on a local process pool (default) or a Dask "
                    "cluster, writing DIR/<point>/linear_model.json (with its modes) or, for a point that cannot "
                    "be trimmed, DIR/<point>/failure.json with the reason; then DIR/summary.csv, DIR/summary.txt "
                    "and a figure of the modes across the envelope (DIR/modes.png). Rerunning the same command "
                    "after an interruption computes only the points not yet done.",
        epilog="Points: --conditions all|I,II,... [--cg fwd,aft,0.25] [--weight-kg W1,W2] for an aircraft with a "
               "jsblin folder; --altitude-ft GRID (--mach GRID | --vc-kts GRID) for any JSBSim aircraft (stock mass); "
               "both together fly each condition's configuration over the grid. A GRID is numbers and "
               "START:STOP:STEP ranges (both ends included), comma-separated: 0:40000:5000 or 0.3,0.5:0.8:0.1.")
    p.add_argument("aircraft", metavar="AIRCRAFT", help="aircraft name (a jsblin folder or a JSBSim model)")
    g = p.add_argument_group("points")
    g.add_argument("--conditions", metavar="all|ID,...", help="named conditions (all, or a comma-separated list)")
    g.add_argument("--cg", metavar="LIST", help="with --conditions: c.g. positions fwd, aft or MAC fractions "
                                                "(default fwd)")
    g.add_argument("--weight-kg", metavar="LIST", help="with --conditions: weights replacing the table's, kg "
                                                       "(inertias scaled by the weight ratio)")
    g.add_argument("--altitude-ft", metavar="GRID", help="pressure altitudes, ft")
    g.add_argument("--mach", metavar="GRID", help="Mach numbers")
    g.add_argument("--vc-kts", metavar="GRID", help="calibrated airspeeds, kt")
    g.add_argument("--gamma-deg", type=float, metavar="G", help="flight-path angle for grid points, deg (default 0)")
    g.add_argument("--hold", choices=("mach", "vc"), default="mach",
                   help="for --conditions: which of the table's Mach and airspeed to hold (default mach)")
    g.add_argument("--points", default="5", metavar="LIST", help="Lagrange formulas among 3,5,7 (default 5)")
    add_steady_flags(p)
    m = p.add_argument_group("model")
    m.add_argument("--axes", choices=("body", "stability", "wind"), default="body", help="axes (default body)")
    m.add_argument("--step-scale", type=float, default=1.0, metavar="K",
                   help="multiply every Appendix B perturbation by K (default 1)")
    add_linearize_flags(m)
    m.add_argument("--fcs", choices=("on", "off"), help="off: bare airframe; on: as JSBSim flies it "
                                                        "(default: the aircraft's own)")
    m.add_argument("--root", metavar="DIR", help="a JSBSim root directory holding aircraft/AIRCRAFT/")
    m.add_argument("--strict", action="store_true",
                   help="fail a point instead of trimming the steady descent at the thrust limit")
    r = p.add_argument_group("running")
    r.add_argument("-o", "--output", metavar="DIR", required=True, help="directory for the results (created)")
    r.add_argument("--workers", type=int, metavar="N",
                   help=f"local worker processes (default: the core count, {os.cpu_count()}); 0: in this process")
    r.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this Dask scheduler instead (needs jsblin[dask]; workers need jsblin installed "
                        "and one thread each: dask worker --nthreads 1)")
    r.add_argument("--retry-failed", action="store_true", help="compute again the points recorded as failed")
    r.add_argument("--no-figure", action="store_true", help="do not draw DIR/modes.png")
    add_output_flags(r, "print the summary (totals, executor, every point's result) as JSON",
                     quiet_help="on stdout only the totals, not the table of points")
    r.add_argument("--progress", action="store_true",
                   help="show the progress bar even when stderr is not a terminal (it then holds carriage returns)")
    p.set_defaults(func=_run)


def _points_list(text: str) -> list[int]:
    from jsblin.errors import UsageError

    try:
        values = [int(x) for x in text.split(",")]
    except ValueError:
        raise UsageError(f"--points takes a comma-separated list of 3, 5, 7; got {text!r}") from None
    return values


def _fmt_s(seconds: float | None) -> str:
    if seconds is None or seconds != seconds:
        return "--:--"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    return f"{h}:{rem // 60:02d}:{rem % 60:02d}" if h else f"{rem // 60}:{rem % 60:02d}"


def _stack_paths(out: str) -> list[str]:
    """The stacked models' files, when the sweep wrote them (jsblin.schedule)."""
    from jsblin.schedule import STACK_MAT, STACK_NPZ

    return [os.path.join(out, f) for f in (STACK_NPZ, STACK_MAT) if os.path.isfile(os.path.join(out, f))]


def _run(args: argparse.Namespace) -> int:
    from jsblin.cli._common import steady_from_args
    from jsblin.errors import UsageError
    from jsblin.sweep import (FIGURE_FILE, SUMMARY_CSV, SUMMARY_TXT, build_points, format_summary, parse_grid,
                              run_sweep)

    if args.scheduler is not None and args.workers is not None:
        raise UsageError("--workers sizes the local pool; with --scheduler the Dask cluster has its own workers")
    if args.workers is not None and args.workers < 0:
        raise UsageError(f"--workers must be 0 or more, got {args.workers}")
    alts = None if args.altitude_ft is None else parse_grid(args.altitude_ft, "--altitude-ft")
    machs = None if args.mach is None else parse_grid(args.mach, "--mach")
    vcs = None if args.vc_kts is None else parse_grid(args.vc_kts, "--vc-kts")
    weights = None if args.weight_kg is None else parse_grid(args.weight_kg, "--weight-kg")
    cgs = None if args.cg is None else [c.strip() for c in args.cg.split(",")]
    points = build_points(args.aircraft, conditions=args.conditions, cgs=cgs, weights_kg=weights, altitudes_ft=alts,
                          machs=machs, vcs_kt=vcs, gamma_deg=args.gamma_deg, hold=args.hold,
                          points=_points_list(args.points), axes=args.axes, step_scale=args.step_scale, fcs=args.fcs,
                          root=args.root, strict=args.strict, steps=args.steps, with_states=args.with_states,
                          steady=steady_from_args(args))
    bar = progress(args, f"sweep {args.aircraft}", force=args.progress)

    def step(state) -> None:
        left = 0.0 if state.done >= state.total else state.remaining_s
        bar.update(state.done, state.total, f"done, {state.failed} failed, {_fmt_s(left)} left")

    try:
        with bar:
            summary = run_sweep(points, args.output, workers=args.workers, scheduler=args.scheduler,
                                retry_failed=args.retry_failed, progress=step)
    except KeyboardInterrupt:
        print(f"jsblin sweep: interrupted; the points done so far are in {args.output} (summary.txt lists the "
              "rest): rerun the same command to compute them", file=sys.stderr)
        return 130
    if args.json:
        print_json(summary.to_dict())
    else:
        print(format_summary(summary, table=not args.quiet))
    written = [os.path.join(args.output, SUMMARY_CSV), os.path.join(args.output, SUMMARY_TXT)]
    if not args.no_figure and summary.ok:
        from jsblin._io import write_atomic
        from jsblin.plots import plot_sweep_modes

        artists = plot_sweep_modes(summary)
        fig = artists["figure"]
        path = os.path.join(args.output, FIGURE_FILE)
        write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=120))
        import matplotlib.pyplot as plt

        plt.close(fig)
        written.append(path)
    report_written(args, written + _stack_paths(args.output))
    return 0 if summary.failed == 0 and summary.missing == 0 else 1
