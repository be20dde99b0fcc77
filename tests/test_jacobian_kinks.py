"""Kink-aware steps (jsblin.jacobian.adaptive_jacobian) on functions whose derivatives are
known in closed form: piecewise-linear functions with one kink (a table breakpoint, an
abs(), an asymmetric travel) plus a smooth part, and smooth functions.

The expected values are the exact one-sided derivatives at the centre, written here; the
criterion of issue 12 is checked as stated there: no entry differs from the local
derivative by more than 2 % of its size unless its error estimate says at least half as
much.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from jsblin.jacobian import (
    MAX_HALVINGS,
    adaptive_jacobian,
    jacobian_with_error,
    one_sided_derivative,
)

EPS = np.finfo(float).eps


def _kinked(a: float, jump: float, c: float, b: float, w: float):
    """f(x) = a x + jump max(x - c, 0) + b sin(w x), and its left and right slopes at 0."""
    def f(x):
        return np.array([a * x[0] + jump * max(x[0] - c, 0.0) + b * math.sin(w * x[0])])

    smooth = a + b * w
    left = smooth + (jump if c < 0 else 0.0)
    right = smooth + (jump if c <= 0 else 0.0)
    return f, left, right


def _criterion_holds(value: float, error: float, locals_: list[float], floor: float = 1e-12) -> bool:
    """Issue 12: |value - local| <= 2 % of |local| (+ rounding) or the estimate is at least half
    of it; at a kink at the trim either side counts as the local derivative."""
    miss = min(abs(value - s) for s in locals_)
    size = min(abs(s) for s in locals_)
    return miss <= 0.02 * size + floor or error >= 0.5 * miss


@settings(max_examples=400, deadline=None)
@given(h=st.floats(1e-3, 1.0), where=st.floats(-3.0, 3.0), closeness=st.sampled_from([1.0, 1e-1, 1e-3, 1e-6]),
       a=st.floats(-2.0, 2.0), jump=st.floats(-2.0, 2.0), b=st.floats(-1.0, 1.0), wh=st.floats(0.0, 0.2),
       points=st.sampled_from([3, 5, 7]))
def test_criterion_holds_with_a_kink_anywhere_in_or_near_the_stencil(h, where, closeness, a, jump, b, wh, points):
    """A kink anywhere within 3 h of the centre (down to 1e-6 h from it): the value is within 2 %
    (+ 1e-12) of the exact slope on the centre's side (either at c = 0) or its estimate is >= half the miss."""
    c = where * closeness * h
    f, left, right = _kinked(a, jump, c, b, wh / h)
    assume(max(abs(left), abs(right)) > 1e-3)
    est = adaptive_jacobian(f, [0.0], [h], points)
    value, error = float(est.value[0, 0]), float(est.error[0, 0])
    sides = [left] if c > 0 else [right] if c < 0 else [left, right]
    assert _criterion_holds(value, error, sides), (value, error, sides, est.columns[0])


def test_same_stencil_estimate_misses_the_straddled_kink_the_adaptive_steps_do_not():
    """Slopes 0.5 | 1.5 with the kink at -0.2 h: by hand D5 = 1.5 - (6 - 1.4)/12 and |D5 - D3| = 0.2/12
    (1e-12); the adaptive value is the local 1.5 within 1e-12, at a recorded smaller step."""
    h = 0.1
    f, left, right = _kinked(0.5, 1.0, -0.2 * h, 0.0, 0.0)
    old = jacobian_with_error(f, [0.0], [h], 5)
    assert old.value[0, 0] == pytest.approx(1.5 - (6 - 7 * 0.2) / 12, abs=1e-12)
    assert old.error[0, 0] == pytest.approx(0.2 / 12, abs=1e-12)
    new = adaptive_jacobian(f, [0.0], [h], 5)
    rec = new.columns[0]
    assert new.value[0, 0] == pytest.approx(right, abs=1e-12)
    assert new.error[0, 0] < 1e-12
    assert rec.halvings >= 1 and rec.step == h / 2 ** rec.halvings and rec.reason
    assert not rec.kink_at_trim and rec.formula == "central-5"


