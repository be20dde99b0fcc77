"""Root movement: Eq. 20-21 tangents, Eq. 29-30 errors, the step rule, multiple roots.

Independent computations: roots solved by numpy (``np.roots``) and their finite
differences; the closed-form multiple root of AEDC-TR-75 Example I, x1 = (5 + sqrt 17)/2
(the discriminant (x1 - 2)^2 - (x1 + 2) of G = lambda^2 + (x1 - 2) lambda + 0.25 (x1 + 2)).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from jsblin.errors import UsageError
from jsblin.stability.locus import root_locus
from jsblin.stability.movement import (
    RootSolver,
    StepController,
    collision_risk,
    error_estimates,
    march,
    match_roots,
    tangent_matrix,
)
from jsblin.stability.polynomial import CharacteristicEquation

X_STAR = (5 + np.sqrt(17)) / 2  # Example I's multiple root in x1 (x2 = 2), lambda = -(x1 - 2)/2


def example_one() -> CharacteristicEquation:
    return CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (3.0, 2.0))


roots_strategy = st.lists(st.complex_numbers(max_magnitude=3.0, allow_nan=False, allow_infinity=False),
                          min_size=1, max_size=4)


def _poly_from(roots: list[complex]) -> np.ndarray:
    lam = list(roots) + [np.conj(r) for r in roots if abs(r.imag) > 1e-3]
    lam = [r.real if abs(r.imag) <= 1e-3 else r for r in lam]
    return np.real(np.poly(lam))[::-1], np.array(lam, dtype=complex)


@settings(max_examples=80, deadline=None)
@given(roots_strategy)
def test_error_estimates_vanish_for_exact_roots(roots):
    """Eq. 22-23: the product and sum of a polynomial's own roots match its coefficients."""
    f, lam = _poly_from(roots)
    e = error_estimates(f, lam)
    scale = max(1.0, float(np.max(np.abs(lam)))) ** len(lam)
    assert e.product_error <= 1e-10 * scale
    assert e.sum_error <= 1e-10 * max(1.0, float(np.max(np.abs(lam)))) * len(lam)


@settings(max_examples=60, deadline=None)
@given(roots_strategy, st.floats(-3.0, 3.0), st.floats(1e-3, 0.1))
def test_error_estimates_see_a_moved_root(roots, real_root, delta):
    """Moving one real root by delta: the Eq. 29 error is delta times the product of the
    other roots, the Eq. 30 error is delta, and the control error (in root units) is delta,
    each to 1e-9 relative (round-off of np.poly)."""
    f, lam = _poly_from([complex(real_root, 0.0)] + roots)
    i = 0  # the real root
    others = abs(np.prod(np.delete(lam, i)))
    moved = lam.copy()
    moved[i] += delta
    e = error_estimates(f, moved)
    scale = max(1.0, float(np.max(np.abs(lam)))) ** len(lam)
    assert e.product_error == pytest.approx(delta * others, rel=1e-6, abs=1e-10 * scale)
    assert e.sum_error == pytest.approx(delta, rel=1e-9, abs=1e-12 * len(lam))
    assert e.control_error == pytest.approx(delta, rel=1e-9, abs=1e-12 * len(lam))


@settings(max_examples=40, deadline=None)
@given(st.floats(-2.0, 2.0), st.floats(0.2, 2.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_tangent_matrix_against_finite_differences(a, b, c, d):
    """Eq. 20 for G = lambda^2 + (x1 + c x2) lambda + (x1 x2 + d): d lambda/dx against
    central differences of np.roots (step 1e-6), where the roots are at least 0.1 apart: near a
    double root lambda''' grows as (separation)^-5, and at 0.01 apart the differences' own
    h^2 lambda'''/6 error (2e-3) passed the 1e-5 relative tolerance."""
    eq = CharacteristicEquation.from_coefficients(lambda x: (x[0] * x[1] + d, x[0] + c * x[1], np.ones_like(x[0])),
                                                  ("x1", "x2"), (a, b))
    x = eq.base_values
    lam = eq.roots(x)
    assume(abs(lam[0] - lam[1]) > 0.1)
    t = tangent_matrix(eq, x, lam)
    h = 1e-6
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        up = match_roots(lam, eq.roots(x + e))
        dn = match_roots(lam, eq.roots(x - e))
        assert np.allclose(t[:, j], (up - dn) / (2 * h), atol=1e-5 * max(1.0, float(np.max(np.abs(t)))))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=40))
def test_step_rule_needs_two_equal_verdicts(verdicts):
    """p. 16-17: the step changes only after two equal verdicts in a row (halved after two
    excessive errors, doubled after two acceptable ones) and the count restarts after a
    change; so alternating verdicts never change it (no racing)."""
    ctrl = StepController(1.0, tolerance=1.0, min_step=2.0**-30, max_step=2.0**30)
    step, last = 1.0, None
    for bad in verdicts:
        assert ctrl.update(2.0 if bad else 0.5) is bad
        if last is not None and last == bad:
            step = step / 2 if bad else step * 2
            last = None
        else:
            last = bad
        assert ctrl.step == step
    alternating = StepController(1.0, tolerance=1.0, min_step=1e-3, max_step=1e3)
    for k in range(20):
        alternating.update(2.0 if k % 2 else 0.5)
    assert alternating.step == 1.0
    with pytest.raises(UsageError):
        StepController(1.0, tolerance=0.0, min_step=0.1, max_step=1.0)


