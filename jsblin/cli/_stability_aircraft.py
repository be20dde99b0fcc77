"""``jsblin stability-map AIRCRAFT CONDITION-FLAGS --params Cnb,Clb``: maps of a trimmed JSBSim aircraft.

The part of the ``stability-map`` command for an aircraft that JSBSim flies (the 737, or
any JSBSim model with explicit condition flags): trim, linearize, measure the lateral
derivatives, trace the map on the affine lateral model
(:func:`jsblin.derivatives.lateral_characteristic_equation`), compare it with the exact
Routh-Hurwitz region, check ``--verify N`` boundary points in the patched nonlinear
model, and write ``DIR/stability_map.json`` and the figures.

The command's parser and its resolver for aircraft names are
:mod:`jsblin.cli._stability`'s: it registers :func:`add_arguments` on ``stability-map``
and hands a name that is not a lateral data set to :func:`run`.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable

from jsblin.errors import UnknownNameError, UsageError

__all__ = ["add_arguments", "run", "default_limits", "map_document", "DEFAULT_HALF_WIDTH",
           "save_map_figures"]

#: Half-width of the default limits about the base point, per rad: wide enough to hold
#: both boundaries of a conventional aircraft's Cnb-Clb plane and the origin (AEDC-TR-75
#: Fig. 11 spans +-0.3).
DEFAULT_HALF_WIDTH = 0.4

_LATERAL = ("CYb", "CYp", "CYr", "Clb", "Clp", "Clr", "Cnb", "Cnp", "Cnr")  # jsblin.derivatives.LATERAL_DERIVATIVES
_LINE_KINDS = ("lambda", "damping", "frequency")
_DEFAULT_LINES = "lambda,damping,frequency"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options a JSBSim aircraft adds to ``stability-map`` (the parser has AIRCRAFT).

    CONDITION-FLAGS (``--condition ID [--cg ...]`` or ``--altitude-ft H (--mach M |
    --vc-kts V) [--gamma-deg G]``, ``--hold``, ``--strict``), ``--root``, ``--fcs``, as
    :func:`jsblin.cli._common.add_condition_flags` registers them for the other commands,
    plus ``--verify N`` and ``--points``.
    """
    from jsblin.cli._common import add_condition_flags

    add_condition_flags(parser, positional=False)
    g = parser.add_argument_group("stability map of a JSBSim aircraft")
    g.add_argument("--verify", type=int, default=5, metavar="N",
                   help="re-trim and re-linearize the patched aircraft at N points of the traced boundary "
                        "and report the largest real part of its lateral roots there (default 5; 0: skip)")
    g.add_argument("--points", type=int, choices=(3, 5, 7), default=5,
                   help="Lagrange formula of the linearizations and the derivative measurement (default 5)")


def default_limits(base: tuple[float, float]) -> tuple[float, float, float, float]:
    """Limits (x_min, x_max, y_min, y_max): the base point +-0.4 per rad, widened to multiples of 0.05."""
    h, grid = DEFAULT_HALF_WIDTH, 0.05
    lo = [math.floor(round((b - h) / grid, 9)) * grid for b in base]
    hi = [math.ceil(round((b + h) / grid, 9)) * grid for b in base]
    return (round(lo[0], 10), round(hi[0], 10), round(lo[1], 10), round(hi[1], 10))


def _params(text: str) -> tuple[str, str]:
    names = [p.strip() for p in text.split(",")]
    if len(names) != 2 or not all(names):
        raise UsageError(f"--params takes two names X,Y, got {text!r}")
    for n in names:
        if n not in _LATERAL:
            raise UnknownNameError(f"unknown design parameter {n!r}; allowed: {', '.join(_LATERAL)}")
    if names[0] == names[1]:
        raise UsageError(f"--params needs two different parameters, got {text!r}")
    return names[0], names[1]


def _lines(text: str | None) -> tuple[str, ...]:
    kinds = tuple(k.strip() for k in (text if text is not None else _DEFAULT_LINES).split(",") if k.strip())
    bad = [k for k in kinds if k not in _LINE_KINDS]
    if bad:
        raise UsageError(f"--lines: unknown kind {bad[0]!r}; allowed: {', '.join(_LINE_KINDS)}")
    return kinds


