"""Routh-Hurwitz regions, exact boundaries and distances (the verification side of the maps).

Independent computations: numpy's roots (np.roots) for stability; the Hurwitz minor
Delta_3 = a1 (a2 a3 - a1) - a0 a3^2 of a monic quartic, written out by hand; Example II's
boundary lines x1 = x2 and x1 = -x2 (F_1 = 0 with F_0 > 0, F_0 = 0 with F_1 > 0).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.stability.routh import (
    brute_force_grid_solves,
    distances_to_polylines,
    exact_boundary,
    hurwitz_minors,
    routh_hurwitz_grid,
    routh_hurwitz_stable,
)

complex_roots = st.lists(st.complex_numbers(max_magnitude=4.0, allow_nan=False, allow_infinity=False),
                         min_size=1, max_size=5)


@settings(max_examples=80, deadline=None)
@given(complex_roots, st.floats(0.2, 3.0))
def test_routh_hurwitz_agrees_with_the_roots(roots, lead):
    """All Hurwitz minors > 0 exactly when every root has Re < 0 (roots kept 1e-2 off the
    imaginary axis so round-off cannot decide), for any positive leading coefficient."""
    lam = list(roots) + [np.conj(r) for r in roots if abs(r.imag) > 1e-6]
    lam = np.array([complex(r.real, 0.0) if abs(r.imag) <= 1e-6 else r for r in lam])
    assume(np.all(np.abs(lam.real) > 1e-2))
    f = lead * np.real(np.poly(lam))[::-1]
    assert bool(routh_hurwitz_stable(f)) == bool(np.all(lam.real < 0))
    assert bool(routh_hurwitz_stable(-f)) == bool(np.all(lam.real < 0))  # sign of G is irrelevant


def test_quartic_minors_by_hand():
    """For lambda^4 + a3 lambda^3 + a2 lambda^2 + a1 lambda + a0: Delta_1 = a3,
    Delta_2 = a3 a2 - a1, Delta_3 = a1 (a2 a3 - a1) - a0 a3^2, Delta_4 = a0 Delta_3."""
    a0, a1, a2, a3 = 0.3, 1.1, 2.5, 0.9
    m = hurwitz_minors(np.array([a0, a1, a2, a3, 1.0]))
    d3 = a1 * (a2 * a3 - a1) - a0 * a3**2
    assert np.allclose(m, [a3, a3 * a2 - a1, d3, a0 * d3], rtol=1e-12)


def _example_two() -> CharacteristicEquation:
    return CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (3.0, 2.0))


def test_exact_boundary_of_example_two():
    """Exact boundary points of Example II within |x| <= 5: every one on x1 = x2 (named
    complex) or on x1 = -x2 (named real), to 1e-9; both lines are found, and the grid's
    stable nodes are those with x1 > |x2| (away from the lines)."""
    eq = _example_two()
    grid = routh_hurwitz_grid(eq, "x1", "x2", (-5, 5, -5, 5), spacing=1 / 50)
    xx, yy = np.meshgrid(grid.x, grid.y)
    clear = np.abs(np.abs(yy) - xx) > 1e-9
    assert np.array_equal(grid.stable[clear], (xx > np.abs(yy))[clear])
    ex = exact_boundary(eq, "x1", "x2", (-5, 5, -5, 5), spacing=1 / 50)
    p = ex.points
    upper = ex.kinds == "complex"
    lower = ex.kinds == "real"
    assert upper.sum() > 20 and lower.sum() > 20 and np.all(upper | lower | (np.abs(p).max(axis=1) < 1e-6))
    assert np.allclose(p[upper, 0], p[upper, 1], atol=1e-9)
    assert np.allclose(p[lower, 0], -p[lower, 1], atol=1e-9)
    assert np.all(p[:, 0] >= -1e-9)


def test_distances_to_polylines_by_hand():
    """Point-to-polyline distances on a unit L-shape (worked by hand)."""
    line = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    pts = np.array([[0.5, 0.2], [2.0, 0.5], [-1.0, 0.0], [1.5, 2.0]])
    assert np.allclose(distances_to_polylines(pts, [line]), [0.2, 1.0, 1.0, np.hypot(0.5, 1.0)])


def test_brute_force_grid_size():
    """An eigenvalue grid that places the boundary within 0.002 on a 0.6-wide square needs
    a 0.004 spacing: 151 x 151 = 22801 nodes."""
    assert brute_force_grid_solves((-0.3, 0.3, -0.3, 0.3), 1 / 300) == 151 * 151
    with pytest.raises(ValueError):
        brute_force_grid_solves((0, 1, 0, 1), 0.0)