def test_collision_risk_only_for_approaching_roots():
    """A pair closing in (a conjugate pair moving to the real axis) is at risk when its
    predicted move exceeds half its gap; the same move apart is not."""
    lam = np.array([-1 + 0.1j, -1 - 0.1j, -3.0])
    closing = np.array([-0.08j, 0.08j, 0.0])
    assert collision_risk(lam, closing)[:2].all()
    assert not collision_risk(lam, -closing).any()
    assert not collision_risk(lam, closing / 4).any()


def test_automatic_march_restarts_past_the_multiple_root():
    """Example I from x1 = 3 up, step 0.1, tolerance 0.1 (the report's Fig. 1 settings):
    the roots turn real first at a re-solved point between the multiple root x1 = 4.5616
    and 4.9 (the report: x1 = 4.7), the multiple root is located to 1e-3 in x1 and
    lambda, and the steps grow by doubling (0.1, 0.1, 0.2, ...)."""
    eq = example_one()
    mv = march(eq, eq.base_values, np.array([1.0, 0.0]), length=2.2, step=0.1, tolerance=0.1)
    real = np.all(np.abs(mv.roots.imag) < 1e-12, axis=1)
    k = int(np.argmax(real))
    assert X_STAR < 3.0 + mv.s[k] <= 4.9 and mv.resolved[k]
    assert mv.steps[1:4].tolist() == pytest.approx([0.1, 0.1, 0.2])
    (mr,) = mv.multiple_roots
    assert mr.point[0] == pytest.approx(X_STAR, abs=1e-3)
    assert mr.root.real == pytest.approx(-(X_STAR - 2) / 2, abs=1e-3)
    # the moved roots stay within the tolerance of the solved ones wherever not re-solved
    exact = np.array([match_roots(r, eq.roots(x)) for r, x in zip(mv.roots, mv.points)])
    assert np.max(np.abs(mv.roots - exact)) < 0.1


def test_one_solver_counts_the_solves_of_several_marches():
    """A RootSolver shared by two marches of Example I counts every solve once: its count is
    the sum of the marches' own ``solves`` (exact), and its roots are numpy's roots of G (1e-12)."""
    eq = example_one()
    solver = RootSolver(eq)
    x = np.array([3.0, 2.0])
    assert np.allclose(np.sort_complex(solver.solve(x)), np.sort_complex(np.roots([1.0, 1.0, 1.25])), atol=1e-12)
    a = march(eq, x, np.array([1.0, 0.0]), length=4.0, tolerance=1e-3, solver=solver)
    b = march(eq, x, np.array([0.0, -1.0]), length=1.0, tolerance=1e-3, solver=solver)
    assert a.solves > 0 and b.solves > 0
    assert solver.count == 1 + a.solves + b.solves


def test_root_locus_of_example_one_decreasing():
    """Fig. 2 / Table 2 (x1 decreasing from 3): the first crossing into instability is the
    complex pair at x1 = x2 = 2 (Re lambda = -(x1 - x2)/2), root +j (G = lambda^2 + 1), to
    1e-9; the multiple root on the way is at x1 = (5 - sqrt 17)/2 = 0.4384, lambda = 0.7808."""
    eq = example_one()
    loc = root_locus(eq, "x1", value_range=(0.1, 5.2), step=0.1, tolerance=0.1)
    down = [b for b in loc.branches if b.direction < 0][0]
    assert down.values[-1] == pytest.approx(0.1) and down.end == "range"
    c = down.first_unstable
    assert c.kind == "complex" and c.value == pytest.approx(2.0, abs=1e-9)
    assert c.root == pytest.approx(1j, abs=1e-9)
    (mr,) = down.multiple_roots
    x_low = (5 - np.sqrt(17)) / 2
    assert mr.point[0] == pytest.approx(x_low, abs=1e-3) and mr.root.real == pytest.approx(-(x_low - 2) / 2, abs=1e-3)
    assert loc.zeros == pytest.approx([-0.25])  # Eq. 37: H = lambda + 0.25
    up = [b for b in loc.branches if b.direction > 0][0]
    assert up.first_unstable is None and up.values[-1] == pytest.approx(5.2)
    # the exact locus beside the approximation: G's roots at x1 = 5.2, lambda^2 + 3.2 lambda + 1.8
    assert np.allclose(np.sort_complex(up.exact_roots[-1]), np.sort(np.roots([1, 3.2, 1.8])), atol=1e-12)


def test_root_locus_ends_near_the_zeros_without_a_range():
    """Without a range the increasing branch runs until a root is within the zero radius
    of the zero -0.25 (Eq. 24, 37), the other root having gone towards -infinity."""
    eq = example_one()
    loc = root_locus(eq, "x1", step=0.1, tolerance=0.1, zero_radius=0.01)
    up = [b for b in loc.branches if b.direction > 0][0]
    assert up.end == "zeros"
    last = up.roots[-1]
    assert np.min(np.abs(last + 0.25)) <= 0.01
    assert np.min(last.real) < -20


def test_root_locus_rejects_a_range_without_the_base_value():
    """The range must contain the base value (one line naming it)."""
    with pytest.raises(UsageError, match="base value 3"):
        root_locus(example_one(), "x1", value_range=(3.5, 5.0))
