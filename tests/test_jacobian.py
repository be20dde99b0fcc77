"""JACMAT (TM-78710 Eq. 8-10, Appendix A) and its error estimate.

Expected values come from hand derivations written here: exact derivatives of
polynomials, the truncation error of each formula on the first monomial it does not
differentiate exactly, and the hand-written Jacobian of a longitudinal point-mass
aircraft.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin.errors import UsageError
from jsblin.jacobian import (
    ErrorFlag,
    JacobianEstimate,
    flag_large_errors,
    jacmat,
    jacobian_with_error,
    stencil,
)

EPS = np.finfo(float).eps

# JACMAT's DATA statements, transcribed independently from the Appendix A listing:
# R are increments added in turn to XNOM(J) (never reset inside the K loop).
LISTING = {
    3: ([-1, 2], [-1, 1], 2),
    5: ([-2, 1, 2, 1], [1, -8, 8, -1], 12),
    7: ([-3, 1, 1, 2, 1, 1], [-1, 9, -45, 45, -9, 1], 60),
}


# ----------------------------------------------------------------- stencils


@pytest.mark.parametrize("points", [3, 5, 7])
def test_stencil_is_jacmat_listing(points):
    """Offsets are the running sums of R and weights S/DIV of TM-78710 Appendix A's JACMAT listing,
    exactly."""
    r, s, div = LISTING[points]
    x, offs = 0, []
    for inc in r:
        x += inc
        offs.append(x)
    offsets, weights = stencil(points)
    assert offsets.tolist() == offs
    np.testing.assert_allclose(weights, np.array(s) / div, rtol=0, atol=0)
    assert 0 not in offs  # the centre point carries no weight


@pytest.mark.parametrize("points", [3, 5, 7])
def test_evaluates_only_the_perturbed_points(points):
    """f is called exactly at x0 + c h_j e_j for JACMAT's offsets (TM-78710 Appendix A), bit for bit, and
    never at x0."""
    x0 = np.array([1.0, -2.0, 0.5])
    h = np.array([0.1, 0.25, 0.5])
    calls = []

    def f(x):
        calls.append(np.array(x, copy=True))
        return np.array([x.sum()])

    jacmat(f, x0, h, points)
    r = LISTING[points][0]
    offs = np.cumsum(r)
    assert len(calls) == 3 * len(offs)
    expected = [x0 + c * h[j] * np.eye(3)[j] for j in range(3) for c in offs]
    for got, want in zip(calls, expected):
        np.testing.assert_array_equal(got, want)
    assert not any(np.array_equal(c, x0) for c in calls)


# ------------------------------------------------------ polynomial exactness

def _poly_strategy(max_degree):
    """Random multivariate polynomials of total degree <= max_degree: (n, terms)."""

    @st.composite
    def build(draw):
        n = draw(st.integers(1, 3))
        n_out = draw(st.integers(1, 2))
        polys = []
        for _ in range(n_out):
            terms = []
            for _ in range(draw(st.integers(1, 5))):
                exps = [0] * n
                budget = draw(st.integers(0, max_degree))
                for _ in range(budget):
                    exps[draw(st.integers(0, n - 1))] += 1
                coef = draw(st.floats(-10, 10, allow_nan=False))
                terms.append((coef, tuple(exps)))
            polys.append(terms)
        x0 = draw(st.lists(st.floats(-2, 2, allow_nan=False), min_size=n, max_size=n))
        h = draw(st.lists(st.floats(0.05, 0.5), min_size=n, max_size=n))
        return n, polys, np.array(x0), np.array(h)

    return build()


def _poly_eval(polys, x):
    return np.array([sum(c * np.prod([x[k] ** e for k, e in enumerate(ex)]) for c, ex in terms)
                     for terms in polys])


def _poly_grad(polys, x, n):
    """Exact partial derivatives, term by term: d/dx_j c prod x_k^e_k."""
    J = np.zeros((len(polys), n))
    for i, terms in enumerate(polys):
        for c, ex in terms:
            for j in range(n):
                if ex[j] == 0:
                    continue
                J[i, j] += c * ex[j] * x[j] ** (ex[j] - 1) * np.prod(
                    [x[k] ** e for k, e in enumerate(ex) if k != j])
    return J


def _rounding_tol(polys, x0, h):
    """Safety factor times eps * (bound of |f| on the stencil) / smallest step."""
    bound = sum(abs(c) * np.prod([(abs(x0[k]) + 3 * h[k]) ** e for k, e in enumerate(ex)])
                for terms in polys for c, ex in terms)
    return 1e3 * EPS * (1.0 + bound) / h.min()


@pytest.mark.parametrize("points,degree", [(3, 2), (5, 4), (7, 6)])
def test_exact_on_polynomials(points, degree):
    """The p-point formula differentiates every polynomial of degree <= p-1 exactly (Eq. 8-10)."""

    @settings(max_examples=60, deadline=None)
    @given(_poly_strategy(degree))
    def check(case):
        n, polys, x0, h = case
        J = jacmat(lambda x: _poly_eval(polys, x), x0, h, points)
        np.testing.assert_allclose(J, _poly_grad(polys, x0, n), rtol=0, atol=_rounding_tol(polys, x0, h))

    check()


@pytest.mark.parametrize("points,power,coef", [(3, 3, 1.0), (5, 5, -4.0), (7, 7, 36.0)])
def test_not_exact_one_degree_higher(points, power, coef):
    """At x0 = 0 the 3-, 5- and 7-point formulas give h^2, -4 h^4 and 36 h^6 for d/dx x^(p) (hand-derived,
    rel 1e-12) where the derivative is 0."""
    # 3 points: (h^3 - (-h)^3) / 2h = h^2. 5 points: ((-2h)^5 - 8(-h)^5 + 8h^5 - (2h)^5) / 12h = -48 h^4
    # / 12. 7 points: (-(-3h)^7 + 9(-2h)^7 - 45(-h)^7 + 45h^7 - 9(2h)^7 + (3h)^7) / 60h = 2160 h^6 / 60.
    h = 0.3
    J = jacmat(lambda x: x**power, [0.0], [h], points)
    assert J[0, 0] == pytest.approx(coef * h ** (power - 1), rel=1e-12)


# ------------------------------------------------ an analytic nonlinear system

P = dict(m=36287.4, s=91.04, c=3.41, iyy=1.18634e6, rho=1.17, g=9.80665,
         cl0=0.9, cla=5.3, clde=0.4, cd0=0.06, k=0.05, cm0=0.02, cma=-1.2, cmq=-18.0, cmde=-1.5)


def aircraft_f(x, u):
    """Longitudinal point-mass aircraft: x = (u, w, q, theta) SI, u = (thrust N, de rad)."""
    ub, wb, q, th = x
    thrust, de = u
    vt = math.hypot(ub, wb)
    al = math.atan2(wb, ub)
    qbar = 0.5 * P["rho"] * vt**2
    cl = P["cl0"] + P["cla"] * al + P["clde"] * de
    cd = P["cd0"] + P["k"] * cl**2
    cm = P["cm0"] + P["cma"] * al + P["cmq"] * P["c"] / (2 * vt) * q + P["cmde"] * de
    fx = qbar * P["s"] * (cl * math.sin(al) - cd * math.cos(al)) + thrust
    fz = -qbar * P["s"] * (cl * math.cos(al) + cd * math.sin(al))
    return np.array([
        fx / P["m"] - P["g"] * math.sin(th) - q * wb,
        fz / P["m"] + P["g"] * math.cos(th) + q * ub,
        qbar * P["s"] * P["c"] * cm / P["iyy"],
        q,
    ])


def aircraft_exact_jacobians(x, u):
    """A and B of :func:`aircraft_f` by the chain rule, written out by hand."""
    ub, wb, q, th = x
    _, de = u
    m, s, c, iyy, rho, g = (P[k] for k in ("m", "s", "c", "iyy", "rho", "g"))
    vt = math.hypot(ub, wb)
    al = math.atan2(wb, ub)
    sa, ca = math.sin(al), math.cos(al)
    qbar = 0.5 * rho * vt**2
    dv_du, dv_dw = ub / vt, wb / vt
    da_du, da_dw = -wb / vt**2, ub / vt**2
    dqbar_du, dqbar_dw = rho * ub, rho * wb
    cl = P["cl0"] + P["cla"] * al + P["clde"] * de
    cd = P["cd0"] + P["k"] * cl**2
    cd_a = 2 * P["k"] * cl * P["cla"]
    phix = cl * sa - cd * ca                       # fx = qbar s phix + T
    phix_a = P["cla"] * sa + cl * ca - cd_a * ca + cd * sa
    phiz = -(cl * ca + cd * sa)                    # fz = qbar s phiz
    phiz_a = -(P["cla"] * ca - cl * sa + cd_a * sa + cd * ca)
    cm = P["cm0"] + P["cma"] * al + P["cmq"] * c / (2 * vt) * q + P["cmde"] * de
    cm_v = -P["cmq"] * c * q / (2 * vt**2)
    A = np.zeros((4, 4))
    A[0, 0] = (dqbar_du * s * phix + qbar * s * phix_a * da_du) / m
    A[0, 1] = (dqbar_dw * s * phix + qbar * s * phix_a * da_dw) / m - q
    A[0, 2] = -wb
    A[0, 3] = -g * math.cos(th)
    A[1, 0] = (dqbar_du * s * phiz + qbar * s * phiz_a * da_du) / m + q
    A[1, 1] = (dqbar_dw * s * phiz + qbar * s * phiz_a * da_dw) / m
    A[1, 2] = ub
    A[1, 3] = -g * math.sin(th)
    A[2, 0] = s * c / iyy * (dqbar_du * cm + qbar * (P["cma"] * da_du + cm_v * dv_du))
    A[2, 1] = s * c / iyy * (dqbar_dw * cm + qbar * (P["cma"] * da_dw + cm_v * dv_dw))
    A[2, 2] = s * c / iyy * qbar * P["cmq"] * c / (2 * vt)
    A[3, 2] = 1.0
    B = np.zeros((4, 2))
    B[0, 0] = 1.0 / m
    B[0, 1] = qbar * s * (P["clde"] * sa - 2 * P["k"] * cl * P["clde"] * ca) / m
    B[1, 1] = -qbar * s * (P["clde"] * ca + 2 * P["k"] * cl * P["clde"] * sa) / m
    B[2, 1] = qbar * s * c * P["cmde"] / iyy
    return A, B


X0 = np.array([63.04486, 2.8632, 0.01, -0.00698])   # Table I's u, w, theta; a nonzero q
U0 = np.array([35339.0, 0.0466])
# Appendix B sizes at this state (u, w, q, theta) and 1 % of a thrust range 0..1e5 N
# and an elevator range of +-0.35 rad.
X_STEPS = np.array([0.6205, 0.2487, 9.29e-5, 1.0 / 57.3])
U_STEPS = np.array([1000.0, 0.007])


def _fx(x):
    return aircraft_f(x, U0)


def _fu(u):
    return aircraft_f(X0, u)


@pytest.mark.parametrize("points,scale", [(3, 0.02), (5, 1.0), (7, 1.0)])
def test_point_mass_aircraft_matches_exact_jacobian(points, scale):
    """A and B of the point-mass aircraft within 1e-6 relative of the hand-written Jacobian.

    3 points needs a smaller step (its h^2 truncation term is ~1e-5 at Appendix B sizes).
    """
    A_exact, B_exact = aircraft_exact_jacobians(X0, U0)
    A = jacmat(_fx, X0, X_STEPS * scale, points)
    B = jacmat(_fu, U0, U_STEPS * scale, points)
    np.testing.assert_allclose(A, A_exact, rtol=1e-6, atol=1e-13)
    np.testing.assert_allclose(B, B_exact, rtol=1e-6, atol=1e-13)


def test_exact_jacobian_is_not_trivially_matched():
    """Control for the exact-Jacobian tests: a one-sided difference misses the hand-written A by more than
    rtol 1e-6."""
    A_exact, _ = aircraft_exact_jacobians(X0, U0)
    one_sided = np.column_stack([(_fx(X0 + X_STEPS[j] * np.eye(4)[j]) - _fx(X0)) / X_STEPS[j]
                                 for j in range(4)])
    assert not np.allclose(one_sided, A_exact, rtol=1e-6, atol=1e-13)


@pytest.mark.parametrize("points", [5, 7])
def test_error_estimate_bounds_actual_error(points):
    """For 5 and 7 points |D_p - D_lower| bounds the true error against the hand-written Jacobian, up to
    100 eps |f| / h of rounding per column."""
    # An entry where f is linear (dw_dot/dq = u) has a spread of rounding noise only, hence the
    # allowance.
    A_exact, _ = aircraft_exact_jacobians(X0, U0)
    h = X_STEPS * 3.0
    est = jacobian_with_error(_fx, X0, h, points)
    actual = np.abs(est.value - A_exact)
    rounding = 100 * EPS * np.abs(_fx(X0)).max() / h
    assert np.all(actual <= est.error + rounding[None, :])
    # the check is decided by truncation, not by the allowance: du_dot/dtheta = -g cos(theta)
    assert actual[0, 3] > 100 * rounding[3]


def test_three_point_error_estimate_is_richardson():
    """For 3 points |D3 - D5| is the true error of D3 against the hand-written Jacobian (Richardson) within
    a factor 1.5."""
    A_exact, _ = aircraft_exact_jacobians(X0, U0)
    est = jacobian_with_error(_fx, X0, X_STEPS, 3)
    actual = np.abs(est.value - A_exact)
    big = actual > 1e-9 * np.abs(A_exact).max()
    assert big.sum() >= 4
    ratio = est.error[big] / actual[big]
    assert np.all((ratio > 1 / 1.5) & (ratio < 1.5))


@pytest.mark.parametrize("points,per_column", [(3, 4), (5, 4), (7, 6)])
def test_estimate_value_and_evaluation_count(points, per_column):
    """jacobian_with_error's value equals jacmat's bit for bit and its evaluation count is the stencil's
    (Appendix A), plus +-2h for 3 points, exactly."""
    est = jacobian_with_error(_fx, X0, X_STEPS, points)
    assert isinstance(est, JacobianEstimate)
    np.testing.assert_array_equal(est.value, jacmat(_fx, X0, X_STEPS, points))
    assert est.evaluations == 4 * per_column
    assert est.points == points
    np.testing.assert_array_equal(est.steps, X_STEPS)


def test_error_is_zero_for_linear_function():
    """For an affine f every formula gives its matrix (atol 1e-14) and the spread is below 1e-14: no
    curvature, by hand."""
    M = np.array([[1.0, -2.0, 0.5], [3.0, 0.25, -1.0]])
    est = jacobian_with_error(lambda x: M @ x + 1.0, [0.5, 0.25, -1.0], [0.125, 0.25, 0.5], 5)
    np.testing.assert_allclose(est.value, M, atol=1e-14)
    assert est.error.max() < 1e-14


@pytest.mark.parametrize("points", [3, 5, 7])
def test_batched_identical_to_pointwise(points):
    """The batched path equals the pointwise one bit for bit when f does the same arithmetic (independent:
    the same f called point by point)."""
    W = np.array([[1.0, 2.0, -1.0], [0.5, -0.25, 3.0]])

    def fb(X):
        return np.sin(X @ W.T) + X[:, :1] ** 3

    x0 = np.array([0.3, -0.7, 1.1])
    h = np.array([1e-2, 2e-2, 5e-3])
    a = jacobian_with_error(lambda x: fb(x[None, :])[0], x0, h, points)
    b = jacobian_with_error(fb, x0, h, points, batched=True)
    np.testing.assert_array_equal(a.value, b.value)
    np.testing.assert_array_equal(a.error, b.error)
    np.testing.assert_array_equal(jacmat(fb, x0, h, points, batched=True), a.value)


def test_batched_called_once():
    """With batched=True f is called once with all 36 stencil points of 9 variables (4 per variable,
    Appendix A), exact shape."""
    shapes = []

    def fb(X):
        shapes.append(X.shape)
        return X**2

    jacmat(fb, np.zeros(9), np.full(9, 0.1), 5, batched=True)
    assert shapes == [(36, 9)]


def test_scalar_step_broadcasts():
    """A scalar step gives bit for bit the Jacobian of the same step repeated per variable."""
    np.testing.assert_array_equal(jacmat(_fx, X0, 1e-3, 5), jacmat(_fx, X0, np.full(4, 1e-3), 5))


@pytest.mark.parametrize("bad", [dict(points=4), dict(points=2), dict(steps=[0.1, 0.0]),
                                 dict(steps=[0.1, -1.0]), dict(steps=[0.1, np.nan]), dict(steps=[0.1])])
def test_bad_arguments_raise_usage_error(bad):
    """A formula other than TM-78710's 3, 5, 7 or a step not finite and positive is a UsageError naming
    points or steps."""
    kw = dict(points=5, steps=[0.1, 0.1]) | bad
    with pytest.raises(UsageError, match="points|steps"):
        jacmat(lambda x: x, [1.0, 2.0], kw["steps"], kw["points"])


# --------------------------------------------------------------- error flags

def test_flag_large_errors_picks_and_words_entries():
    """An estimate of 2.3 % of 63 is flagged at the default 1 % and not at 3 %; 0.2 %, zero and
    rounding-level entries are not; the wording is exact (hand-made estimates)."""
    est = JacobianEstimate(
        value=np.array([[63.0, 1e-13, 0.5], [0.0, 2.0, 0.0]]),
        error=np.array([[1.449, 1e-13, 0.001], [0.0, 0.0, 0.5]]),
        points=5, steps=np.ones(3), evaluations=12)
    flags = flag_large_errors(est, ["w_dot", "q_dot"], ["u", "q", "theta"], rel_tol=0.03)
    assert [(f.row, f.col) for f in flags] == [("q_dot", "theta")]
    flags = flag_large_errors(est, ["w_dot", "q_dot"], ["u", "q", "theta"])
    assert [(f.row, f.col) for f in flags] == [("w_dot", "u"), ("q_dot", "theta")]
    assert flags[0].text("A") == "A[w_dot, u]: estimated error 2.3 % of 63"
    assert flags[1].text("B") == "B[q_dot, theta]: estimated error 0.5 on an entry of 0"
    assert flags[0].relative == pytest.approx(1.449 / 63.0)


def test_flag_fires_on_a_kink_and_not_on_smooth_f():
    """A limiter inside the stencil is flagged at the 1 % default and only there; the smooth hand-written
    aircraft f raises no flag."""
    def f(x):
        return np.array([2.0 * x[0] + 0.5 * x[1], min(x[0], 0.05) + x[1] ** 2])

    est = jacobian_with_error(f, [0.0, 1.0], [0.03, 0.03], 5)
    flags = flag_large_errors(est, ["a", "b"], ["x", "y"])
    assert [(fl.row, fl.col) for fl in flags] == [("b", "x")]
    quiet = jacobian_with_error(_fx, X0, X_STEPS, 5)
    assert flag_large_errors(quiet, ["u_dot", "w_dot", "q_dot", "theta_dot"], ["u", "w", "q", "theta"]) == []


def test_flag_nan_is_flagged():
    """A NaN entry from f is flagged (exactly one flag), never silently accepted."""
    est = JacobianEstimate(value=np.array([[np.nan]]), error=np.array([[np.nan]]), points=5,
                           steps=np.ones(1), evaluations=4)
    assert len(flag_large_errors(est, ["a"], ["x"])) == 1
    assert isinstance(flag_large_errors(est, ["a"], ["x"])[0], ErrorFlag)


def test_flag_names_must_match_shape():
    """Row or column names not matching the Jacobian's shape are a UsageError naming the names."""
    est = jacobian_with_error(_fx, X0, X_STEPS, 5)
    with pytest.raises(UsageError, match="names"):
        flag_large_errors(est, ["a"], ["u", "w", "q", "theta"])
