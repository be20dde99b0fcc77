"""Characteristic equations G(lambda; X) = sum_i F_i(X) lambda^i and their derivatives.

AEDC-TR-75 (Taylor 1975) Eq. 11-16: the coefficient functions F_i of the design
parameters X = (x_1, ..., x_l), their partial derivatives dF_i/dx_j, and the partial
derivatives of G with respect to lambda and to x_j at a root. A
:class:`CharacteristicEquation` is built from explicit coefficient functions
(:meth:`~CharacteristicEquation.from_coefficients`), from a matrix that is affine in
the parameters (:meth:`~CharacteristicEquation.from_affine_matrix`, exact gradients), or
from any parameterized matrix (:meth:`~CharacteristicEquation.from_matrix_function`,
gradients by central differences); the root-movement, locus, region and Routh-Hurwitz
code only ever sees this one interface.

Coefficient arrays are in ascending order, ``F[i]`` multiplying ``lambda**i`` (as in
Eq. 11), never numpy's descending ``np.poly`` order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from jsblin.errors import UnknownNameError, UsageError

__all__ = [
    "CharacteristicEquation",
    "characteristic_coefficients",
    "g_values",
    "dg_dlambda",
    "dg_dx",
]


def characteristic_coefficients(matrices: np.ndarray) -> np.ndarray:
    """Coefficients of det(lambda I - A) for one matrix or a stack of them.

    Faddeev-LeVerrier recursion (exact polynomial arithmetic, no eigenvalues), with the
    constant term taken from an LU determinant, det(-A), which keeps its relative
    accuracy when the product of the roots is small (a root near zero is exactly what a
    real-root stability boundary is about).

    Parameters
    ----------
    matrices : ndarray, shape (..., n, n)
        Real square matrices.

    Returns
    -------
    ndarray, shape (..., n + 1)
        ``F_0 .. F_n`` ascending, ``F_n = 1``.
    """
    a = np.asarray(matrices, dtype=float)
    n = a.shape[-1]
    out = np.empty(a.shape[:-2] + (n + 1,))
    out[..., n] = 1.0
    eye = np.eye(n)
    m = np.broadcast_to(eye, a.shape).copy()
    for k in range(1, n + 1):
        am = a @ m
        c = -np.trace(am, axis1=-2, axis2=-1) / k
        out[..., n - k] = c
        m = am + c[..., None, None] * eye
    out[..., 0] = np.linalg.det(-a)
    return out


def _coefficients_and_gradient(a: np.ndarray, da: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """LeVerrier with forward-mode derivatives: F (n+1,) and dF/dx (n+1, k) for dA (k, n, n)."""
    n = a.shape[0]
    k = da.shape[0]
    f = np.empty(n + 1)
    df = np.zeros((n + 1, k))
    f[n] = 1.0
    eye = np.eye(n)
    m = eye
    dm = np.zeros((k, n, n))
    for i in range(1, n + 1):
        am = a @ m
        dam = da @ m + a @ dm  # d(A M) = dA M + A dM
        c = -np.trace(am) / i
        dc = -np.trace(dam, axis1=-2, axis2=-1) / i
        f[n - i] = c
        df[n - i] = dc
        m = am + c * eye
        dm = dam + dc[:, None, None] * eye
    return f, df


def g_values(coefficients: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """G(lambda) = sum F_i lambda^i at each ``lam`` (Eq. 11)."""
    lam = np.asarray(lam, dtype=complex)
    return np.polynomial.polynomial.polyval(lam, np.asarray(coefficients, dtype=float))


def dg_dlambda(coefficients: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """dG/dlambda = sum i F_i lambda^(i-1) at each ``lam`` (Eq. 16)."""
    c = np.asarray(coefficients, dtype=float)
    lam = np.asarray(lam, dtype=complex)
    return np.polynomial.polynomial.polyval(lam, c[1:] * np.arange(1, c.size))


def dg_dx(gradient: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """dG/dx_j = sum_i (dF_i/dx_j) lambda^i (Eq. 15).

    Parameters
    ----------
    gradient : ndarray, shape (n + 1, k)
        dF_i/dx_j, ascending in i.
    lam : ndarray, shape (m,)
        Points (roots) at which to evaluate.

    Returns
    -------
    ndarray, shape (m, k), complex
    """
    lam = np.atleast_1d(np.asarray(lam, dtype=complex))
    powers = lam[:, None] ** np.arange(gradient.shape[0])
    return powers @ gradient


def _check_names(names: Sequence[str], base_values: Sequence[float]) -> tuple[tuple[str, ...], np.ndarray]:
    names = tuple(str(n) for n in names)
    base = np.array(base_values, dtype=float).reshape(-1)
    if len(set(names)) != len(names):
        raise UsageError(f"design parameter names must be distinct, got {', '.join(names)}")
    if base.size != len(names):
        raise UsageError(f"{len(names)} design parameter names but {base.size} base values")
    if not np.all(np.isfinite(base)):
        raise UsageError(f"base values must be finite, got {base.tolist()}")
    return names, base


@dataclass(frozen=True, eq=False)
class CharacteristicEquation:
    """A characteristic equation of degree n in l design parameters (AEDC-TR-75 Eq. 11).

    Build one with :meth:`from_coefficients`, :meth:`from_affine_matrix` or
    :meth:`from_matrix_function`; the fields are the pieces those constructors assemble.

    Attributes
    ----------
    names : tuple of str
        The design parameters x_1 .. x_l, in the order of every parameter vector.
    base_values : ndarray, shape (l,)
        The base point X^0 (absolute parameter values).
    degree : int
        n, the degree of G in lambda.
    coefficient_function : callable
        ``X (..., l) -> F (..., n + 1)``, ascending, vectorized over leading axes.
    gradient_function : callable or None
        ``(X (l,), indices) -> (F (n + 1,), dF/dx (n + 1, len(indices)))``, exact; when
        None, central differences of ``coefficient_function`` are used.
    matrix_function : callable or None
        ``X (..., l) -> A (..., n, n)`` when G = det(lambda I - A(X)); roots are then the
        eigenvalues of A (better conditioned than the polynomial's roots).
    units : tuple of str
        Unit of each parameter, for labels (``""`` when none).
    crossing_modes : mapping
        Mode name per crossing kind, e.g. ``{"real": "spiral", "complex": "dutch_roll"}``:
        what a stability map calls a boundary where a real root, or a complex pair, has a
        zero real part; an optional ``"complex_low"`` names a complex pair crossing while
        another pair has a higher frequency (the roll-spiral oscillation beside the Dutch
        roll). Empty when the equation has no such names (see :meth:`crossing_mode`).
    description : str
        One line saying what the equation is.
    """

    names: tuple[str, ...]
    base_values: np.ndarray
    degree: int
    coefficient_function: Callable[[np.ndarray], np.ndarray]
    gradient_function: Callable[[np.ndarray, tuple[int, ...]], tuple[np.ndarray, np.ndarray]] | None = None
    matrix_function: Callable[[np.ndarray], np.ndarray] | None = None
    units: tuple[str, ...] = ()
    crossing_modes: Mapping[str, str] = field(default_factory=dict)
    description: str = ""

    # -- construction -----------------------------------------------------------------

    @classmethod
    def from_coefficients(cls, coefficients: Callable[[np.ndarray], Sequence[np.ndarray]],
                          names: Sequence[str], base_values: Sequence[float], *,
                          gradient: Callable[[np.ndarray], np.ndarray] | None = None,
                          units: Sequence[str] = (), crossing_modes: Mapping[str, str] | None = None,
                          description: str = "") -> "CharacteristicEquation":
        """An equation from explicit coefficient functions F_i(X).

        Parameters
        ----------
        coefficients : callable
            ``x -> (F_0, ..., F_n)`` where ``x`` has shape ``(l, ...)`` (so ``x[0]`` is
            x_1, broadcasting over any trailing batch axes) and each F_i broadcasts to
            the batch shape.
        names, base_values : sequences
            Parameter names and the base point.
        gradient : callable, optional
            ``x (l,) -> dF (n + 1, l)``, the exact partial derivatives dF_i/dx_j; central
            differences when omitted.
        units, crossing_modes, description
            As the attributes.

        Examples
        --------
        AEDC-TR-75 Example I, G = lambda^2 + (x1 - x2) lambda + 0.25 (x1 + x2):

        >>> eq = CharacteristicEquation.from_coefficients(
        ...     lambda x: (0.25 * (x[0] + x[1]), x[0] - x[1], np.ones_like(x[0])),
        ...     ("x1", "x2"), (3.0, 2.0))
        >>> np.sort_complex(eq.roots(eq.base_values))
        array([-0.5-1.j, -0.5+1.j])
        """
        names, base = _check_names(names, base_values)

        def coefficient_function(x: np.ndarray) -> np.ndarray:
            x = np.asarray(x, dtype=float)
            parts = coefficients(np.moveaxis(x, -1, 0))
            shape = x.shape[:-1]
            return np.stack([np.broadcast_to(np.asarray(p, dtype=float), shape) for p in parts], axis=-1)

        f0 = coefficient_function(base)

        def exact_gradient(x: np.ndarray, idx: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
            g = np.asarray(gradient(np.asarray(x, dtype=float)), dtype=float)
            return coefficient_function(x), g[:, list(idx)]

        grad_fn = exact_gradient if gradient is not None else None

        return cls(names=names, base_values=base, degree=f0.shape[-1] - 1,
                   coefficient_function=coefficient_function, gradient_function=grad_fn,
                   units=_units(units, names), crossing_modes=dict(crossing_modes or {}),
                   description=description)

    @classmethod
    def from_affine_matrix(cls, base_matrix: np.ndarray, sensitivities: Sequence[np.ndarray] | np.ndarray,
                           names: Sequence[str], base_values: Sequence[float], *,
                           units: Sequence[str] = (), crossing_modes: Mapping[str, str] | None = None,
                           description: str = "") -> "CharacteristicEquation":
        """G = det(lambda I - A(X)) with A(X) = A_base + sum_j (x_j - x_j^0) dA_j.

        This is the form of a linear model whose matrix changes linearly with derivative
        increments (Delta Cn_beta, ...) about a trim point, with the parameters in absolute
        coefficient coordinates. The gradients dF_i/dx_j are exact (LeVerrier with forward
        derivatives), not differenced.

        Parameters
        ----------
        base_matrix : ndarray, shape (n, n)
            A at the base point X^0.
        sensitivities : sequence of l ndarrays (n, n), or ndarray (l, n, n)
            dA/dx_j, in A's units per unit of x_j.
        names, base_values : sequences
            Parameter names and X^0.
        """
        names, base = _check_names(names, base_values)
        a0 = np.array(base_matrix, dtype=float)
        da = np.array(sensitivities, dtype=float).reshape(-1, *a0.shape)
        if a0.ndim != 2 or a0.shape[0] != a0.shape[1]:
            raise UsageError(f"base_matrix must be square, got shape {a0.shape}")
        if da.shape[0] != len(names):
            raise UsageError(f"{len(names)} parameter names but {da.shape[0]} sensitivity matrices")
        # A diagonal similarity in powers of two changes neither the polynomial nor the
        # eigenvalues, and keeps LeVerrier's sums from mixing m/s and rad scales.
        scale = _balance_scale(np.abs(a0) + np.abs(da).sum(axis=0))
        ratio = scale[None, :] / scale[:, None]
        a0_bal = a0 * ratio
        da_bal = da * ratio

        flat = da.reshape(da.shape[0], -1)
        flat_bal = da_bal.reshape(da.shape[0], -1)
        shape = a0.shape

        def matrix_function(x: np.ndarray) -> np.ndarray:
            dx = np.asarray(x, dtype=float) - base
            return a0 + (dx @ flat).reshape(dx.shape[:-1] + shape)

        def coefficient_function(x: np.ndarray) -> np.ndarray:
            dx = np.asarray(x, dtype=float) - base
            return characteristic_coefficients(a0_bal + (dx @ flat_bal).reshape(dx.shape[:-1] + shape))

        def grad_fn(x: np.ndarray, idx: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
            a = a0_bal + ((np.asarray(x, dtype=float) - base) @ flat_bal).reshape(shape)
            f, df = _coefficients_and_gradient(a, da_bal[list(idx)])
            f[0] = np.linalg.det(-a)
            return f, df

        return cls(names=names, base_values=base, degree=a0.shape[0],
                   coefficient_function=coefficient_function, gradient_function=grad_fn,
                   matrix_function=matrix_function, units=_units(units, names),
                   crossing_modes=dict(crossing_modes or {}), description=description)

    @classmethod
    def from_matrix_function(cls, matrix: Callable[[np.ndarray], np.ndarray], names: Sequence[str],
                             base_values: Sequence[float], *, units: Sequence[str] = (),
                             crossing_modes: Mapping[str, str] | None = None,
                             description: str = "") -> "CharacteristicEquation":
        """G = det(lambda I - A(X)) for any parameterized matrix; gradients by central differences.

        Parameters
        ----------
        matrix : callable
            ``X (l,) -> A (n, n)``. It is called once per point (no batching assumed).
        """
        names, base = _check_names(names, base_values)
        a0 = np.asarray(matrix(base), dtype=float)

        def matrix_function(x: np.ndarray) -> np.ndarray:
            x = np.asarray(x, dtype=float)
            if x.ndim == 1:
                return np.asarray(matrix(x), dtype=float)
            flat = x.reshape(-1, x.shape[-1])
            return np.stack([np.asarray(matrix(p), dtype=float) for p in flat]).reshape(x.shape[:-1] + a0.shape)

        def coefficient_function(x: np.ndarray) -> np.ndarray:
            return characteristic_coefficients(matrix_function(x))

        return cls(names=names, base_values=base, degree=a0.shape[0],
                   coefficient_function=coefficient_function, matrix_function=matrix_function,
                   units=_units(units, names), crossing_modes=dict(crossing_modes or {}),
                   description=description)

    def crossing_mode(self, roots: np.ndarray, k: int) -> str | None:
        """The name of the mode whose root ``roots[k]`` crosses the imaginary axis.

        ``crossing_modes["real"]`` for a real root, ``["complex"]`` for a complex pair, or
        ``["complex_low"]`` (when given) for a complex pair while another pair has a higher
        frequency; None when the mapping has no name for it.
        """
        lam = np.asarray(roots, dtype=complex)
        scale = max(1.0, float(np.max(np.abs(lam)))) if lam.size else 1.0
        omega = abs(lam[k].imag)
        if omega <= 1e-9 * scale:
            return self.crossing_modes.get("real")
        if "complex_low" in self.crossing_modes and np.any(np.abs(lam.imag) > omega * (1 + 1e-9) + 1e-9 * scale):
            return self.crossing_modes["complex_low"]
        return self.crossing_modes.get("complex")

    # -- parameters -------------------------------------------------------------------

    def index(self, name: str) -> int:
        """Position of parameter ``name``; :class:`UnknownNameError` lists the allowed ones."""
        try:
            return self.names.index(name)
        except ValueError:
            raise UnknownNameError(f"unknown design parameter {name!r}; allowed: {', '.join(self.names)}") from None

    def point(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """The base point with some parameters replaced by ``values`` (name -> value)."""
        x = self.base_values.copy()
        for name, value in (values or {}).items():
            x[self.index(name)] = float(value)
        return x

    def label(self, name: str) -> str:
        """``name`` with its unit, for axis labels."""
        unit = self.units[self.index(name)] if self.units else ""
        return f"{name}, {unit}" if unit else name

    # -- evaluation -------------------------------------------------------------------

    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """F_0 .. F_n at ``x`` (shape (..., l)) -> (..., n + 1)."""
        return self.coefficient_function(np.asarray(x, dtype=float))

    def gradient(self, x: np.ndarray, indices: Sequence[int] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """F (n + 1,) and dF_i/dx_j (n + 1, k) at one point, for the parameters ``indices``.

        Exact when the equation has a gradient function, else central differences with a
        step of 1e-6 * max(1, |x_j|) (error ~1e-12 relative for polynomial coefficients).
        """
        x = np.asarray(x, dtype=float)
        idx = tuple(range(len(self.names))) if indices is None else tuple(int(i) for i in indices)
        if self.gradient_function is not None:
            return self.gradient_function(x, idx)
        f = self.coefficients(x)
        steps = 1e-6 * np.maximum(1.0, np.abs(x[list(idx)]))
        probes = np.repeat(x[None, :], 2 * len(idx), axis=0)
        for m, (j, h) in enumerate(zip(idx, steps)):
            probes[2 * m, j] += h
            probes[2 * m + 1, j] -= h
        fp = self.coefficients(probes)
        df = (fp[0::2] - fp[1::2]).T / (2.0 * steps)
        return f, df

    def roots(self, x: np.ndarray) -> np.ndarray:
        """The n roots of G at one point: one characteristic-equation solve.

        Eigenvalues of A(X) for a matrix equation, of the companion matrix otherwise.

        Raises
        ------
        UsageError
            When F_n(X) = 0 there (the degree drops and a root has gone to infinity).
        """
        x = np.asarray(x, dtype=float)
        if self.matrix_function is not None:
            return np.linalg.eigvals(self.matrix_function(x))
        return _companion_roots(self.coefficients(x)[None, :], x)[0]

    def roots_many(self, x: np.ndarray) -> np.ndarray:
        """Roots at many points, shape (m, l) -> (m, n): m solves, batched."""
        x = np.asarray(x, dtype=float).reshape(-1, len(self.names))
        if self.matrix_function is not None:
            return np.linalg.eigvals(self.matrix_function(x))
        return _companion_roots(self.coefficients(x), x)


def _companion_roots(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    lead = f[:, -1]
    if np.any(lead == 0.0):
        bad = x[np.flatnonzero(lead == 0.0)[0]]
        raise UsageError(f"F_n(X) = 0 at X = {bad.tolist()}: the degree of G drops there (a root is at infinity)")
    n = f.shape[1] - 1
    comp = np.zeros((f.shape[0], n, n))
    comp[:, 0, :] = -f[:, -2::-1] / lead[:, None]
    if n > 1:
        comp[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.linalg.eigvals(comp)


def _balance_scale(a: np.ndarray) -> np.ndarray:
    """Powers of two d_i such that D^-1 A D has rows and columns of similar size (Parlett-Reinsch)."""
    a = np.abs(np.array(a, dtype=float))
    n = a.shape[0]
    d = np.ones(n)
    np.fill_diagonal(a, 0.0)
    for _ in range(50):
        changed = False
        for i in range(n):
            c = a[:, i].sum()
            r = a[i, :].sum()
            if c == 0.0 or r == 0.0:
                continue
            f = 2.0 ** np.round(0.5 * np.log2(r / c))
            if f != 1.0 and (c * f + r / f) < 0.95 * (c + r):
                d[i] *= f
                a[:, i] *= f
                a[i, :] /= f
                changed = True
        if not changed:
            break
    return d


def _units(units: Sequence[str], names: tuple[str, ...]) -> tuple[str, ...]:
    units = tuple(str(u) for u in units)
    if units and len(units) != len(names):
        raise UsageError(f"{len(names)} parameter names but {len(units)} units")
    return units
