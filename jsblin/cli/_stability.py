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

_LINE_KINDS = ("lambda", "damping", "frequency")  # jsblin.stability.region.LINE_KINDS, without importing it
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


# -- JSON documents ------------------------------------------------------------------------

def _pairs(values) -> list[list[float]]:
    return [[float(complex(z).real), float(complex(z).imag)] for z in values]


def _num(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _nums(values) -> list[float | None]:
    return [_num(v) for v in values]


def _points(arr) -> list[list[float]]:
    return [[float(p[0]), float(p[1])] for p in arr]


def _map_dict(smap) -> dict:
    """The traced map as JSON (any equation): ``boundary`` polylines with their crossing
    root, the base point, the limits, ``solves`` and the error estimates."""
    return {
        "parameters": list(smap.names),
        "labels": list(smap.labels),
        "base_point": [float(v) for v in smap.base_point],
        "base_roots": _pairs(smap.base_roots),
        "base_stable": bool(smap.base_stable),
        "limits": [float(v) for v in smap.limits],
        "fixed": {k: float(v) for k, v in smap.fixed.items()},
        "first_point": None if smap.first_point is None else [float(v) for v in smap.first_point],
        "closed": bool(smap.closed),
        "boundary": [{"crossing": s.crossing, "mode": s.mode, "points": _points(s.points),
                      "frequency_rad_s": _nums(s.frequency_rad_s), "resolved": [bool(r) for r in s.resolved],
                      "product_error": _nums(s.product_error), "sum_error": _nums(s.sum_error)}
                     for s in smap.boundary],
        "multiple_root_points": [{"point": [float(v) for v in m.point], "roots": _pairs(m.roots)}
                                 for m in smap.multiple_root_points],
        "corner_points": _points(smap.corner_points),
        "solves": int(smap.solves),
        "steps": int(smap.steps),
        "tolerance": float(smap.tolerance),
        "zone": float(smap.zone),
        "error_estimates": {"max_product_error": _num(smap.max_product_error),
                            "max_sum_error": _num(smap.max_sum_error),
                            "note": "Eq. 29 |prod(lambda) - (-1)^n F0/Fn| and Eq. 30 |sum(lambda) + F(n-1)/Fn| "
                                    "of the moved roots at each point, before re-solving"},
        "lines": [{"kind": ln.kind, "level": float(ln.level), "seed": [float(v) for v in ln.seed],
                   "points": _points(ln.points)} for ln in smap.lines],
        "line_solves": int(smap.line_solves),
    }


def _verification_dict(ver) -> dict:
    return {
        "method": "Routh-Hurwitz minors on a grid of the limits, boundary bisected along the grid lines "
                  "(no root solved); distances of the traced points to that exact boundary",
        "max_distance": _num(ver.max_distance),
        "coverage_gap": _num(ver.coverage_gap),
        "max_distance_fraction_of_limits": _num(ver.max_scaled_distance),
        "coverage_gap_fraction_of_limits": _num(ver.scaled_coverage_gap),
        "kind_mismatches": int(ver.kind_mismatches),
        "grid_spacing_fraction": float(ver.spacing),
        "exact_boundary_points": int(ver.exact.points.shape[0]),
        "solves": {"trace": int(ver.trace_solves), "routh_hurwitz": 0,
                   "eigenvalue_grid_same_accuracy": int(ver.brute_force_solves)},
        "routh_hurwitz_coefficient_evaluations": int(ver.evaluations),
    }


def _locus_dict(loc) -> dict:
    return {
        "parameter": loc.name,
        "label": loc.label,
        "base_value": float(loc.base_value),
        "poles": _pairs(loc.poles),
        "zeros": _pairs(loc.zeros),
        "tolerance": float(loc.tolerance),
        "solves": int(loc.solves),
        "exact_solves": int(loc.exact_solves),
        "branches": [{
            "direction": "increasing" if b.direction > 0 else "decreasing",
            "end": b.end,
            "values": [float(v) for v in b.values],
            "roots": [_pairs(r) for r in b.roots],
            "exact_roots": [_pairs(r) for r in b.exact_roots],
            "tangents": [_pairs(t) for t in b.tangents],
            "resolved": [bool(r) for r in b.resolved],
            "product_error": _nums(b.product_error),
            "sum_error": _nums(b.sum_error),
            "multiple_roots": [{"value": float(loc.base_value + b.direction * m.s),
                                "root": [m.root.real, m.root.imag]} for m in b.multiple_roots],
            "first_unstable": None if b.first_unstable is None else {
                "value": b.first_unstable.value, "root": [b.first_unstable.root.real, b.first_unstable.root.imag],
                "kind": b.first_unstable.kind, "mode": b.first_unstable.mode,
                "first_unstable_value": b.first_unstable.first_unstable_value,
                "first_unstable_roots": _pairs(b.first_unstable.first_unstable_roots)},
            "solves": int(b.solves),
        } for b in loc.branches],
    }


# -- figures -----------------------------------------------------------------------------

def _figure():
    from matplotlib.figure import Figure

    # fixed margins: a layout engine would redraw every figure several times
    fig = Figure(figsize=(7.2, 5.8))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.09, top=0.89)
    return fig


