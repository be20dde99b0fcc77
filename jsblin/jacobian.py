"""Jacobians by the Lagrange central-difference formulas of TM-78710 (JACMAT).

TM-78710 Eq. 8-10 differentiate the Lagrange interpolating polynomial through 3, 5
or 7 equally spaced points centred on the nominal value. Subroutine JACMAT
(Appendix A) evaluates them with, for ``IPNTS`` = 2, 4, 6:

====== ======================== ============================== =====
points R (cumulative increments) S (weights)                    DIV
====== ======================== ============================== =====
3      -1, 2                    -1, 1                          2
5      -2, 1, 2, 1              1, -8, 8, -1                   12
7      -3, 1, 1, 2, 1, 1        -1, 9, -45, 45, -9, 1          60
====== ======================== ============================== =====

JACMAT adds ``R(K)*DELTA(J)`` to ``XNOM(J)`` in turn without resetting it, so the
evaluation offsets are the running sums of R: ``±1``; ``-2, -1, 1, 2``;
``-3, -2, -1, 1, 2, 3`` (in steps). The centre point carries no weight and is
never evaluated. Here each perturbed point is formed directly as ``x0[j] + c*h[j]``
(not by accumulation) so no rounding builds up between points.

``dfi/dxj = sum_k S_k f_i(x0 + c_k h_j e_j) / (DIV h_j)``

The formulas are exact for polynomials of degree up to 2, 4, 6 respectively; their
leading truncation errors are ``h^2 f'''/6``, ``-h^4 f^(5)/30`` and ``h^6 f^(7)/140``.

:func:`jacobian_with_error` also returns an error estimate for every entry (the
linearity indicator of TM-78710 p. 9); :func:`flag_large_errors` picks the entries
whose estimate exceeds a fraction of their size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from jsblin.errors import UsageError

__all__ = [
    "POINTS",
    "stencil",
    "jacmat",
    "jacobian_with_error",
    "JacobianEstimate",
    "ErrorFlag",
    "flag_large_errors",
]

POINTS = (3, 5, 7)

# JACMAT's DATA, transcribed from the Appendix A listing: (R, S, DIV).
_JACMAT_CONSTANTS: dict[int, tuple[tuple[float, ...], tuple[float, ...], float]] = {
    3: ((-1.0, 2.0), (-1.0, 1.0), 2.0),
    5: ((-2.0, 1.0, 2.0, 1.0), (1.0, -8.0, 8.0, -1.0), 12.0),
    7: ((-3.0, 1.0, 1.0, 2.0, 1.0, 1.0), (-1.0, 9.0, -45.0, 45.0, -9.0, 1.0), 60.0),
}

# For each requested formula: the formula whose spread against it is the error
# estimate. 5 and 7 compare with the next lower order on a subset of their own
# points (no extra evaluations); 3 has no lower central formula, so it compares
# with the 5-point one, which costs two extra evaluations per column at +-2h.
_REFERENCE_POINTS = {3: 5, 5: 3, 7: 5}


def stencil(points: int) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (in steps) and weights of JACMAT's ``points``-point formula.

    Parameters
    ----------
    points : {3, 5, 7}
        The Lagrange formula (JACMAT's ``IPNTS + 1``).

    Returns
    -------
    offsets : ndarray, shape (points - 1,)
        Where ``f`` is evaluated, in units of the step: the running sum of JACMAT's R.
    weights : ndarray, shape (points - 1,)
        ``S / DIV``, so that ``df/dx = sum(weights * f(x0 + offsets*h)) / h``.
    """
    _check_points(points)
    r, s, div = _JACMAT_CONSTANTS[points]
    return np.cumsum(r), np.asarray(s) / div


def _check_points(points: int) -> None:
    if points not in POINTS:
        raise UsageError(f"points must be 3, 5 or 7 (the Lagrange formulas of TM-78710 Eq. 8-10); got {points!r}")