def map_document(session, trim_point, model, problem, smap, verification, margin, exact_check: dict | None,
                 map_dict: dict) -> dict:
    """The ``stability_map.json`` document of a JSBSim aircraft.

    ``map_dict`` is the traced map as the command writes it for any equation
    (``boundary`` polylines with the crossing mode of each, the base point, the limits,
    ``solves``, lines, error estimates); this adds the aircraft, condition, trim, the
    measured derivatives, the lateral model, the base point's margin, the exact
    Routh-Hurwitz comparison (``exact_check``) and ``verification``: one entry per
    re-flown boundary point with its ``max_real_part``.
    """
    from jsblin.modes import analyze_modes

    doc = {"aircraft": session.config.name, "fcs": session.fcs, "condition": model.condition}
    doc.update(map_dict)
    lat = analyze_modes(problem.A, problem.states, trim_speed_m_s=problem.derivatives.geometry.vt_m_s)
    doc["base_modes"] = [{"name": m.name, "eigenvalues": [[z.real, z.imag] for z in m.eigenvalues],
                          "damping_ratio": m.damping_ratio, "natural_frequency_rad_s": m.natural_frequency_rad_s,
                          "time_constant_s": m.time_constant_s} for m in lat.modes]
    doc["derivatives"] = problem.derivatives.to_dict()
    doc["lateral_model"] = {"states": list(problem.states), "state_units": list(problem.state_units),
                            "A": problem.A.tolist(),
                            "sensitivities": {n: problem.sensitivities[n].tolist() for n in smap.names},
                            "coupling": problem.coupling,
                            "note": "A(X) = A + sum (X - X0) dA/dX over the map's two derivatives, X0 the "
                                    "measured derivatives; the v, p, r, phi block of the 9-state body-axis model"}
    doc["base_margin"] = margin.to_dict()
    doc["exact_check"] = exact_check
    doc["verification"] = [] if verification is None else verification.to_records()
    doc["verification_summary"] = None if verification is None else {
        "points": len(verification.points),
        "max_abs_real_part": _num(verification.max_abs_real_part),
        "max_projection_scaled": _num(verification.max_projection_scaled),
        "zone": verification.zone,
        "max_abs_crossing_offset": _num(verification.max_abs_offset),
        "max_crossing_scaled": _num(verification.max_offset_scaled),
        "max_abs_model_offset": _num(verification.max_abs_model_offset),
        "converged": verification.converged,
        "relinearizations": verification.relinearizations,
        "how": "each traced point is projected along the trace's normal onto the affine lateral model's exact "
               "boundary (max Re of its roots = 0); there the increments are set in the patched runtime copy "
               "(jsblin/delta-* properties), the aircraft re-trimmed and re-linearized (JACMAT), and "
               "max_real_part is the largest real part of the v, p, r, phi roots; model_offset: bracketed "
               "solve along the normal on re-linearized models, per rad; crossing_offset = projection_offset "
               "+ model_offset, from the trace; *_scaled: lengths divided by the limit widths, to compare "
               "with zone",
    }
    doc["trim"] = trim_point.to_dict()
    doc["runtime_model"] = {"root": str(session.runtime.root), "patch": session.runtime.patch}
    return doc


def _num(value: float) -> float | None:
    return None if not math.isfinite(value) else float(value)


def save_map_figures(smap, out: Path, *, exact=None, verification=None, title: str = "") -> list[Path]:
    """``stability_map`` (Fig. 11), ``stability_map_real_roots`` (Fig. 12: spiral and roll
    constant-lambda lines) and ``stability_map_complex_roots`` (Fig. 13: Dutch-roll
    constant damping and frequency lines), PNG, with the verification points. (No SVG:
    the annotated maps take about 2 s each to draw.)"""
    from matplotlib.figure import Figure

    from jsblin._io import write_atomic
    from jsblin.plots._stability import plot_stability_lines, plot_stability_map
    from jsblin.plots._stability_aircraft import plot_verification_points

    written: list[Path] = []
    kinds = {ln.kind for ln in smap.lines}
    for stem, group in (("stability_map", None), ("stability_map_real_roots", ("lambda",)),
                        ("stability_map_complex_roots", ("damping", "frequency"))):
        if group is not None and not kinds & set(group):
            continue
        fig = Figure(figsize=(9.6, 5.8), layout="constrained")
        ax = fig.add_subplot()
        if group is None:
            plot_stability_map(smap, ax, verification=exact)
        else:
            plot_stability_lines(smap, ax, kinds=group, verification=exact)
        if verification is not None:
            plot_verification_points(verification, ax)
        # beside the axes: inside, it hides the labels of the re-flown points outside the region
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, framealpha=0.9)
        if title:
            fig.suptitle(title, fontsize=10)
        written.append(write_atomic(out / f"{stem}.png", lambda tmp: fig.savefig(tmp, dpi=100)))
    return written


