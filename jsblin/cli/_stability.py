"""``jsblin root-locus AIRCRAFT --param NAME`` and ``jsblin stability-map AIRCRAFT --params X,Y``.

The modified root locus and the stability-region map of AEDC-TR-75 for an aircraft's
characteristic equation. The aircraft name is resolved by :func:`_equation_for` (for now
the lateral-derivative data sets under ``aircraft/``, i.e. ``twinjet-fighter``).

``-o DIR`` writes ``root_locus.json`` / ``stability_map.json`` and the figures (PNG and
SVG) atomically; nothing is written when the work fails. Without ``-o`` only the
summary is printed.
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path
from typing import Any, Sequence

from jsblin.cli._common import add_output_dir, parse_float_list
from jsblin.errors import UnknownNameError, UsageError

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
                      help="lines inside the region, comma-separated: damping, frequency, lambda")
    smap.add_argument("--tolerance", type=float, metavar="TOL", help="error tolerance, 1/s")
    add_output_dir(smap)
    from jsblin.cli._stability_aircraft import add_arguments

    add_arguments(smap)
    smap.set_defaults(func=_run_map)
    _allow_negative_lists(smap)


def _allow_negative_lists(parser: argparse.ArgumentParser) -> None:
    # argparse takes "-0.6,0.3" for an option; lists of numbers are values here
    parser._negative_number_matcher = _NEGATIVE_LIST  # noqa: SLF001


def _equation_for(args: argparse.Namespace):
    """The characteristic equation and display name of ``args.aircraft``.

    For now the lateral-derivative data sets under ``aircraft/`` (AEDC-TR-75 Sec. 5.4's
    twin-jet fighter); other names are a usage error listing the allowed ones.
    """
    from jsblin.stability.lateral import lateral_aircraft_names, lateral_equation, load_lateral_aircraft

    known = lateral_aircraft_names()
    if args.aircraft not in known:
        raise UnknownNameError(f"unknown aircraft {args.aircraft!r} for {args.command}; allowed: {', '.join(known)}")
    return lateral_equation(load_lateral_aircraft(args.aircraft)), args.aircraft


def _output_dir(args: argparse.Namespace) -> Path | None:
    if args.output is None:
        return None
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o {args.output}: exists and is not a directory")
    return out


def _positive(value: float | None, what: str) -> None:
    if value is not None and not (math.isfinite(value) and value > 0):
        raise UsageError(f"{what} must be a positive number, got {value}")


# -- commands ----------------------------------------------------------------------------

def _run_locus(args: argparse.Namespace) -> int:
    from jsblin._io import write_json_atomic
    from jsblin.stability.locus import root_locus

    eq, name = _equation_for(args)
    eq.index(args.param)
    value_range = None
    if args.value_range is not None:
        value_range = tuple(parse_float_list(args.value_range, "--range", 2))
    _positive(args.step, "--step")
    _positive(args.tolerance, "--tolerance")
    out = _output_dir(args)
    loc = root_locus(eq, args.param, value_range=value_range, step=args.step, tolerance=args.tolerance)
    print(_locus_summary(name, loc))
    if out is not None:
        from jsblin.plots._stability import save_root_locus_figure

        out.mkdir(parents=True, exist_ok=True)
        written = save_root_locus_figure(loc, out, title=f"{name}: modified root locus (AEDC-TR-75 Sec. 3)")
        written.append(write_json_atomic(out / "root_locus.json", {"aircraft": name, **loc.to_dict()}))
        print("wrote " + ", ".join(str(p) for p in written))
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


def _parse_params(text: str, eq) -> tuple[str, str]:
    names = [p.strip() for p in text.split(",")]
    if len(names) != 2 or not all(names):
        raise UsageError(f"--params takes two names X,Y, got {text!r}")
    for n in names:
        eq.index(n)
    if names[0] == names[1]:
        raise UsageError(f"--params needs two different parameters, got {text!r}")
    return names[0], names[1]


def _parse_lines(text: str | None) -> tuple[str, ...]:
    from jsblin.stability import LINE_KINDS

    if not text:
        return ()
    kinds = tuple(k.strip() for k in text.split(",") if k.strip())
    bad = [k for k in kinds if k not in LINE_KINDS]
    if bad:
        raise UsageError(f"--lines: unknown kind {bad[0]!r}; allowed: {', '.join(LINE_KINDS)}")
    return kinds


def _default_limits(eq, names: Sequence[str]) -> list[float]:
    out: list[float] = []
    for n in names:
        half = max(0.3, 1.5 * abs(float(eq.base_values[eq.index(n)])))
        out += [-half, half]
    return out


def _run_map(args: argparse.Namespace) -> int:
    from jsblin._io import write_json_atomic
    from jsblin.stability.lateral import lateral_aircraft_names
    from jsblin.stability.region import stability_map
    from jsblin.stability.routh import verify_stability_map

    if args.aircraft not in lateral_aircraft_names():
        # a JSBSim aircraft: trimmed, linearized and its derivatives measured first
        from jsblin.cli._stability_aircraft import run

        return run(args)

    eq, name = _equation_for(args)
    x, y = _parse_params(args.params, eq)
    limits = parse_float_list(args.limits, "--limits", 4) if args.limits else _default_limits(eq, (x, y))
    lines = _parse_lines(args.lines)
    _positive(args.tolerance, "--tolerance")
    out = _output_dir(args)
    smap = stability_map(eq, x, y, limits, lines=lines, tolerance=args.tolerance)
    ver = verify_stability_map(eq, smap)
    doc = {"aircraft": name, **smap.to_dict(), "verification": ver.to_dict()}
    print(_map_summary(name, smap, ver))
    if out is not None:
        from jsblin.plots._stability import save_map_figures

        out.mkdir(parents=True, exist_ok=True)
        written = save_map_figures(smap, out, exact=ver, title=f"{name}: stability region (AEDC-TR-75 Sec. 4-5)")
        written.append(write_json_atomic(out / "stability_map.json", doc))
        print("wrote " + ", ".join(str(p) for p in written))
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