def _check_inputs(x0, steps) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x0, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise UsageError(f"x0 must be a non-empty 1-D vector; got shape {x.shape}")
    h = np.asarray(steps, dtype=float)
    if h.ndim == 0:
        h = np.full(x.shape, float(h))
    if h.shape != x.shape:
        raise UsageError(f"steps must have one entry per element of x0 ({x.size}); got shape {h.shape}")
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise UsageError(f"x0[{bad}] must be finite; got {x[bad]!r}")
    bad_steps = ~(np.isfinite(h) & (h > 0.0))
    if np.any(bad_steps):
        bad = int(np.flatnonzero(bad_steps)[0])
        raise UsageError(f"steps[{bad}] must be a finite positive size; got {h[bad]!r}")
    return x, h


def _evaluate(f, x0: np.ndarray, h: np.ndarray, offsets: np.ndarray, batched: bool) -> np.ndarray:
    """``f`` at ``x0 + c h_j e_j`` for every column j and offset c: shape (n_in, n_off, n_out)."""
    n = x0.size
    n_off = offsets.size
    # Row (j, k) of the point array is x0 with element j moved by offsets[k]*h[j].
    pts = np.repeat(x0[None, :], n * n_off, axis=0).reshape(n, n_off, n)
    idx = np.arange(n)
    pts[idx, :, idx] = x0[:, None] + offsets[None, :] * h[:, None]
    pts = pts.reshape(n * n_off, n)
    if batched:
        out = np.asarray(f(pts), dtype=float)
        if out.ndim == 1 and out.shape[0] == n * n_off:
            out = out[:, None]
        if out.ndim != 2 or out.shape[0] != n * n_off:
            raise UsageError(
                f"batched f must return shape ({n * n_off}, n_out) for {n * n_off} points; got {out.shape}")
    else:
        rows = [np.asarray(f(p), dtype=float).reshape(-1) for p in pts]
        sizes = {r.size for r in rows}
        if len(sizes) != 1:
            raise UsageError(f"f must return vectors of one length; got lengths {sorted(sizes)}")
        out = np.vstack(rows)
    return out.reshape(n, n_off, out.shape[1])


def _combine(values: np.ndarray, offsets: np.ndarray, h: np.ndarray, points: int) -> np.ndarray:
    """Apply the ``points``-point weights to evaluations taken at ``offsets``: (n_out, n_in)."""
    own_offsets, _ = stencil(points)
    _, s, div = _JACMAT_CONSTANTS[points]
    # Sum S_k f_k in JACMAT's order (K = 1..IPNTS), then divide by DIV*h once.
    acc = np.zeros((values.shape[2], values.shape[0]))
    for s_k, c in zip(s, own_offsets):
        acc += s_k * values[:, int(np.flatnonzero(offsets == c)[0]), :].T
    return acc / (div * h[None, :])


def jacmat(f: Callable[[np.ndarray], np.ndarray], x0: Sequence[float] | np.ndarray,
           steps: Sequence[float] | np.ndarray | float, points: int = 5, *,
           batched: bool = False) -> np.ndarray:
    """Jacobian of ``f`` at ``x0`` by the Lagrange central formula (TM-78710 JACMAT).

    Parameters
    ----------
    f : callable
        ``f(x) -> y`` with ``x`` of shape (n_in,) and ``y`` of shape (n_out,); or, with
        ``batched=True``, ``f(X) -> Y`` with ``X`` of shape (n_points, n_in) and ``Y`` of
        shape (n_points, n_out), one row per point.
    x0 : array_like, shape (n_in,)
        Nominal point, in the units of ``f``'s argument.
    steps : array_like, shape (n_in,) or float
        Perturbation size per element of ``x0`` (JACMAT's DELTA), same units; each
        finite and > 0.
    points : {3, 5, 7}
        Lagrange formula: Eq. 8 (3), Eq. 9 (5) or Eq. 10 (7).
    batched : bool
        Evaluate all ``n_in * (points - 1)`` perturbed points in one call of ``f``.

    Returns
    -------
    ndarray, shape (n_out, n_in)
        ``J[i, j] = df_i/dx_j``, in units of ``f_i`` per unit of ``x_j``.

    Raises
    ------
    UsageError
        ``points`` not 3, 5 or 7, a step not finite and positive, or ``f`` returning
        inconsistent shapes.
    """
    _check_points(points)
    x, h = _check_inputs(x0, steps)
    offsets, _ = stencil(points)
    values = _evaluate(f, x, h, offsets, batched)
    return _combine(values, offsets, h, points)