def run(args: argparse.Namespace, *, map_to_dict: Callable) -> int:
    """``stability-map`` for a JSBSim aircraft.

    Parameters
    ----------
    args : argparse.Namespace
        ``aircraft``, ``params``, ``limits``, ``lines``, ``tolerance``, ``output``, the
        CONDITION-FLAGS, ``verify`` and ``points``.
    map_to_dict : callable
        ``StabilityMap -> dict``: the equation-independent part of the document.
    """
    from jsblin import derivatives as D
    from jsblin._io import write_json_atomic
    from jsblin.cli._common import load_trimmed, parse_float_list
    from jsblin.linearize import linearize
    from jsblin.stability.region import stability_map
    from jsblin.stability.routh import verify_stability_map

    params = _params(args.params)
    lines = _lines(getattr(args, "lines", None))
    limits = parse_float_list(args.limits, "--limits", 4) if getattr(args, "limits", None) else None
    tolerance = getattr(args, "tolerance", None)
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
        raise UsageError(f"--tolerance must be a positive number, got {tolerance}")
    if not 0 <= args.verify <= 50:
        raise UsageError(f"--verify takes 0 to 50 points, got {args.verify}")
    out = None if args.output is None else Path(args.output)
    if out is not None and out.exists() and not out.is_dir():
        raise UsageError(f"-o {args.output}: exists and is not a directory")
    session, tp = load_trimmed(args, D.increment_patch())
    model = linearize(session, tp, points=args.points)
    problem = D.lateral_problem(model, D.measure_lateral_derivatives(session, tp, points=args.points))
    eq = D.lateral_characteristic_equation(problem, params)
    base = (problem.derivatives.values[params[0]], problem.derivatives.values[params[1]])
    limits = default_limits(base) if limits is None else tuple(limits)
    smap = stability_map(eq, params[0], params[1], limits, lines=lines, tolerance=tolerance)
    exact = verify_stability_map(eq, smap)
    margin = D.base_point_margin(smap)
    verification = None
    if args.verify:
        verification = D.verify_boundary_points(session, problem, smap, args.verify,
                                                trim_kwargs={"strict": args.strict}, points=args.points)
    exact_check = {"max_distance": exact.max_distance, "coverage_gap": exact.coverage_gap,
                   "max_scaled_distance": exact.max_scaled_distance,
                   "scaled_coverage_gap": exact.scaled_coverage_gap, "zone": smap.zone,
                   "kind_mismatches": int(exact.kind_mismatches),
                   "note": "traced points against the exact Routh-Hurwitz boundary of the same affine model, "
                           "per rad (scaled: divided by the limit widths, to compare with zone)"}
    doc = map_document(session, tp, model, problem, smap, verification, margin, exact_check, map_to_dict(smap))
    print(_summary(session, tp, problem, smap, margin, exact, verification))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        cond = tp.condition
        title = (f"{session.config.name}{(' condition ' + cond.condition_id) if cond.condition_id else ''} "
                 f"({cond.description or 'explicit condition'}), fcs {session.fcs}: measured derivatives, "
                 f"body axes about the c.g.")
        written = save_map_figures(smap, out, exact=exact, verification=verification, title=title)
        written.append(write_json_atomic(out / "stability_map.json", doc))
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _summary(session, tp, problem, smap, margin, exact, verification) -> str:
    from jsblin._text import format_table

    x, y = smap.names
    d = problem.derivatives
    lines = [f"{session.config.name}: {tp.condition.description or 'explicit condition'} "
             f"(fcs {session.fcs}, trim {tp.how}); measured derivatives, body axes about the c.g., per rad:",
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