def _save(fig, out: Path, stem: str) -> list[Path]:
    from jsblin._io import write_atomic

    written = []
    for suffix in (".png", ".svg"):
        written.append(write_atomic(out / f"{stem}{suffix}", lambda tmp: fig.savefig(tmp, dpi=130)))
    return written


def _save_map_figures(smap, out: Path, extra: dict) -> list[Path]:
    """The map (Fig. 11) and, when lines were traced, the real-root (Fig. 12) and
    complex-root (Fig. 13) line maps. ``extra`` may hold ``exact`` (a MapVerification,
    shaded beside the trace) and ``title``."""
    from jsblin.plots._stability import plot_stability_lines, plot_stability_map

    exact = extra.get("exact")
    written = []
    fig = _figure()
    plot_stability_map(smap, fig.add_subplot(), verification=exact)
    if extra.get("title"):
        fig.suptitle(extra["title"], fontsize=10)
    written += _save(fig, out, "stability_map")
    kinds = {ln.kind for ln in smap.lines}
    for stem, group in (("stability_map_real_roots", ("lambda",)),
                        ("stability_map_complex_roots", ("damping", "frequency"))):
        if kinds & set(group):
            fig = _figure()
            plot_stability_lines(smap, fig.add_subplot(), kinds=group, verification=exact)
            if extra.get("title"):
                fig.suptitle(extra["title"], fontsize=10)
            written += _save(fig, out, stem)
    return written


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
        from jsblin.plots._stability import plot_root_locus

        out.mkdir(parents=True, exist_ok=True)
        fig = _figure()
        plot_root_locus(loc, fig.add_subplot())
        fig.suptitle(f"{name}: modified root locus (AEDC-TR-75 Sec. 3)", fontsize=10)
        written = _save(fig, out, "root_locus")
        written.append(write_json_atomic(out / "root_locus.json", {"aircraft": name, **_locus_dict(loc)}))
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
    if not text:
        return ()
    kinds = tuple(k.strip() for k in text.split(",") if k.strip())
    bad = [k for k in kinds if k not in _LINE_KINDS]
    if bad:
        raise UsageError(f"--lines: unknown kind {bad[0]!r}; allowed: {', '.join(_LINE_KINDS)}")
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

        return run(args, map_to_dict=_map_dict)

    eq, name = _equation_for(args)
    x, y = _parse_params(args.params, eq)
    limits = parse_float_list(args.limits, "--limits", 4) if args.limits else _default_limits(eq, (x, y))
    lines = _parse_lines(args.lines)
    _positive(args.tolerance, "--tolerance")
    out = _output_dir(args)
    smap = stability_map(eq, x, y, limits, lines=lines, tolerance=args.tolerance)
    ver = verify_stability_map(eq, smap)
    doc = {"aircraft": name, **_map_dict(smap), "verification": _verification_dict(ver)}
    print(_map_summary(name, smap, ver))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        written = _save_map_figures(smap, out, {"exact": ver, "title": f"{name}: stability region (AEDC-TR-75 Sec. 4-5)"})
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
