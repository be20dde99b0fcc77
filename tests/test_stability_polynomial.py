"""Characteristic polynomials and their derivatives (AEDC-TR-75 Eq. 11-16).

Independent computations: numpy's ``np.poly`` (coefficients from eigenvalues) and
central differences of it; the report's Example I (Eq. 31-36, 41-44).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from jsblin.errors import UnknownNameError, UsageError
from jsblin.stability.polynomial import (
    CharacteristicEquation,
    characteristic_coefficients,
    dg_dlambda,
    dg_dx,
    g_values,
)

finite = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)


def example_one() -> CharacteristicEquation:
    """G = lambda^2 + (x1 - x2) lambda + 0.25 (x1 + x2), base point (3, 2) (Eq. 31-34)."""
    return CharacteristicEquation.from_coefficients(
        lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])), ("x1", "x2"), (3.0, 2.0))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7).flatmap(lambda n: arrays(float, (n, n), elements=finite)))
def test_leverrier_coefficients_match_numpy_poly(a):
    """det(lambda I - A) by Faddeev-LeVerrier against np.poly (eigenvalue based), to
    1e-9 of the size of each coefficient's terms (||A||^(n-i))."""
    got = characteristic_coefficients(a)
    want = np.poly(a)[::-1]
    n = a.shape[0]
    norm = max(1.0, np.linalg.norm(a, 2))
    scale = norm ** (n - np.arange(n + 1))
    assert np.all(np.abs(got - want) <= 1e-9 * scale)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 6).flatmap(lambda n: st.tuples(arrays(float, (n, n), elements=finite),
                                                     arrays(float, (3, n, n), elements=finite),
                                                     arrays(float, (3,), elements=finite))))
def test_affine_gradient_is_exact(data):
    """dF_i/dx_j of det(lambda I - A(X)), A affine in X, against a central difference of
    np.poly with step 1e-5 (truncation ~1e-10 for these polynomial coefficients)."""
    a0, da, x = data
    n = a0.shape[0]
    eq = CharacteristicEquation.from_affine_matrix(a0, da, ("a", "b", "c"), (0.0, 0.0, 0.0))
    f, df = eq.gradient(x)
    amat = a0 + np.tensordot(x, da, axes=1)
    assert np.allclose(f, np.poly(amat)[::-1], atol=1e-8 * max(1, np.linalg.norm(amat, 2)) ** n)
    h = 1e-5
    for j in range(3):
        fd = (np.poly(amat + h * da[j]) - np.poly(amat - h * da[j]))[::-1] / (2 * h)
        scale = max(1.0, np.linalg.norm(amat, 2) + np.linalg.norm(da[j], 2)) ** n
        assert np.allclose(df[:, j], fd, atol=1e-6 * scale)


def test_example_one_roots_and_partial_derivatives():
    """Example I: roots -0.5 +- j at (3, 2) (Eq. 35-36); dG/dx1 = lambda + 0.25,
    dG/dx2 = -lambda + 0.25 (Eq. 41-42) and dG/dlambda = 2 lambda + x1 - x2 (Eq. 43),
    here from central differences of the coefficient functions (1e-8)."""
    eq = example_one()
    roots = np.sort_complex(eq.roots(eq.base_values))
    assert np.allclose(roots, [-0.5 - 1j, -0.5 + 1j], atol=1e-14)
    f, df = eq.gradient(eq.base_values)
    lam = roots
    assert np.allclose(dg_dx(df, lam), np.stack([lam + 0.25, -lam + 0.25], axis=-1), atol=1e-8)
    assert np.allclose(dg_dlambda(f, lam), 2 * lam + 1.0, atol=1e-12)
    assert np.allclose(g_values(f, lam), 0.0, atol=1e-12)


def test_matrix_function_gradient_by_differences():
    """from_matrix_function (numerical gradient) against from_affine_matrix (exact) for
    the same affine matrix, 1e-7."""
    rng = np.random.default_rng(3)
    a0, da = rng.normal(size=(4, 4)), rng.normal(size=(2, 4, 4))
    exact = CharacteristicEquation.from_affine_matrix(a0, da, ("p", "q"), (0.5, -0.2))
    numeric = CharacteristicEquation.from_matrix_function(
        lambda x: a0 + (x[0] - 0.5) * da[0] + (x[1] + 0.2) * da[1], ("p", "q"), (0.5, -0.2))
    x = np.array([0.7, 0.1])
    assert np.allclose(numeric.gradient(x)[1], exact.gradient(x)[1], atol=1e-7)
    assert np.allclose(np.sort_complex(numeric.roots(x)), np.sort_complex(exact.roots(x)), atol=1e-12)


def test_balancing_keeps_badly_scaled_coefficients():
    """A matrix mixing m/s and rad scales (S A S^-1, S = diag(1e3, 1, 1e-3, 1)): the
    coefficients equal those of A itself (similarity invariant) to 1e-9 relative, the
    constant term included."""
    rng = np.random.default_rng(7)
    a = rng.normal(size=(4, 4))
    s = np.diag([1e3, 1.0, 1e-3, 1.0])
    eq = CharacteristicEquation.from_affine_matrix(s @ a @ np.linalg.inv(s), np.zeros((1, 4, 4)), ("z",), (0.0,))
    want = np.poly(a)[::-1]
    assert np.allclose(eq.coefficients(np.array([0.0])), want, rtol=1e-9, atol=1e-12)


def test_names_and_errors():
    """Unknown names list the allowed ones; mismatched inputs are usage errors."""
    eq = example_one()
    assert eq.index("x2") == 1
    assert np.allclose(eq.point({"x1": 1.5}), [1.5, 2.0])
    with pytest.raises(UnknownNameError, match="allowed: x1, x2"):
        eq.index("x3")
    with pytest.raises(UsageError, match="2 design parameter names but 3 base values"):
        CharacteristicEquation.from_coefficients(lambda x: (x[0], x[1]), ("a", "b"), (1, 2, 3))
    with pytest.raises(UsageError, match="F_n"):
        CharacteristicEquation.from_coefficients(lambda x: (x[0], x[0] * 0), ("a",), (1.0,)).roots(np.array([1.0]))
