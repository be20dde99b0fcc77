"""``jsblin stability-map AIRCRAFT CONDITION-FLAGS --params Cnb,Clb``: maps of a trimmed JSBSim aircraft.

The part of the ``stability-map`` command for an aircraft that JSBSim flies (the 737, or
any JSBSim model with explicit condition flags): parse the options, call
:func:`jsblin.aircraft_map.aircraft_stability_map` (trim, linearize, measure, trace,
check, re-fly), print its summary, and write ``DIR/stability_map.json``
(:meth:`~jsblin.aircraft_map.AircraftStabilityMap.to_dict`) and the figures
(:func:`jsblin.plots._stability_aircraft.save_aircraft_map_figures`).

The command's parser and its resolver for aircraft names are
:mod:`jsblin.cli._stability`'s: it registers :func:`add_arguments` on ``stability-map``
and hands a name that is not a lateral data set to :func:`run`.
"""

from __future__ import annotations

import argparse
import math

__all__ = ["add_arguments", "run"]

_DEFAULT_LINES = "lambda,damping,frequency"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options a JSBSim aircraft adds to ``stability-map`` (the parser has AIRCRAFT).

    CONDITION-FLAGS (``--condition ID [--cg ...]`` or ``--altitude-ft H (--mach M |
    --vc-kts V) [--gamma-deg G]``, ``--hold``, ``--strict``), ``--root``, ``--fcs``, as
    :func:`jsblin.cli._common.add_condition_flags` registers them for the other commands,
    plus ``--verify N`` and ``--points``, and ``--with`` as every command that linearizes
    (the lateral map takes no extra state: see :func:`run`).
    """
    from jsblin.cli._common import add_condition_flags, add_linearize_flags

    add_condition_flags(parser, positional=False)
    g = parser.add_argument_group("stability map of a JSBSim aircraft")
    g.add_argument("--verify", type=int, default=None, metavar="N",
                   help="re-trim and re-linearize the patched aircraft at N points of the traced boundary "
                        "and report the largest real part of its lateral roots there (default 5; 0: skip)")
    g.add_argument("--points", type=int, choices=(3, 5, 7), default=5,
                   help="Lagrange formula of the linearizations and the derivative measurement (default 5)")
    add_linearize_flags(g)


def run(args: argparse.Namespace) -> int:
    """``stability-map`` for a JSBSim aircraft.

    Parameters
    ----------
    args : argparse.Namespace
        ``aircraft``, ``params``, ``limits``, ``lines``, ``tolerance``, ``output``, the
        CONDITION-FLAGS, ``verify`` and ``points``.
    """
    from jsblin._io import all_or_nothing, check_output_dir, make_output_dir, write_json_atomic
    from jsblin.aircraft_map import aircraft_stability_map
    from jsblin.cli._common import parse_float_list, print_json, progress, report_written, session_from_args
    from jsblin.cli._stability import parse_lines, parse_params
    from jsblin.derivatives import increment_patch

    params = parse_params(args.params)
    limits = parse_float_list(args.limits, "--limits", 4) if getattr(args, "limits", None) else None
    out = None if args.output is None else check_output_dir(args.output, ("stability_map.json",))
    session = session_from_args(args, increment_patch())
    with progress(args, f"stability-map {args.aircraft}") as bar:
        result = aircraft_stability_map(session, params=params, limits=limits,
                                        lines=parse_lines(_DEFAULT_LINES if args.lines is None else args.lines),
                                        tolerance=getattr(args, "tolerance", None),
                                        verify=5 if args.verify is None else args.verify,
                                        points=args.points, strict=args.strict, steps=args.steps,
                                        progress=bar.update)
    if args.json:
        print_json(result.to_dict())
    else:
        print(_summary(result))
    if out is not None:
        from jsblin.plots._stability_aircraft import save_aircraft_map_figures

        make_output_dir(out)
        cond = result.trim.condition
        title = (f"{result.aircraft}{(' condition ' + cond.condition_id) if cond.condition_id else ''} "
                 f"({cond.description or 'explicit condition'}), fcs {result.fcs}: measured derivatives, "
                 f"body axes about the c.g.")
        with all_or_nothing():  # the figures and the document, or none
            written = save_aircraft_map_figures(result.map, out, exact=result.exact,
                                                verification=result.verification, title=title)
            written.append(write_json_atomic(out / "stability_map.json", result.to_dict()))
        report_written(args, written)
    return 0


def _summary(result) -> str:
    from jsblin._text import format_table

    tp, problem, smap, margin = result.trim, result.problem, result.map, result.margin
    exact, verification = result.exact, result.verification
    x, y = smap.names
    d = problem.derivatives
    lines = [f"{result.aircraft}: {tp.condition.description or 'explicit condition'} "
             f"(fcs {result.fcs}, trim {tp.how}); measured derivatives, body axes about the c.g., per rad:",
             "  " + "  ".join(f"{n} {d.values[n]:+.4f}" for n in d.values)]
    lines.append(f"map {x}-{y} over {list(smap.limits)}: {'closed' if smap.closed else 'NOT closed'}, "
                 f"{smap.solves} solves; base point ({smap.base_point[0]:+.4f}, {smap.base_point[1]:+.4f}) "
                 f"{'stable' if smap.base_stable else 'UNSTABLE'}")
    rows = [[s.mode or s.crossing, len(s.points), f"({s.points[0][0]:+.4f}, {s.points[0][1]:+.4f})",
             f"({s.points[-1][0]:+.4f}, {s.points[-1][1]:+.4f})"] for s in smap.boundary]
    lines.append(format_table(["boundary", "points", "from", "to"], rows, "lrll"))
    along = ", ".join(f"{n} {v:+.4f}" for n, v in margin.along_axes.items() if v is not None)
    lines.append(f"base point to boundary: {margin.distance:.4f} per rad (nearest: {margin.mode} at "
                 f"({margin.nearest_point[0]:+.4f}, {margin.nearest_point[1]:+.4f})); one parameter alone: {along}")
    lines.append(f"exact check (Routh-Hurwitz): max distance of traced points {exact.max_distance:.1e} per rad "
                 f"({exact.max_scaled_distance / smap.zone:.2f} zone), largest uncovered stretch "
                 f"{exact.coverage_gap:.1e}")
    if verification is not None:
        def e(v: float) -> str:
            return "nan" if math.isnan(v) else f"{v:+.1e}"

        vrows = [[f"({p.traced_point[0]:+.4f}, {p.traced_point[1]:+.4f})", p.crossing, e(p.traced_max_real_part),
                  f"{e(p.projection_offset)} ({p.projection_scaled / verification.zone:.2f})"
                  + ("" if p.projection_converged else " !"),
                  e(p.max_real_part), e(p.model_offset),
                  f"{e(p.crossing_offset)} ({p.crossing_scaled / verification.zone:.2f})"
                  + ("" if p.offset_converged else " !")] for p in verification.points]
        lines.append(f"verification in the patched nonlinear model ({verification.relinearizations} re-trims and "
                     "re-linearizations): each traced point projected onto the affine model's boundary along its "
                     "normal, re-flown there; offsets per rad (in zones)")
        lines.append(format_table([f"traced ({x}, {y})", "crossing", "affine max Re", "projection",
                                   "re-flown max Re, 1/s", "model offset", "crossing offset"], vrows, "llrrrrr"))
        for k, p in enumerate(verification.points):
            if not (p.projection_converged and p.offset_converged):
                lines.append(f"  ! point {k + 1}: projection {p.projection_note}; crossing {p.offset_note}")
    return "\n".join(lines)
