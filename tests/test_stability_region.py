"""Stability-region maps by boundary tracing (AEDC-TR-75 Sec. 4-5, Figs. 3, 4, 11-13).

Sources: Table 3 / Fig. 3 (Example II: the trace from (2, 2) up x1 = x2 to (5, 5), along
the limit x1 = 5 to (5, -5), down x1 = -x2 to the origin and up x1 = x2 again; rows in
``tests/data/reference/taylor_example2_table3.csv``), Sec. 5.4 / Fig. 11 (the twin-jet
fighter's Cn_beta-Cl_beta map, its origin a multiple-root point) and the issue's
acceptance figures (0.002, 0.01, 20x). The exact side is the Routh-Hurwitz region
(jsblin.stability.routh, no roots solved) and, for the multiple-root point, the
intersection of F_0 = 0 and F_1 = 0 (both affine in Cn_beta, Cl_beta) solved with numpy.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from jsblin.errors import UnknownNameError, UsageError
from jsblin.stability.lateral import lateral_equation, load_lateral_aircraft
from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.stability.region import stability_map, stacked_stability_maps
from jsblin.stability.routh import brute_force_grid_solves, distances_to_polylines, verify_stability_map

from _data import REFERENCE_DIR

REF = REFERENCE_DIR
LIMITS_F = (-0.3, 0.3, -0.3, 0.3)


def example_two() -> CharacteristicEquation:
    return CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (3.0, 2.0))


@pytest.fixture(scope="module")
def map_two():
    return stability_map(example_two(), "x1", "x2", (-5, 5, -5, 5))


@pytest.fixture(scope="module")
def fighter_eq():
    return lateral_equation(load_lateral_aircraft("twinjet-fighter"))


@pytest.fixture(scope="module")
def map_fighter(fighter_eq):
    return stability_map(fighter_eq, "Cnb", "Clb", LIMITS_F, lines=("lambda", "damping", "frequency"))


@pytest.fixture(scope="module")
def check_fighter(fighter_eq, map_fighter):
    return verify_stability_map(fighter_eq, map_fighter)


def test_example_two_boundary_as_table_three(map_two):
    """Table 3: P1 = (2, 2); up x1 = x2 (a complex pair) to the limit corner (5, 5); the
    jump along the limit line x1 = 5 to (5, -5); down x1 = -x2 (a real root at zero) to the
    origin, a multiple-root point (both roots zero); up x1 = x2 back to P1. Points on the
    lines to 1e-4 (1e-5 of the limit width: refined points stop within 1/1000 of the zone,
    moved points keep Re lambda = 0 exactly on these straight boundaries), the origin to
    1e-3, and Table 3's boundary rows lie on the trace (to 1e-4)."""
    m = map_two
    assert m.closed and np.allclose(m.first_point, [2.0, 2.0], atol=1e-9)
    kinds = [s.crossing for s in m.boundary]
    assert kinds == ["complex", "limit", "real", "complex"]
    up, lim, down, back = m.boundary
    assert np.allclose(up.points[:, 0], up.points[:, 1], atol=1e-4)
    assert np.allclose(up.points[[0, -1]], [[2, 2], [5, 5]], atol=1e-9)
    assert np.allclose(lim.points[:, 0], 5.0) and np.allclose(lim.points[[0, -1], 1], [5.0, -5.0], atol=1e-9)
    assert np.allclose(down.points[:, 0], -down.points[:, 1], atol=1e-4)
    assert np.allclose(back.points[:, 0], back.points[:, 1], atol=1e-4)
    (mr,) = m.multiple_root_points
    assert np.allclose(mr.point, [0.0, 0.0], atol=1e-3) and np.max(np.abs(mr.roots)) < 2e-3
    assert np.allclose(back.points[-1], [2.0, 2.0])
    with open(REF / "taylor_example2_table3.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    table = np.array([[float(r["x1"]), float(r["x2"])] for r in rows])
    on_lines = np.abs(np.abs(table[:, 1]) - table[:, 0]) < 1e-12  # (2.6, -2.6) is misprinted but on the line
    d = distances_to_polylines(table[on_lines], [s.points for s in m.boundary if s.crossing != "limit"])
    assert np.max(d) < 1e-4


def test_fighter_map_lies_on_and_covers_the_exact_boundary(map_fighter, check_fighter):
    """The issue's acceptance test over |Cnb|, |Clb| <= 0.3: every traced point within 0.002
    of the exact (Routh-Hurwitz) boundary, no stretch of exact boundary farther than 0.01
    from the trace, each traced point's crossing kind that of the exact boundary there,
    and at least 20x fewer solves than an eigenvalue grid of 0.002 accuracy."""
    m, v = map_fighter, check_fighter
    assert m.closed
    assert v.max_distance <= 0.002
    assert v.coverage_gap <= 0.01
    assert v.kind_mismatches == 0
    assert v.exact.points.shape[0] > 200
    assert m.solves * 20 <= brute_force_grid_solves(LIMITS_F, 0.002 / 0.6)


def test_fighter_map_marks_the_origin_and_names_the_modes(fighter_eq, map_fighter):
    """Fig. 11: "the origin represents a multiple root point" -- the map's one multiple-root
    point is within 0.002 of the origin and within 2e-4 of the exact double zero root
    (F_0 = F_1 = 0, solved from the affine coefficients); the boundary to its right is the
    spiral (a real root, on F_0 = 0) and to its left the Dutch roll (a complex pair)."""
    m = map_fighter
    (mr,) = m.multiple_root_points
    assert np.hypot(*mr.point) <= 0.002

    def coeffs(cn, cl):
        return fighter_eq.coefficients(fighter_eq.point({"Cnb": cn, "Clb": cl}))

    c0, cx, cy = coeffs(0.0, 0.0), coeffs(1.0, 0.0) - coeffs(0.0, 0.0), coeffs(0.0, 1.0) - coeffs(0.0, 0.0)
    double = np.linalg.solve([[cx[0], cy[0]], [cx[1], cy[1]]], -c0[:2])
    assert np.hypot(*(mr.point - double)) <= 2e-4
    assert np.sort(np.abs(mr.roots))[1] < 0.01  # two roots near zero
    modes = {(s.crossing, s.mode) for s in m.boundary}
    assert modes == {("real", "spiral"), ("complex", "dutch_roll"), ("limit", None)}
    for s in m.boundary:
        if s.mode == "spiral":
            f0 = np.array([coeffs(*p)[0] for p in s.points])
            assert np.max(np.abs(f0)) < 1e-6 and np.all(s.points[:, 0] >= mr.point[0] - 1e-9)
        if s.mode == "dutch_roll":
            assert np.all(s.points[:, 0] <= mr.point[0] + 1e-9)
            assert np.all(s.frequency_rad_s[1:-1] > 0)


def test_lines_inside_the_fighter_region(fighter_eq, map_fighter, check_fighter):
    """Sec. 4.3, Figs. 12-13: constant-lambda lines of real roots and constant damping
    (real part) and frequency (imaginary part) lines of the complex pair, each through a
    seed on Cl_beta = -0.157; at every line point some root of G (solved) has the line's
    value within twice the map's tolerance (0.014 1/s or rad/s: the followed root's error
    is held to one tolerance, plus the step's linearization), and every point is inside
    the exact stable region or within 0.002 of its boundary."""
    m = map_fighter
    kinds = {ln.kind for ln in m.lines}
    assert kinds == {"lambda", "damping", "frequency"}
    boundary = [s.points for s in m.boundary if s.crossing != "limit"]
    for ln in m.lines:
        assert ln.points.shape[0] >= 3
        assert ln.seed[1] == pytest.approx(-0.157)
        for p in ln.points[:: max(1, len(ln.points) // 6)]:
            lam = fighter_eq.roots(fighter_eq.point({"Cnb": p[0], "Clb": p[1]}))
            part = lam.imag if ln.kind == "frequency" else lam.real
            if ln.kind == "lambda":
                part = np.where(np.abs(lam.imag) < 1e-9, lam.real, np.inf)
            assert np.min(np.abs(part - ln.level)) <= 2 * m.tolerance, (ln.kind, ln.level, p)
            inside = np.all(lam.real < 0)
            assert inside or distances_to_polylines(p[None], boundary)[0] <= 0.002


def test_example_two_lines_of_constant_damping_and_lambda():
    """Fig. 4: a constant-damping line through the base point (3, 2) keeps Re lambda = -0.5,
    i.e. x1 - x2 = 1 (Eq. 89); constant-lambda lines of the real roots keep a root at the
    level (G(level) = 0 along them). Checked to 1e-3."""
    eq = example_two()
    m = stability_map(eq, "x1", "x2", (-5, 5, -5, 5), lines=("damping", "lambda"), line_count=6)
    damping = [ln for ln in m.lines if ln.kind == "damping"]
    assert damping and all(ln.points.shape[0] > 3 for ln in damping)
    for ln in damping:
        # Re lambda = -(x1 - x2)/2 for a complex pair
        assert np.allclose(-(ln.points[:, 0] - ln.points[:, 1]) / 2, ln.level, atol=1e-3)
    lam_lines = [ln for ln in m.lines if ln.kind == "lambda"]
    assert lam_lines
    for ln in lam_lines:
        g = ln.level**2 + (ln.points[:, 0] - ln.points[:, 1]) * ln.level + 0.25 * ln.points.sum(axis=1)
        assert np.max(np.abs(g)) < 1e-3


def test_dual_direction_corner():
    """Figs. 6-7 (two different roots with zero real part at one point): for
    G = (lambda + x)(lambda^2 + y lambda + 1) the region is x > 0, y > 0; the trace runs up
    x = 0 (the real root), around the limits, back along y = 0 (the complex pair) and at
    the corner (0, 0), where lambda = 0 and lambda = +-j are both on the axis, turns right
    onto x = 0 again: one corner there (1e-9), no multiple root, closed, exact to 1e-9."""
    eq = CharacteristicEquation.from_coefficients(
        lambda x: (x[0], x[0] * x[1] + 1, x[0] + x[1], np.ones_like(x[0])), ("x", "y"), (1.0, 1.0))
    m = stability_map(eq, "x", "y", (-2, 2, -2, 2))
    assert m.closed and not m.multiple_root_points
    assert [s.crossing for s in m.boundary] == ["real", "limit", "complex", "real"]
    (corner,) = m.corner_points
    assert np.allclose(corner, 0.0, atol=1e-9)
    v = verify_stability_map(eq, m)
    assert v.max_distance < 1e-9 and v.coverage_gap < 1e-9 and v.kind_mismatches == 0


def test_curved_boundary_stays_in_the_zone():
    """Fig. 9's boundary zone on a curved boundary: G = lambda^2 + (1 - x^2 - y^2) lambda + 1
    is stable inside the unit circle; every traced point lies within the zone (1/300 of the
    4-wide limits) of the circle and the trace covers it (no gap beyond the zone)."""
    eq = CharacteristicEquation.from_coefficients(
        lambda x: (np.ones_like(x[0]), 1 - x[0] ** 2 - x[1] ** 2, np.ones_like(x[0])), ("x", "y"), (0.2, 0.1))
    m = stability_map(eq, "x", "y", (-2, 2, -2, 2))
    assert m.closed and [s.crossing for s in m.boundary] == ["complex"]
    pts = m.boundary[0].points
    assert np.max(np.abs(np.hypot(pts[:, 0], pts[:, 1]) - 1.0)) <= 4.0 / 300
    angles = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    circle = np.column_stack([np.cos(angles), np.sin(angles)])
    assert np.max(distances_to_polylines(circle, [pts])) <= 4.0 / 300


def test_stacked_maps_are_maps_at_each_third_value(fighter_eq):
    """Sec. 4.4: a 3-D region as 2-D maps at values of a third parameter (Cn_r); each map is
    closed, holds its Cn_r among the fixed values, and a less damped yaw (Cn_r = -0.3)
    moves the Dutch-roll boundary: its first point P1 differs."""
    st = stacked_stability_maps(fighter_eq, "Cnb", "Clb", "Cnr", [-0.606, -0.3], LIMITS_F)
    assert [mp.fixed["Cnr"] for mp in st.maps] == [-0.606, -0.3]
    assert all(mp.closed for mp in st.maps)
    assert abs(st.maps[0].first_point[0] - st.maps[1].first_point[0]) > 1e-3
    with pytest.raises(UsageError, match="must differ"):
        stacked_stability_maps(fighter_eq, "Cnb", "Clb", "Clb", [0.0], LIMITS_F)


def test_unstable_base_and_all_stable_rectangle():
    """An unstable base point (1, 2) finds the region along +x1 (P1 = (2, 2)) and traces
    the same boundary; a rectangle entirely inside the region (x1 in [2.5, 5],
    |x2| <= 2) is all limit line, closed, without a P1; an unstable base with no stable
    point on its abscissa is a usage error that says so."""
    eq = example_two()
    eq_u = CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (1.0, 2.0))
    mu = stability_map(eq_u, "x1", "x2", (-5, 5, -5, 5))
    assert not mu.base_stable and mu.closed and np.allclose(mu.first_point, [2.0, 2.0], atol=1e-9)
    assert [s.crossing for s in mu.boundary] == ["complex", "limit", "real", "complex"]
    inside = stability_map(eq, "x1", "x2", (2.5, 5.0, -2.0, 2.0))
    assert inside.first_point is None and inside.closed
    assert {s.crossing for s in inside.boundary} == {"limit"}
    eq_far = CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (-3.0, 2.0))
    with pytest.raises(UsageError, match="unstable and no stable point"):
        stability_map(eq_far, "x1", "x2", (-4.0, 1.0, -5.0, 5.0))


def test_map_argument_errors(fighter_eq):
    """Bad names, limits and line kinds are one-line errors naming what is allowed."""
    with pytest.raises(UnknownNameError, match="allowed: CYb, CYp"):
        stability_map(fighter_eq, "Cnb", "Cmq", LIMITS_F)
    with pytest.raises(UsageError, match="two different parameters"):
        stability_map(fighter_eq, "Cnb", "Cnb", LIMITS_F)
    with pytest.raises(UsageError, match="XMIN < XMAX"):
        stability_map(fighter_eq, "Cnb", "Clb", (0.3, -0.3, -0.3, 0.3))
    with pytest.raises(UsageError, match="must lie inside the limits"):
        stability_map(fighter_eq, "Cnb", "Clb", (0.1, 0.3, -0.3, 0.3))
    with pytest.raises(UsageError, match="unknown line kind 'ratio'"):
        stability_map(fighter_eq, "Cnb", "Clb", LIMITS_F, lines=("ratio",))
