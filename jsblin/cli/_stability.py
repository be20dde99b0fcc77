"""``jsblin root-locus AIRCRAFT --param NAME`` and ``jsblin stability-map AIRCRAFT --params X,Y``.

The modified root locus and the stability-region map of AEDC-TR-75 for an aircraft's
characteristic equation: for a lateral data set (``twinjet-fighter``) through
:func:`jsblin.aircraft_map.dataset_stability_map` and :func:`~jsblin.aircraft_map.dataset_root_locus`,
for a JSBSim aircraft through :mod:`jsblin.cli._stability_aircraft`.

``-o DIR`` writes ``root_locus.json`` / ``stability_map.json`` and the figures (PNG and
SVG) atomically; nothing is written when the work fails. Without ``-o`` only the
summary is printed.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

from jsblin.cli._common import add_output_dir, add_output_flags, parse_float_list, print_json, report_written
from jsblin.errors import UsageError

__all__ = ["add_parser"]

# "-0.6,0.3" and "-0.3,0.3,-0.3,0.3": a leading negative number and more after commas
_NEGATIVE_LIST = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(,[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)*$")


def add_parser(subparsers: Any) -> None:
    """Register ``root-locus`` and ``stability-map``."""
    loc = subparsers.add_parser(
        "root-locus", help="modified root locus of one design parameter (AEDC-TR-75 Sec. 3)",
        description="Move the roots of the aircraft's characteristic equation with one design parameter by "
                    "the tangent vectors of AEDC-TR-75 Eq. 20-21 (error estimates Eq. 29-30, re-solving and "
                    "step doubling/halving), from the base point to the ends of --range or, without it, to "
                    "the zeros of Eq. 24; report the first crossing into instability.")
    loc.add_argument("aircraft", metavar="AIRCRAFT", help="aircraft data set (e.g. twinjet-fighter)")
    loc.add_argument("--param", required=True, metavar="NAME", help="the design parameter (e.g. Clb)")
    loc.add_argument("--range", dest="value_range", metavar="A,B",
                     help="absolute values A < B around the base value (default: run to the zeros)")
    loc.add_argument("--step", type=float, metavar="DX", help="initial step of the parameter")
    loc.add_argument("--tolerance", type=float, metavar="TOL", help="error tolerance, 1/s")
    add_output_dir(loc)
    add_output_flags(loc, "print root_locus.json on stdout instead of the summary")
    loc.set_defaults(func=_run_locus)
    _allow_negative_lists(loc)

    smap = subparsers.add_parser(
        "stability-map", help="stability-region map in the plane of two design parameters (AEDC-TR-75 Sec. 4-5)",
        description="Trace the boundary of the region where every root has a negative real part, with the "
                    "tangent vector of the zero-real-part root (AEDC-TR-75 Eq. 56-61), keeping the stable "
                    "region on the right, within the limit rectangle; check it against the exact "
                    "Routh-Hurwitz region.")
    smap.add_argument("aircraft", metavar="AIRCRAFT", help="aircraft data set (e.g. twinjet-fighter)")
    smap.add_argument("--params", required=True, metavar="X,Y", help="abscissa and ordinate parameters (e.g. Cnb,Clb)")
    smap.add_argument("--limits", metavar="XMIN,XMAX,YMIN,YMAX",
                      help="the limit rectangle, absolute values (default: +-max(0.3, 1.5 |base|) per parameter)")
    smap.add_argument("--lines", metavar="KINDS",
                      help="lines inside the region, comma-separated: damping, frequency, lambda; or none")
    smap.add_argument("--tolerance", type=float, metavar="TOL", help="error tolerance, 1/s")
    add_output_dir(smap)
    add_output_flags(smap, "print stability_map.json on stdout instead of the summary")
    from jsblin.cli._stability_aircraft import add_arguments

    add_arguments(smap)
    smap.set_defaults(func=_run_map)
    _allow_negative_lists(smap)


def _allow_negative_lists(parser: argparse.ArgumentParser) -> None:
    # argparse takes "-0.6,0.3" for an option; lists of numbers are values here
    parser._negative_number_matcher = _NEGATIVE_LIST  # noqa: SLF001


def _output_dir(args: argparse.Namespace) -> Path | None:
    if args.output is None:
        return None
    from jsblin._io import check_output_dir

    return check_output_dir(args.output)


# -- commands ----------------------------------------------------------------------------

def _run_locus(args: argparse.Namespace) -> int:
    from jsblin._io import all_or_nothing, make_output_dir, write_json_atomic
    from jsblin.aircraft_map import dataset_root_locus

    value_range = None
    if args.value_range is not None:
        value_range = tuple(parse_float_list(args.value_range, "--range", 2))
    out = _output_dir(args)
    result = dataset_root_locus(args.aircraft, args.param, value_range=value_range, step=args.step,
                                tolerance=args.tolerance)
    loc, name = result.locus, result.aircraft
    if args.json:
        print_json(result.to_dict())
    else:
        print(_locus_summary(name, loc))
    if out is not None:
        from jsblin.plots._stability import save_root_locus_figure

        make_output_dir(out)
        with all_or_nothing():
            written = save_root_locus_figure(loc, out, title=f"{name}: modified root locus (AEDC-TR-75 Sec. 3)")
            written.append(write_json_atomic(out / "root_locus.json", result.to_dict()))
        report_written(args, written)
    return 0


def _locus_summary(name: str, loc) -> str:
    from jsblin._text import format_table

    def fmt(z: complex) -> str:
        return f"{z.real:+.4f}{z.imag:+.4f}j" if z.imag else f"{z.real:+.4f}"

    lines = [f"{name}: root locus in {loc.label}, base {loc.name} = {loc.base_value:g}",
             "poles: " + ", ".join(fmt(z) for z in loc.poles),
             "zeros (Eq. 24): " + (", ".join(fmt(z) for z in loc.zeros) or "none")]
    rows = []
    for b in loc.branches:
        c = b.first_unstable
        rows.append(["increasing" if b.direction > 0 else "decreasing", f"{b.values[-1]:+.4g}", b.end, len(b.values),
                     int(b.resolved.sum()), "stays stable" if c is None else
                     f"{loc.name} = {c.value:+.5g}: {c.mode or c.kind} {fmt(c.root)}"])
    lines.append(format_table(["branch", "to", "end", "points", "re-solved", "first crossing into instability"],
                              rows, "llrrrl"))
    lines.append(f"{loc.solves} characteristic-equation solves (+{loc.exact_solves} for the exact loci drawn "
                 f"beside them); tolerance {loc.tolerance:.3g} 1/s")
    return "\n".join(lines)


def parse_params(text: str) -> tuple[str, str]:
    """``--params X,Y`` as two names (the library checks them against the equation's)."""
    names = [p.strip() for p in text.split(",")]
    if len(names) != 2 or not all(names):
        raise UsageError(f"--params takes two names X,Y, got {text!r}")
    return names[0], names[1]


def parse_lines(text: str) -> tuple[str, ...]:
    """``--lines KINDS`` as a tuple of kinds (the library checks them); ``none``: no lines (an empty
    value is refused by the parser, never read as "none")."""
    if text.strip().lower() == "none":
        return ()
    return tuple(k.strip() for k in text.split(",") if k.strip())


def _run_map(args: argparse.Namespace) -> int:
    from jsblin._io import all_or_nothing, make_output_dir, write_json_atomic
    from jsblin.aircraft_map import dataset_stability_map
    from jsblin.stability.lateral import lateral_aircraft_names

    if args.aircraft not in lateral_aircraft_names():
        # a JSBSim aircraft: trimmed, linearized and its derivatives measured first
        from jsblin.cli._stability_aircraft import run

        return run(args)
    if args.verify is not None:  # not ignored: there is no JSBSim model to re-fly
        raise UsageError(f"--verify re-flies boundary points of a JSBSim aircraft; {args.aircraft!r} is a "
                         "lateral-derivative data set, whose map the Routh-Hurwitz check verifies exactly")

    params = parse_params(args.params)
    limits = parse_float_list(args.limits, "--limits", 4) if args.limits else None
    out = _output_dir(args)
    result = dataset_stability_map(args.aircraft, params=params, limits=limits,
                                   lines=parse_lines(args.lines or ""), tolerance=args.tolerance)
    name, smap, ver = result.aircraft, result.map, result.exact
    if args.json:
        print_json(result.to_dict())
    else:
        print(_map_summary(name, smap, ver))
    if out is not None:
        from jsblin.plots._stability import save_map_figures

        make_output_dir(out)
        with all_or_nothing():
            written = save_map_figures(smap, out, exact=ver, title=f"{name}: stability region (AEDC-TR-75 Sec. 4-5)")
            written.append(write_json_atomic(out / "stability_map.json", result.to_dict()))
        report_written(args, written)
    return 0


def _map_summary(name: str, smap, ver) -> str:
    from jsblin._text import format_table

    x, y = smap.names
    lines = [f"{name}: stability map {x}-{y} over {list(smap.limits)}: {'closed' if smap.closed else 'NOT closed'}, "
             f"{smap.solves} characteristic-equation solves, {smap.steps} steps",
             f"base point P0 ({smap.base_point[0]:+.4f}, {smap.base_point[1]:+.4f}) "
             f"{'stable' if smap.base_stable else 'UNSTABLE'}"
             + ("" if smap.first_point is None else
                f"; first boundary point P1 ({smap.first_point[0]:+.4f}, {smap.first_point[1]:+.4f})")]
    rows = [[s.mode or s.crossing, s.crossing, len(s.points), f"({s.points[0][0]:+.4f}, {s.points[0][1]:+.4f})",
             f"({s.points[-1][0]:+.4f}, {s.points[-1][1]:+.4f})"] for s in smap.boundary]
    lines.append(format_table(["boundary", "crossing", "points", "from", "to"], rows, "llrll"))
    for m in smap.multiple_root_points:
        lines.append(f"multiple-root point ({m.point[0]:+.5f}, {m.point[1]:+.5f})")
    lines.append(f"error estimates: max Eq. 29 {smap.max_product_error:.3g}, max Eq. 30 {smap.max_sum_error:.3g} "
                 f"(tolerance {smap.tolerance:.3g} 1/s)")
    lines.append(f"exact check (Routh-Hurwitz, no solves): max distance of traced points {ver.max_distance:.2e}, "
                 f"largest uncovered stretch {ver.coverage_gap:.2e}; an eigenvalue grid of the same accuracy needs "
                 f"{ver.brute_force_solves} solves")
    if smap.lines:
        lines.append(f"{len(smap.lines)} lines inside the region ({smap.line_solves} solves)")
    return "\n".join(lines)
