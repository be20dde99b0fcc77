"""The plane of a map: its coordinates, the limit rectangle, and a Chebyshev surrogate of
the coefficients F(x, y) that gives them and their plane gradients without evaluating
the equation (AEDC-TR-75 Eq. 15-16 need dF/dx at every step).
"""

from __future__ import annotations

import numpy as np

from jsblin.stability.polynomial import CharacteristicEquation

__all__ = ["Plane", "rot_right"]


class Plane:
    """The (x, y) plane of a map, with fast coefficients and gradients.

    The coefficients of an affine-matrix equation are polynomials of degree <= n in each
    plane coordinate; they are fitted exactly on (n+1)^2 Chebyshev points of the limit
    rectangle (one batched evaluation) and checked at other points; otherwise (or when
    the check fails) the equation's own gradient is used.

    Parameters
    ----------
    eq : CharacteristicEquation
    ij : (int, int)
        Indices of the abscissa and ordinate parameters.
    x_fixed : ndarray, shape (l,)
        All parameters' values; the two of the plane are overwritten per point.
    limits : (float, float, float, float)
        x_min, x_max, y_min, y_max, in the parameters' own units.
    """

    def __init__(self, eq: CharacteristicEquation, ij: tuple[int, int], x_fixed: np.ndarray,
                 limits: tuple[float, float, float, float]):
        self.eq = eq
        self.ij = ij
        self.x_fixed = x_fixed
        self.lo = np.array([limits[0], limits[2]])
        self.hi = np.array([limits[1], limits[3]])
        self.width = self.hi - self.lo
        self.center = 0.5 * (self.lo + self.hi)
        self.n = eq.degree
        self._cw = (float(self.center[0]), float(self.center[1]), float(self.width[0]), float(self.width[1]))
        self._scale = (2.0 / self.width[0], 2.0 / self.width[1])
        self._fit = self._make_fit()

    def full(self, p: np.ndarray) -> np.ndarray:
        """All parameters at plane point ``p``."""
        x = self.x_fixed.copy()
        x[self.ij[0]] = p[0]
        x[self.ij[1]] = p[1]
        return x

    def full_many(self, p: np.ndarray) -> np.ndarray:
        """All parameters at plane points ``p`` (shape (..., 2))."""
        p = np.asarray(p, dtype=float)
        x = np.broadcast_to(self.x_fixed, p.shape[:-1] + self.x_fixed.shape).copy()
        x[..., self.ij[0]] = p[..., 0]
        x[..., self.ij[1]] = p[..., 1]
        return x

    def _make_fit(self) -> np.ndarray | None:
        n = self.n
        nodes = np.cos(np.pi * (np.arange(n + 1) + 0.5) / (n + 1))
        uu, vv = np.meshgrid(nodes, nodes, indexing="ij")
        pts = self.center + 0.5 * self.width * np.stack([uu, vv], axis=-1)
        try:
            f = self.eq.coefficients(self.full_many(pts))  # (n+1, n+1, n+1 coeffs)
        except Exception:  # a coefficient function that does not vectorize: use it as is
            return None
        vinv = np.linalg.inv(np.polynomial.chebyshev.chebvander(nodes, n))
        c = np.einsum("ap,bq,pqk->abk", vinv, vinv, f)
        rng = np.random.default_rng(12345)
        probe = self.center + 0.5 * self.width * rng.uniform(-1.0, 1.0, (4, 2))
        exact = self.eq.coefficients(self.full_many(probe))
        approx = np.array([self._eval(c, p)[0] for p in probe])
        scale = np.max(np.abs(f), axis=(0, 1)) + 1e-300
        if not np.all(np.abs(approx - exact) <= 1e-9 * scale):
            return None
        return c

    def _eval(self, c: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        u = 2.0 * (float(p[0]) - self._cw[0]) / self._cw[2]
        v = 2.0 * (float(p[1]) - self._cw[1]) / self._cw[3]
        tu, du = _cheb(u, n)
        tv, dv = _cheb(v, n)
        # T(u) T(v), T'(u) T(v) and T(u) T'(v) against the coefficient tensor in one product
        basis = np.array([[a * b for a in tu for b in tv], [a * b for a in du for b in tv],
                          [a * b for a in tu for b in dv]])
        res = basis @ c.reshape((n + 1) ** 2, -1)
        return res[0], np.column_stack([res[1] * self._scale[0], res[2] * self._scale[1]])

    def coefficients_and_gradient(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F (n+1,) and dF/d(x, y) (n+1, 2) at plane point ``p`` (raw parameter units)."""
        if self._fit is not None:
            return self._eval(self._fit, p)
        return self.eq.gradient(self.full(p), self.ij)

    def leaving(self, p: np.ndarray, dx: np.ndarray) -> bool:
        """``p`` is on a limit line and ``dx`` points out of the rectangle there."""
        tol = 1e-12 * self.width
        return bool(np.any((np.abs(p - self.lo) <= tol) & (dx < 0)) or np.any((np.abs(p - self.hi) <= tol) & (dx > 0)))

    def inside(self, p: np.ndarray, slack: float = 1e-12) -> bool:
        """``p`` lies in the rectangle (to ``slack`` of its widths)."""
        return bool(np.all(p >= self.lo - slack * self.width) and np.all(p <= self.hi + slack * self.width))

    def exit_fraction(self, p: np.ndarray, dx: np.ndarray) -> float:
        """The part of the step ``dx`` from ``p`` that stays inside the rectangle (0 to 1)."""
        tau = 1.0
        for i in range(2):
            if dx[i] > 0 and p[i] + dx[i] > self.hi[i]:
                tau = min(tau, (self.hi[i] - p[i]) / dx[i])
            elif dx[i] < 0 and p[i] + dx[i] < self.lo[i]:
                tau = min(tau, (self.lo[i] - p[i]) / dx[i])
        return max(tau, 0.0)


def _cheb(u: float, n: int) -> tuple[list[float], list[float]]:
    """Chebyshev T_0..T_n and their derivatives at u."""
    t = [1.0, u]
    d = [0.0, 1.0]
    for k in range(2, n + 1):
        t.append(2.0 * u * t[k - 1] - t[k - 2])
        d.append(2.0 * t[k - 1] + 2.0 * u * d[k - 1] - d[k - 2])
    return t[: n + 1], d[: n + 1]


def rot_right(v: np.ndarray) -> np.ndarray:
    """``v`` turned a right angle clockwise: along a boundary, with the gradient of the
    crossing root's real part as ``v``, the direction that keeps the stable side on the right."""
    return np.array([v[1], -v[0]])
