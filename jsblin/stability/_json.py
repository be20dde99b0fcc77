"""JSON conversions the stability results share (private).

Complex numbers are written as ``[re, im]`` pairs, points as ``[x, y]`` lists and
non-finite numbers as null, as every ``stability_map.json`` and ``root_locus.json``
document does (docs/DESIGN.md, JSON schemas).

:func:`stability_map_dict` is the document of a :class:`~jsblin.stability.region.StabilityMap`;
it lives here rather than as ``StabilityMap.to_dict`` only while region.py is being split
into a package (issue 11, item 5), and becomes that method's body then.
"""

from __future__ import annotations

import math

__all__ = ["pairs", "num", "nums", "points", "stability_map_dict"]


def pairs(values) -> list[list[float]]:
    """Complex numbers as ``[re, im]`` pairs."""
    return [[float(complex(z).real), float(complex(z).imag)] for z in values]


def num(value: float) -> float | None:
    """A float, or None when it is not finite."""
    value = float(value)
    return value if math.isfinite(value) else None


def nums(values) -> list[float | None]:
    """:func:`num` of each."""
    return [num(v) for v in values]


def points(arr) -> list[list[float]]:
    """Rows of an (n, 2) array as ``[x, y]`` lists."""
    return [[float(p[0]), float(p[1])] for p in arr]


def stability_map_dict(smap) -> dict:
    """The traced map as JSON (any equation): ``boundary`` polylines with their crossing
    root, the base point, the limits, ``solves`` and the error estimates."""
    return {
        "parameters": list(smap.names),
        "labels": list(smap.labels),
        "base_point": [float(v) for v in smap.base_point],
        "base_roots": pairs(smap.base_roots),
        "base_stable": bool(smap.base_stable),
        "limits": [float(v) for v in smap.limits],
        "fixed": {k: float(v) for k, v in smap.fixed.items()},
        "first_point": None if smap.first_point is None else [float(v) for v in smap.first_point],
        "closed": bool(smap.closed),
        "boundary": [{"crossing": s.crossing, "mode": s.mode, "points": points(s.points),
                      "frequency_rad_s": nums(s.frequency_rad_s), "resolved": [bool(r) for r in s.resolved],
                      "product_error": nums(s.product_error), "sum_error": nums(s.sum_error)}
                     for s in smap.boundary],
        "multiple_root_points": [{"point": [float(v) for v in m.point], "roots": pairs(m.roots)}
                                 for m in smap.multiple_root_points],
        "corner_points": points(smap.corner_points),
        "solves": int(smap.solves),
        "steps": int(smap.steps),
        "tolerance": float(smap.tolerance),
        "zone": float(smap.zone),
        "error_estimates": {"max_product_error": num(smap.max_product_error),
                            "max_sum_error": num(smap.max_sum_error),
                            "note": "Eq. 29 |prod(lambda) - (-1)^n F0/Fn| and Eq. 30 |sum(lambda) + F(n-1)/Fn| "
                                    "of the moved roots at each point, before re-solving"},
        "lines": [{"kind": ln.kind, "level": float(ln.level), "seed": [float(v) for v in ln.seed],
                   "points": points(ln.points)} for ln in smap.lines],
        "line_solves": int(smap.line_solves),
    }