@dataclass(frozen=True, eq=False)
class JacobianEstimate:
    """A Jacobian and an estimate of the absolute error of each of its entries.

    Attributes
    ----------
    value : ndarray, shape (n_out, n_in)
        The requested ``points``-point Jacobian (identical to :func:`jacmat`'s).
    error : ndarray, shape (n_out, n_in)
        Estimated absolute error of each entry, same units: ``|value - reference|``
        where ``reference`` is the 3-point Jacobian for ``points=5``, the 5-point one
        for ``points=7`` and for ``points=3`` (see :func:`jacobian_with_error`).
    points : int
        The formula of ``value``: 3, 5 or 7.
    steps : ndarray, shape (n_in,)
        The steps used, in units of the inputs.
    evaluations : int
        Number of points at which ``f`` was evaluated (``n_in * 4`` for 3 and 5
        points, ``n_in * 6`` for 7).
    """

    value: np.ndarray
    error: np.ndarray
    points: int
    steps: np.ndarray
    evaluations: int


def jacobian_with_error(f: Callable[[np.ndarray], np.ndarray], x0: Sequence[float] | np.ndarray,
                        steps: Sequence[float] | np.ndarray | float, points: int = 5, *,
                        batched: bool = False) -> JacobianEstimate:
    """Jacobian by JACMAT's formula plus an error estimate for every entry.

    The estimate is the spread between two Lagrange formulas that share evaluations:

    * ``points=5``: ``error = |D5 - D3|``, with ``D3`` the 3-point formula on the
      ``±h`` points of the same stencil. No extra evaluations.
    * ``points=7``: ``error = |D7 - D5|``, with ``D5`` on the ``±h, ±2h`` points of
      the same stencil. No extra evaluations.
    * ``points=3``: no lower-order central formula exists, so ``f`` is also evaluated
      at ``±2h`` and ``error = |D3 - D5|``: two extra evaluations per column. ``value``
      is still the 3-point formula on ``±h`` alone.

    Why this bounds the error: when ``f`` is smooth over the stencil,
    ``D3 - f' ~ h^2 f'''/6`` dominates ``D5 - f' ~ h^4 f^(5)/30`` and ``D7 - f'``,
    so ``|Dp - Dq|`` approximates the truncation error of the LOWER formula. For 5 and
    7 points that is an overestimate of the requested formula's own error (by about
    the ratio of successive truncation terms); for 3 points it is the Richardson
    estimate of its leading error term (``D5`` is ``D3`` extrapolated from ``h`` and
    ``2h``). Either way the spread grows with the curvature of ``f`` across the
    stencil, which is the nonlinearity TM-78710 p. 9 reads from comparing the 3-,
    5- and 7-point models. It is not a bound when ``f`` is not smooth on the stencil
    (a table breakpoint or a limiter inside it); then the spread is typically large,
    which is the warning wanted. Rounding noise of ``f`` enters the spread as it
    enters the value.

    Parameters
    ----------
    f, x0, steps, points, batched
        As for :func:`jacmat`.

    Returns
    -------
    JacobianEstimate
    """
    _check_points(points)
    x, h = _check_inputs(x0, steps)
    ref = _REFERENCE_POINTS[points]
    offsets, _ = stencil(max(points, ref))
    values = _evaluate(f, x, h, offsets, batched)
    value = _combine(values, offsets, h, points)
    reference = _combine(values, offsets, h, ref)
    return JacobianEstimate(value=value, error=np.abs(value - reference), points=points,
                            steps=h.copy(), evaluations=int(values.shape[0] * values.shape[1]))


