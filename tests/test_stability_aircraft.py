"""Cnb-Clb stability maps of the trimmed JSBSim 737, checked against the nonlinear model.

Sources and independent computations:

- AEDC-TR-75 Sec. 5.3-5.4 (the map's structure: a boundary that closes or ends on the
  limits, each stretch named by the root that crosses there);
- the patched nonlinear JSBSim 737 (derivative increments set, re-trimmed and
  re-linearized by TM-78710's JACMAT) for the verification points;
- the determinant of the lateral matrix written out with numpy: the spiral boundary is
  where a real root is zero, i.e. det A(X) = 0, and det A is affine in (Cnb, Clb)
  because both only change the v column.
"""

from __future__ import annotations

import numpy as np
import pytest

from jsblin import derivatives as D

LIMITS = (-0.2, 0.6, -0.4, 0.2)


def _mapped(condition: str, fcs: str):
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.stability.region import stability_map
    from jsblin.trim import trim

    config, root = resolve_config("737")
    s = Session(config, root, named_condition(config, condition), fcs, D.increment_patch())
    tp = trim(s)
    prob = D.lateral_problem(linearize(s, tp), D.measure_lateral_derivatives(s, tp))
    eq = D.lateral_characteristic_equation(prob, ("Cnb", "Clb"))
    smap = stability_map(eq, "Cnb", "Clb", LIMITS)
    ver = D.verify_boundary_points(s, prob, smap, 5)
    return dict(session=s, problem=prob, eq=eq, map=smap, verification=ver, trim=tp)


@pytest.fixture(scope="module", params=["V", "VI"])
def mapped(request):
    """The bare-airframe 737 at Table VI condition V or VI, mapped and verified."""
    return _mapped(request.param, "off")


def test_verification_points_are_on_the_nonlinear_boundary(mapped):
    """Five traced boundary points re-flown in the patched, re-trimmed and re-linearized
    JSBSim model have |max Re lambda| < 0.005 1/s (issue 7), the re-linearized roots agree
    with the affine model's at the same point within 1e-5 1/s, and the re-linearized
    crossing lies within the tracer's zone (1/300 of the limit widths) of the trace."""
    ver, smap = mapped["verification"], mapped["map"]
    assert len(ver.points) == 5
    assert {p.crossing for p in ver.points} == {"spiral", "dutch_roll"}
    zone = smap.zone * min(LIMITS[1] - LIMITS[0], LIMITS[3] - LIMITS[2])
    for p in ver.points:
        assert abs(p.max_real_part) < 0.005
        assert abs(p.max_real_part - p.predicted_max_real_part) < 1e-5
        assert p.offset_converged and abs(p.crossing_offset) < zone
        assert p.trim_how == mapped["trim"].how
    assert ver.max_abs_real_part < 0.005
    # the increments are reset: the session flies the measured aircraft again
    assert all(v == 0.0 for v in D.get_increments(mapped["session"]).values())


def _on_rectangle(p: np.ndarray, tol: float = 1e-9) -> bool:
    x0, x1, y0, y1 = LIMITS
    return (min(abs(p[0] - x0), abs(p[0] - x1)) < tol and y0 - tol <= p[1] <= y1 + tol) or \
           (min(abs(p[1] - y0), abs(p[1] - y1)) < tol and x0 - tol <= p[0] <= x1 + tol)


def test_boundary_closes_or_ends_on_the_limits(mapped):
    """As the fighter's Fig. 11: the trace returns to its start, consecutive stretches join,
    a stretch that is not a limit walk ends at another stretch or on the limit
    rectangle, and the limit stretches run along the rectangle. The Dutch roll bounds the
    region on the left (Cnb near 0), the spiral on the upper right, and they meet at a
    multiple-root point near the origin (within 0.03 in both)."""
    smap = mapped["map"]
    assert smap.closed and smap.base_stable
    segs = smap.boundary
    for a, b in zip(segs, segs[1:] + segs[:1]):
        assert np.allclose(a.points[-1], b.points[0], atol=1e-9)
    for s in segs:
        if s.crossing == "limit":
            assert all(_on_rectangle(p) for p in s.points)
    modes = [s.mode for s in segs if s.crossing != "limit"]
    assert set(modes) == {"spiral", "dutch_roll"}
    for s in segs:
        if s.mode == "dutch_roll":
            assert np.all(np.abs(s.points[:, 0]) < 0.03)
        if s.mode == "spiral":
            assert np.all(s.points[:, 1] < 0.03) and np.max(s.points[:, 0]) == pytest.approx(LIMITS[1])
    assert len(smap.multiple_root_points) == 1
    assert np.all(np.abs(smap.multiple_root_points[0].point) < 0.03)


def test_spiral_boundary_is_where_the_lateral_determinant_vanishes(mapped):
    """The spiral stretch against det A(Cnb, Clb) = 0 solved directly: det is affine in
    (Cnb, Clb) (both change only A's v column), so at the base Cnb the boundary's Clb is
    base - det0 / (d det / d Clb). The trace there agrees within the zone (0.002)."""
    prob, smap = mapped["problem"], mapped["map"]
    cnb0, clb0 = smap.base_point
    det = lambda clb: np.linalg.det(prob.matrix({"Cnb": cnb0, "Clb": clb}))
    slope = det(clb0 + 0.01) - det(clb0)
    clb_star = clb0 - det(clb0) * 0.01 / slope
    assert abs(det(clb_star)) < 1e-9 * abs(det(clb0))
    spiral = np.vstack([s.points for s in smap.boundary if s.mode == "spiral"])
    order = np.argsort(spiral[:, 0])
    traced = np.interp(cnb0, spiral[order, 0], spiral[order, 1])
    assert abs(traced - clb_star) < smap.zone * (LIMITS[3] - LIMITS[2])
    # the base point is stable and below the spiral line (more negative Clb)
    assert clb_star > clb0


def test_base_point_margin_matches_the_determinant_line(mapped):
    """The base point's one-parameter margin in Clb is the distance to det A = 0 (above),
    within the zone; the nearest boundary is the spiral's, and the straight-line distance
    to it is at most the Clb margin."""
    prob, smap = mapped["problem"], mapped["map"]
    m = D.base_point_margin(smap)
    cnb0, clb0 = smap.base_point
    det = lambda clb: np.linalg.det(prob.matrix({"Cnb": cnb0, "Clb": clb}))
    clb_star = clb0 - det(clb0) * 0.01 / (det(clb0 + 0.01) - det(clb0))
    assert m.along_axes["Clb"] == pytest.approx(clb_star - clb0, abs=smap.zone * (LIMITS[3] - LIMITS[2]))
    assert m.mode == "spiral" and m.distance <= m.along_axes["Clb"] + 1e-12
    assert m.along_axes["Cnb"] < 0 and m.by_mode["dutch_roll"] > m.distance