@pytest.mark.parametrize("c_over_h", [0.0, 1e-9, -1e-7])
def test_kink_at_the_trim_reports_both_slopes_and_their_mean(c_over_h):
    """A kink at (or within 1e-7 h of) the centre: kink_at_trim, slopes the exact 0.5 and 1.5, value
    their mean 1.0 and error 0.5, all within 1e-6 (the kink's offset times the jump over the step)."""
    h = 0.05
    f, left, right = _kinked(0.5, 1.0, c_over_h * h, 0.0, 0.0)
    est = adaptive_jacobian(f, [0.0], [h], 5)
    rec = est.columns[0]
    assert rec.kink_at_trim and rec.formula == "mean-of-one-sided-3"
    assert rec.left_slope[0] == pytest.approx(0.5, abs=1e-6)
    assert rec.right_slope[0] == pytest.approx(1.5, abs=1e-6)
    assert est.value[0, 0] == pytest.approx(1.0, abs=1e-6)
    assert est.error[0, 0] == pytest.approx(0.5, abs=1e-6)
    assert rec.left_right_max_rel_diff() == pytest.approx(1.0 / 1.5, abs=1e-5)


@settings(max_examples=200, deadline=None)
@given(x0=st.lists(st.floats(-1.0, 1.0), min_size=1, max_size=3), scale=st.floats(0.5, 5.0),
       hh=st.floats(1e-4, 1e-2), points=st.sampled_from([3, 5, 7]))
def test_smooth_functions_keep_todays_result_without_refinement(x0, scale, hh, points):
    """Smooth f, steps 1e-4..1e-2: base steps kept, value bit for bit jacobian_with_error's, one extra
    evaluation (the centre), estimate within 1e-5 of the entry of today's (the O(h^3) side spread)."""
    x = np.array(x0)
    n = x.size
    W = np.linspace(0.3, 1.1, 2 * n).reshape(2, n)

    def f(z):
        return np.array([scale * (2.0 * z.sum() + np.sin(W[0] @ z)), np.exp(0.5 * (W[1] @ z)) + 3.0 * z[0]])

    steps = np.full(n, hh)
    new = adaptive_jacobian(f, x, steps, points)
    old = jacobian_with_error(f, x, steps, points)
    np.testing.assert_array_equal(new.value, old.value)
    assert all(r.halvings == 0 and r.reason == "" and not r.kink_at_trim for r in new.columns)
    assert new.evaluations == old.evaluations + 1
    assert np.all(np.abs(new.error - old.error) <= 1e-5 * np.abs(old.value) + 1e-12)


def test_a_column_at_the_end_of_its_range_is_one_sided_and_never_leaves_it():
    """At its lower bound f is evaluated only inside the range, by the forward 3-point formula of the
    travel ends (exactly one_sided_derivative's), 1 within 1e-12 on x^2 + x; an unbounded column stays central."""
    seen = []

    def f(z):
        seen.append(z.copy())
        return np.array([z[0] ** 2 + z[0] + 2.0 * z[1]])

    h = np.array([0.01, 0.01])
    est = adaptive_jacobian(f, [0.0, 0.3], h, 5, lower=[0.0, -np.inf], upper=[1.0, np.inf])
    assert min(p[0] for p in seen) >= 0.0
    rec = est.columns[0]
    assert rec.formula == "forward-3" and rec.step == 0.01 and rec.reason == ""
    f0, f1, f2 = f(np.array([0.0, 0.3])), f(np.array([0.01, 0.3])), f(np.array([0.02, 0.3]))
    assert est.value[0, 0] == one_sided_derivative(f0, f1, f2, 0.01, +1)[0][0]
    assert est.value[0, 0] == pytest.approx(1.0, abs=1e-12)
    assert est.columns[1].formula == "central-5" and est.value[0, 1] == pytest.approx(2.0, abs=1e-12)


def test_a_kink_inside_a_one_sided_stencil_halves_its_step():
    """At the upper bound, slope 2 on [1 - 0.3 h, 1] and 0 below: halving the backward formula until
    two step sizes agree gives the local slope 2 within 1e-12."""
    h = 0.01
    def f(z):
        return np.array([2.0 * max(z[0] - (1.0 - 0.3 * h), 0.0)])

    est = adaptive_jacobian(f, [1.0], [h], 5, lower=[0.0], upper=[1.0])
    rec = est.columns[0]
    assert rec.formula == "backward-3" and rec.halvings >= 1
    assert est.value[0, 0] == pytest.approx(2.0, abs=1e-12)