@dataclass(frozen=True)
class ErrorFlag:
    """One Jacobian entry whose error estimate is large.

    Attributes
    ----------
    row, col : str
        Output (row) and input (column) names, e.g. ``"w_dot"`` and ``"q"``.
    value : float
        The entry, units of the row per unit of the column.
    error : float
        Its estimated absolute error, same units.
    """

    row: str
    col: str
    value: float
    error: float

    @property
    def relative(self) -> float:
        """``error / |value|`` (inf for a zero entry)."""
        return self.error / abs(self.value) if self.value != 0.0 else math.inf

    def text(self, matrix: str = "A") -> str:
        """One line for a warning, e.g. ``A[w_dot, q]: estimated error 2.3 % of 63.0``."""
        where = f"{matrix}[{self.row}, {self.col}]"
        if self.value == 0.0:
            return f"{where}: estimated error {self.error:.3g} on an entry of 0"
        return f"{where}: estimated error {100.0 * self.relative:.3g} % of {self.value:.6g}"


def flag_large_errors(estimate: JacobianEstimate, names_out: Sequence[str], names_in: Sequence[str],
                      rel_tol: float = 0.01, row_floor: float = 1e-6,
                      abs_floor: float = 1e-10) -> list[ErrorFlag]:
    """Entries whose error estimate exceeds ``rel_tol`` of their size.

    Entry ``(i, j)`` is flagged when::

        error[i, j] > max(rel_tol * |value[i, j]|,
                          row_floor * max_k |value[i, k]|,
                          abs_floor)

    The two floors keep entries that are zero in all but rounding (a longitudinal
    derivative with respect to a lateral state of a symmetric aircraft, ~1e-12 of
    the row) from being flagged for a 100 % relative error that means nothing:

    * ``row_floor`` (default 1e-6): an error below a millionth of the row's largest
      entry is harmless in any response. Columns have different units, so this is a
      scale, not a tolerance; 1e-6 is far below any physically meaningful entry of
      the SI body-axis models (the smallest entries of TM-78710 Tables II-III are
      ~1e-5 of their row's largest) and far above double-precision rounding.
    * ``abs_floor`` (default 1e-10, in the entry's own SI units): for rows that are
      structurally zero, where the row scale is itself rounding noise.

    Parameters
    ----------
    estimate : JacobianEstimate
        From :func:`jacobian_with_error`.
    names_out : sequence of str
        Row names (``n_out``), e.g. ``"u_dot"``.
    names_in : sequence of str
        Column names (``n_in``).
    rel_tol : float
        Relative error allowed (0.01 is the 1 % of the CLI's warning).
    row_floor, abs_floor : float
        The floors above (dimensionless fraction; entry units).

    Returns
    -------
    list of ErrorFlag
        In row-major order; empty when nothing is flagged.
    """
    value = np.asarray(estimate.value, dtype=float)
    error = np.asarray(estimate.error, dtype=float)
    if len(names_out) != value.shape[0] or len(names_in) != value.shape[1]:
        raise UsageError(f"names must match the Jacobian's shape {value.shape}; "
                         f"got {len(names_out)} row names and {len(names_in)} column names")
    row_max = np.max(np.abs(value), axis=1, keepdims=True)
    limit = np.maximum(np.maximum(rel_tol * np.abs(value), row_floor * row_max), abs_floor)
    bad = ~(error <= limit)  # a NaN estimate (f returned NaN) is flagged too
    return [ErrorFlag(str(names_out[i]), str(names_in[j]), float(value[i, j]), float(error[i, j]))
            for i, j in zip(*np.nonzero(bad))]