def test_unresolved_column_says_so_and_keeps_a_large_estimate():
    """A jump at 1e-6 h from the centre: after MAX_HALVINGS halvings the reason says it is not smooth and
    the estimate is at least half the miss from the centre side's slope 1."""
    h = 0.1

    def f(z):
        return np.array([z[0] + (1.0 if z[0] > 1e-6 * h else 0.0)])

    est = adaptive_jacobian(f, [0.0], [h], 5)
    rec = est.columns[0]
    assert rec.halvings == MAX_HALVINGS and "not smooth down to" in rec.reason and not rec.kink_at_trim
    assert est.error[0, 0] >= 0.5 * abs(est.value[0, 0] - 1.0)


@pytest.mark.parametrize("c_over_h", [0.3, 0.5, -0.7, 1.2])
def test_a_weak_kink_off_the_trim_is_not_called_a_kink_at_the_trim(c_over_h):
    """A 1 % slope change at 0.3..1.2 h from the centre (a DHC6-like table breakpoint) is not a
    kink at the trim; the value misses the centre side's exact slope by at most 2 x its estimate
    (the docstring's single-kink bound) and 0.2 % (twice the side tolerance)."""
    h = 0.1
    f, left, right = _kinked(1.0, 0.01, c_over_h * h, 0.0, 0.0)
    est = adaptive_jacobian(f, [0.0], [h], 5)
    local = left if c_over_h > 0 else right
    miss = abs(est.value[0, 0] - local)
    assert not est.columns[0].kink_at_trim
    assert miss <= 2.0 * est.error[0, 0] + 1e-12 and miss <= 2e-3 * abs(local)


def test_batched_evaluation_gives_the_same_result():
    """batched=True (all points of a round in one call) gives bit-identical values, errors and
    records to point-by-point calls, on a function with a kink in one column and a bound in
    another."""
    def fb(X):
        X = np.atleast_2d(X)
        return np.column_stack([X[:, 0] + 0.3 * np.maximum(X[:, 0] - 0.004, 0.0) + X[:, 1] ** 2,
                                np.sin(X[:, 1]) + np.abs(X[:, 2])])

    x0, h = np.array([0.0, 0.2, 0.0]), np.array([0.01, 0.01, 0.01])
    kw = dict(lower=[-np.inf, -np.inf, 0.0], upper=[np.inf, np.inf, 1.0])
    a = adaptive_jacobian(lambda x: fb(x)[0], x0, h, 5, **kw)
    b = adaptive_jacobian(fb, x0, h, 5, batched=True, **kw)
    np.testing.assert_array_equal(a.value, b.value)
    np.testing.assert_array_equal(a.error, b.error)
    assert [(r.step, r.formula) for r in a.columns] == [(r.step, r.formula) for r in b.columns]
    assert a.columns[0].halvings >= 1 and a.columns[2].formula == "forward-3"


@settings(max_examples=60, deadline=None)
@given(c_over_h=st.floats(0.05, 1.95) | st.floats(-1.95, -0.05), jump=st.floats(0.2, 3.0),
       a=st.floats(-2.0, 2.0))
def test_a_kink_near_the_trim_is_bounded_by_the_rough_stencil(c_over_h, jump, a):
    """A kink at c inside the base stencil (+-2 h) but off the centre, in the first of two rows
    (the second is smooth): the last stencil that was not smooth reaches it and the accepted
    one does not (|c| <= 2 rough_step exactly; |c| >= 2 step within 1 %, as the smoothness
    test lets a kink that close to the stencil's end pass; an unresolved column has
    rough_step = step), and its backward and forward slopes differ in the kinked row (by more
    than 1e-6 of the slope) and not in the smooth one (within 1e-9 of its slope)."""
    h = 0.1
    c = c_over_h * h

    def f(x):
        return np.array([a * x[0] + jump * max(x[0] - c, 0.0), 0.7 * x[0]])

    rec = adaptive_jacobian(f, [0.0], [h], points=5).columns[0]
    assume(not rec.kink_at_trim)
    assert rec.halvings > 0 and rec.rough_step is not None
    if rec.rough_step > rec.step:
        assert 2.0 * rec.step * 0.99 <= abs(c)
    assert abs(c) <= 2.0 * rec.rough_step * (1 + 1e-12)
    left, right = rec.rough_left_slope, rec.rough_right_slope
    assert abs(right[0] - left[0]) > 1e-6 * max(abs(left[0]), abs(right[0]))
    assert abs(right[1] - left[1]) <= 1e-9 * 0.7
