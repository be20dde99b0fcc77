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

Steps that respect kinks (:func:`adaptive_jacobian`)
----------------------------------------------------

JSBSim models are piecewise smooth: tables interpolate linearly (a slope change at every
breakpoint), drag goes with ``abs(elevator)`` or ``abs(beta)``, travel is asymmetric
about 0, commands are clipped. A kink at ``c`` inside a stencil spoils a central
formula by O(jump in slope), not O(h^p), and the same-stencil spread ``|D5 - D3|``
barely sees it: both formulas are antisymmetric in the points, so the even part of the
kink cancels in both. With the slope jump ``J`` at ``c = t h`` (0 < t < 1) the 5-point
error is ``J (6 - 7t) / 12`` while ``|D5 - D3| = J t / 12``: 2 % for a 36 % error at
t = 0.2 (the A320 case of issue 12).

The centre value ``f0 = f(x0)`` costs one evaluation for all columns and gives the
one-sided three-point slopes (the formula the travel ends of controls already needed)::

    F(h) = (-3 f0 + 4 f(+h) - f(+2h)) / (2h)       (forward)
    B(h) = ( 3 f0 - 4 f(-h) + f(-2h)) / (2h)       (backward)

``F - B = -(f(2h) - 4 f(h) + 6 f0 - 4 f(-h) + f(-2h)) / (2h)``, the fourth difference:
``O(h^3 f'''')`` for a smooth ``f``, but ``J`` for a kink at the centre and
``J |1 - 3t/2|`` (0 < t < 1) or ``J (1 - t/2)`` (1 < t < 2) for one at ``t h``. ``F`` is
the one-sided slopes at two step sizes extrapolated (``F = 2 s(h) - s(2h)``, with
``s(h) = (f(h) - f0) / h``), and ``D5 - D3 = (D3(h) - D3(2h)) / 3`` compares the central
slopes at two step sizes: both spreads are two-step spreads, one odd and one even in
the points. Per entry::

    S = |Dp - Dq|          same-stencil spread (q: 3 for p = 5, 5 for p = 3 and 7)
    K = |F(h) - B(h)|      spread of the two sides

For one kink anywhere in the stencil of a piecewise-linear ``f`` the error of the
5-point value is at most ``2 max(S, K)`` (worst at t = 2/3, where K = 0 and the error
is 2 S), so ``max(S, K)`` is at least half the error; for a smooth ``f``, K ~ h^3 is
far below S ~ h^2. The procedure:

1. At Appendix B's step ``h`` a column is *smooth* when every entry has
   ``S <= SPREAD_REL_TOL`` (0.5 %) and ``K <= SIDES_REL_TOL`` (0.1 %) of its size, or
   below the floors of :func:`flag_large_errors` and a rounding floor
   ``1000 eps F_i / h`` (``F_i`` the largest ``|f_i|`` evaluated). A smooth column keeps
   the base result: its value is bit for bit :func:`jacobian_with_error`'s and it costs
   no evaluation beyond ``f0``.
2. Otherwise the step is halved, ``h_k = h / 2^k`` (two evaluations per level, ``±h_k``:
   ``±2 h_k`` are the previous level's ``±h_{k-1}``) and the test is repeated on the
   stencil ``±h_k, ±2 h_k``. The first smooth level gives the value (5-point formula;
   3-point when 3 points were asked): the stencil has left the kink, and the formulas
   at ``h_k`` and ``2 h_k`` agree on both sides.
3. A kink *at* the trim never leaves the stencil: K does not shrink, while each side's
   slope converges. When ``F`` agrees with itself over three successive step sizes
   (within 0.1 % of its size, the tolerance K failed), and so does ``B`` -- or over two
   when both sides are straight at the smaller step (``|s(2h) - s(h)|`` within 0.5 %: the
   V of a table breakpoint or an ``abs()``, found after one halving) -- the column is a
   *kink at the trim*:
   left slope ``B``, right slope ``F``; the value is their mean (the limit of the
   central formulas as h -> 0, the slope of the even-symmetric part: 0 for a V-shaped
   drag) and the error ``|F - B| / 2``, the distance to either side. A kink closer to
   the trim than about 0.1 % of the step is found this way: no useful perturbation
   tells it from one at the trim.
4. After ``max_halvings`` levels (default :data:`MAX_HALVINGS`, h/64) with neither, the
   last level's value is kept with the error ``max(S, K, |D(h_K) - D(h_{K-1})|)`` and a
   reason (a jump, noise, or kinks closer together than the smallest step).

A column whose stencil would cross a bound (a control at the end of its travel, where
JSBSim clips the command) uses ``F(h)`` or ``B(h)`` into the travel
(:func:`one_sided_derivative`); its same-stencil estimate is ``|F(h) - s(h)|`` as
before, and one more point, ``f(±h/2)``, gives the two-step spread
``|F(h) - F(h/2)|``; the step is halved while that spread exceeds 0.5 %.

Error reported: ``max(S, K)`` at the accepted level for central columns (with the terms
of 3 and 4 for a kink at the trim or an unresolved column) and
``max(|F - s|, |F(h) - F(h/2)|)`` for one-sided ones. Every column gets a
:class:`ColumnRecord` (step, formula, reason, kink at the trim, both slopes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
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
    "adaptive_jacobian",
    "ColumnRecord",
    "one_sided_derivative",
    "SPREAD_REL_TOL",
    "SIDES_REL_TOL",
    "MAX_HALVINGS",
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
    out = _evaluate_points(f, pts.reshape(n * n_off, n), batched)
    return out.reshape(n, n_off, out.shape[1])


def _evaluate_points(f, pts: np.ndarray, batched: bool) -> np.ndarray:
    """``f`` at each row of ``pts`` (n_points, n_in): shape (n_points, n_out)."""
    n_pts = pts.shape[0]
    if batched:
        out = np.asarray(f(pts), dtype=float)
        if out.ndim == 1 and out.shape[0] == n_pts:
            out = out[:, None]
        if out.ndim != 2 or out.shape[0] != n_pts:
            raise UsageError(
                f"batched f must return shape ({n_pts}, n_out) for {n_pts} points; got {out.shape}")
    else:
        got = [f(p) for p in pts]
        try:
            # One conversion for all points (f's vectors of one length, the usual case).
            out = np.array(got, dtype=float)
        except ValueError:
            out = None
        if out is None or out.ndim != 2:
            rows = [np.asarray(r, dtype=float).reshape(-1) for r in got]
            size = rows[0].size
            if any(r.size != size for r in rows):
                raise UsageError(f"f must return vectors of one length; got lengths {sorted({r.size for r in rows})}")
            out = np.array(rows)
    return out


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
        The steps used, in units of the inputs (the base steps for
        :func:`adaptive_jacobian`, whose ``columns`` give the step each column took).
    evaluations : int
        Number of points at which ``f`` was evaluated (``n_in * 4`` for 3 and 5
        points, ``n_in * 6`` for 7).
    columns : tuple of ColumnRecord
        One per column from :func:`adaptive_jacobian`; empty from
        :func:`jacobian_with_error`.
    """

    value: np.ndarray
    error: np.ndarray
    points: int
    steps: np.ndarray
    evaluations: int
    columns: tuple = ()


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


# ----------------------------------------------------------- kink-aware steps

SPREAD_REL_TOL = 5e-3
"""Largest same-stencil or two-step spread of a smooth column, as a fraction of the entry."""

SIDES_REL_TOL = 1e-3
"""Largest spread of the forward and backward slopes of a smooth column, as a fraction of
the entry (a smooth function gives O(h^3); a kink gives the jump in slope)."""

MAX_HALVINGS = 6
"""Halvings of the base step tried before a column is reported unresolved (h / 64)."""

_ROW_FLOOR = 1e-6
_ABS_FLOOR = 1e-10
# Rounding floor of a slope at step h: _NOISE_ULPS * eps * (largest |f_i| seen) / h.
_NOISE_ULPS = 1e3
# A stencil reaching past a bound by less than this still counts as inside it (control
# units; the slack the travel-end test always had).
_BOUND_SLACK = 1e-12


def one_sided_derivative(f0: np.ndarray, f1: np.ndarray, f2: np.ndarray, h: float,
                         direction: int) -> tuple[np.ndarray, np.ndarray]:
    """Three-point one-sided derivative from ``f(x0)``, ``f(x0 + d h)``, ``f(x0 + 2 d h)``.

    ``f'(x0) = d (-3 f0 + 4 f1 - f2) / (2h)`` with ``d = direction`` (+1 forward, -1
    backward); exact for quadratics, leading error ``-h^2 f'''/3``. Its estimate is the
    spread against the two-point slope ``d (f1 - f0) / h`` (an O(h f'') overestimate).

    Parameters
    ----------
    f0, f1, f2 : ndarray, shape (n_out,)
        ``f`` at the centre and one and two steps into the side ``direction``.
    h : float
        The step (> 0), units of the input.
    direction : {1, -1}

    Returns
    -------
    derivative, error : ndarray, shape (n_out,)
        Units of ``f`` per unit of the input.
    """
    d3 = direction * (-3 * f0 + 4 * f1 - f2) / (2 * h)
    d2 = direction * (f1 - f0) / h
    return d3, np.abs(d3 - d2)


def one_sided_direction(x0: float, h: float, reach: float, lower: float, upper: float) -> int:
    """+1 (forward) when ``x0 - reach h`` passes ``lower``, -1 (backward) when ``x0 + reach h``
    passes ``upper``, else 0 (a central stencil fits). ``lower`` is tested first."""
    if x0 - reach * h < lower - _BOUND_SLACK:
        return +1
    if x0 + reach * h > upper + _BOUND_SLACK:
        return -1
    return 0


@dataclass(frozen=True, eq=False)
class ColumnRecord:
    """How one column of :func:`adaptive_jacobian` was differentiated.

    Attributes
    ----------
    base_step : float
        The step asked for (Appendix B's), units of the input.
    step : float
        The step of the accepted formula, same units (``base_step / 2**halvings``).
    formula : str
        ``"central-3"``, ``"central-5"``, ``"central-7"``, ``"forward-3"``,
        ``"backward-3"`` or ``"mean-of-one-sided-3"`` (a kink at the trim).
    reason : str
        Why the step or formula differs from the base one; empty when the base step was
        kept.
    kink_at_trim : bool
        The left and right derivatives at ``x0`` differ: not linearizable there.
    left_slope, right_slope : ndarray, shape (n_out,), or None
        At a kink at the trim: the backward and forward derivatives. Else None.
    halvings : int
        How many times the base step was halved.
    evaluations : int
        Evaluations of ``f`` spent on this column (the shared centre not counted).
    slope_floor : ndarray, shape (n_out,), or None
        At a kink at the trim: per row, the size below which a slope is rounding or
        negligible (the floors of the tests), for :meth:`left_right_max_rel_diff`.
    rough_left_slope, rough_right_slope : ndarray, shape (n_out,), or None
        For a central column whose base stencil was not smooth and that is not a kink at
        the trim: the backward and forward slopes of the last stencil that was not smooth
        (step ``rough_step``). Rows where they differ are the rows a kink near the trim
        touches. Else None.
    rough_step : float or None
        The step of that stencil: it reaches ``2 rough_step`` from ``x0``, so a kink
        lies within that distance (and beyond ``2 step`` when the column was resolved).
    """

    base_step: float
    step: float
    formula: str
    reason: str
    kink_at_trim: bool
    left_slope: np.ndarray | None
    right_slope: np.ndarray | None
    halvings: int
    evaluations: int
    slope_floor: np.ndarray | None = None
    rough_left_slope: np.ndarray | None = None
    rough_right_slope: np.ndarray | None = None
    rough_step: float | None = None

    def left_right_max_rel_diff(self, rows: slice | Sequence[int] = slice(None),
                                floor: np.ndarray | float = 0.0) -> float | None:
        """``max |right - left| / max(|left|, |right|)`` over ``rows`` whose larger side passes
        ``floor`` (None unless a kink at the trim; 0.0 when no row passes)."""
        if self.left_slope is None or self.right_slope is None:
            return None
        left, right = np.asarray(self.left_slope)[rows], np.asarray(self.right_slope)[rows]
        size = np.maximum(np.abs(left), np.abs(right))
        keep = size > (np.asarray(floor)[rows] if np.ndim(floor) else floor)
        return float(np.max(np.abs(right - left)[keep] / size[keep])) if np.any(keep) else 0.0


def _bounds(values, n: int, default: float, what: str) -> np.ndarray:
    if values is None:
        return np.full(n, default)
    arr = np.asarray(values, dtype=float)
    if arr.shape != (n,) or np.any(np.isnan(arr)):
        raise UsageError(f"{what} must have one number (or +-inf) per element of x0 ({n}); got {values!r}")
    return arr


# (offsets, weights S, DIV) of each central formula, as plain tuples (stencil() rebuilt per call
# would cost more than the arithmetic).
_CENTRAL = {p: (tuple(int(c) for c in np.cumsum(r)), s, div) for p, (r, s, div) in _JACMAT_CONSTANTS.items()}


def _central(v: dict, h, points: int) -> np.ndarray:
    """The ``points``-point formula on ``v[c] = f(x0 + c h)`` (arrays, one column per input),
    summed in JACMAT's order as :func:`jacmat` does, so a column kept at its base step is
    bit for bit :func:`jacmat`'s."""
    offsets, s, div = _CENTRAL[points]
    acc = np.zeros_like(v[1])
    for s_k, c in zip(s, offsets):
        acc += s_k * v[c]
    return acc / (div * h)


def _rel(spread: np.ndarray, size: np.ndarray, floor: np.ndarray) -> float:
    """Largest ``spread / max(|size|, floor)`` in % (for the reasons)."""
    return float(100.0 * np.max(spread / np.maximum(np.abs(size), floor)))


# Rows: the 5-point and 3-point central formulas, F(h), B(h), and the one-sided slopes s(h),
# s(2h) forward and backward, on f at offsets -2, -1, 0, 1, 2 (in steps, times 1/h).
_LEVEL = np.array([
    [1 / 12, -8 / 12, 0.0, 8 / 12, -1 / 12],
    [0.0, -0.5, 0.0, 0.5, 0.0],
    [0.0, 0.0, -1.5, 2.0, -0.5],
    [0.5, -2.0, 1.5, 0.0, 0.0],
    [0.0, 0.0, -1.0, 1.0, 0.0],
    [0.0, 0.0, -0.5, 0.0, 0.5],
    [0.0, -1.0, 1.0, 0.0, 0.0],
    [-0.5, 0.0, 0.5, 0.0, 0.0],
])


def _refined_level(v: dict, f0: np.ndarray, hk: float, points: int, fl: np.ndarray):
    """One column at a halved step ``hk``, from ``v[c] = f(x0 + c hk)`` (c = -2, -1, 1, 2) and
    ``f0``, as one product: value (5-point; 3-point for ``points=3``), same-stencil spread,
    forward and backward slopes, side spread, bend of the sides (``max |s(2h) - s(h)|``) and
    smoothness against the floors ``fl``. The value need not be :func:`jacmat`'s bit for bit:
    no base result has this step."""
    r = _LEVEL @ np.array((v[-2], v[-1], f0, v[1], v[2])) / hk
    d, ref = (r[1], r[0]) if points == 3 else (r[0], r[1])
    spread = np.abs(d - ref)
    sides = np.abs(r[2] - r[3])
    bend = np.maximum(np.abs(r[5] - r[4]), np.abs(r[7] - r[6]))
    smooth = bool((spread <= np.maximum(SPREAD_REL_TOL * np.abs(d), fl)).all()
                  and (sides <= np.maximum(SIDES_REL_TOL * np.abs(d), fl)).all())
    return d, spread, r[2], r[3], sides, bend, smooth


def adaptive_jacobian(f: Callable[[np.ndarray], np.ndarray], x0: Sequence[float] | np.ndarray,
                      steps: Sequence[float] | np.ndarray | float, points: int = 5, *,
                      lower: Sequence[float] | np.ndarray | None = None,
                      upper: Sequence[float] | np.ndarray | None = None,
                      batched: bool = False, max_halvings: int = MAX_HALVINGS) -> JacobianEstimate:
    """Jacobian by JACMAT's formula with steps that respect kinks (see the module docstring).

    Parameters
    ----------
    f, x0, steps, points, batched
        As for :func:`jacmat`; ``steps`` are the base steps (Appendix B's).
    lower, upper : array_like, shape (n_in,), optional
        Bounds of each input (``-inf``/``inf`` for none): a column whose stencil would
        pass one takes the one-sided formula into the range.
    max_halvings : int
        Halvings of a column's step tried before it is reported unresolved (>= 2).

    Returns
    -------
    JacobianEstimate
        ``value`` and ``error`` (n_out, n_in), the base ``steps``, the evaluations spent
        (the centre included) and one :class:`ColumnRecord` per column.
    """
    _check_points(points)
    x, h = _check_inputs(x0, steps)
    if int(max_halvings) != max_halvings or max_halvings < 2:
        raise UsageError(f"max_halvings must be an integer >= 2; got {max_halvings!r}")
    n = x.size
    lo = _bounds(lower, n, -math.inf, "lower")
    hi = _bounds(upper, n, math.inf, "upper")
    reach = max(2, (points - 1) // 2)
    direction = [one_sided_direction(x[j], h[j], reach, lo[j], hi[j]) for j in range(n)]
    cache: dict[tuple[int, float], np.ndarray] = {}
    spent = np.zeros(n, dtype=int)

    def run(requests: list[tuple[int, float]]) -> np.ndarray:
        # (j, c): f at x0 + c h_j e_j, c in base steps; j = -1 is the centre.
        cols = np.array([j for j, _ in requests])
        offs = np.array([c for _, c in requests])
        pts = np.repeat(x[None, :], len(requests), axis=0)
        moved = np.flatnonzero(cols >= 0)
        pts[moved, cols[moved]] = x[cols[moved]] + offs[moved] * h[cols[moved]]
        out = _evaluate_points(f, pts, batched)
        cache.update(zip(requests, out))
        spent[:] += np.bincount(cols[moved], minlength=n)
        return out

    central = [j for j in range(n) if not direction[j]]
    sided = [j for j in range(n) if direction[j]]
    base_offsets = _CENTRAL[max(points, _REFERENCE_POINTS[points])][0]
    first = [(-1, 0.0)]
    for j in range(n):
        if direction[j]:
            first += [(j, direction[j] * c) for c in (1.0, 2.0, 0.5)]
        else:
            first += [(j, float(c)) for c in base_offsets]
    out0 = run(first)
    big = np.abs(out0).max(axis=0)
    row0 = {key: i for i, key in enumerate(first)}
    f0 = cache[(-1, 0.0)]
    n_out = f0.size
    eps = np.finfo(float).eps

    value = np.zeros((n_out, n))
    error = np.zeros((n_out, n))
    records: list[ColumnRecord | None] = [None] * n

    # Level 0 of every central column at once (the row scales of the floors need them all).
    hc = h[central]
    base = np.zeros((n_out, n))
    for j in sided:
        base[:, j] = one_sided_derivative(f0, cache[(j, direction[j] * 1.0)], cache[(j, direction[j] * 2.0)],
                                          h[j], direction[j])[0]
    if central:
        v0 = {c: out0[[row0[(j, float(c))] for j in central]].T for c in base_offsets}
        base[:, central] = _central(v0, hc, points)
    row_max = np.abs(base).max(axis=1)
    row_floor = np.maximum(_ROW_FLOOR * row_max, _ABS_FLOOR)
    noise = _NOISE_ULPS * eps * big

    def floor(hk: np.ndarray) -> np.ndarray:
        return np.maximum(row_floor[:, None], noise[:, None] / np.atleast_1d(hk)[None, :])

    history: dict[int, dict] = {}
    active: list[int] = []
    if central:
        fl0 = floor(hc)
        d = base[:, central]
        # np.tensordot(_LEVEL, stacked, axes=1) without its bookkeeping: the same product.
        stacked = np.stack((v0[-2], v0[-1], np.broadcast_to(f0[:, None], d.shape), v0[1], v0[2]))
        r = np.dot(_LEVEL, stacked.reshape(5, -1)).reshape((_LEVEL.shape[0],) + d.shape) / hc
        # The reference of the base value: D3 for 5 points, D5 for 3 and 7 (as jacobian_with_error).
        spread = np.abs(d - r[1 if points == 5 else 0])
        fw, bw = r[2], r[3]
        sides = np.abs(fw - bw)
        smooth = ((spread <= np.maximum(SPREAD_REL_TOL * np.abs(d), fl0)).all(axis=0)
                  & (sides <= np.maximum(SIDES_REL_TOL * np.abs(d), fl0)).all(axis=0))
        kept = np.asarray(central)[smooth]
        value[:, kept], error[:, kept] = d[:, smooth], np.maximum(spread[:, smooth], sides[:, smooth])
        formula = f"central-{points}"
        for col, j in enumerate(central):
            if smooth[col]:
                step = float(h[j])
                records[j] = ColumnRecord(step, step, formula, "", False, None, None, 0, int(spent[j]))
            else:
                active.append(j)
                history[j] = {"sides": [(fw[:, col], bw[:, col])], "values": [d[:, col]],
                              "first": (_rel(sides[:, col], d[:, col], fl0[:, col]),
                                        _rel(spread[:, col], d[:, col], fl0[:, col]))}

    def one_sided_level(j: int, k: int) -> bool:
        dj = direction[j]
        scale = 2.0 ** -k
        hk = h[j] * scale

        def v(c: float) -> np.ndarray:
            return cache[(j, dj * c * scale)]

        d3, e1 = one_sided_derivative(f0, v(1.0), v(2.0), hk, dj)
        half = one_sided_derivative(f0, v(0.5), v(1.0), 0.5 * hk, dj)[0]
        two_step = np.abs(d3 - half)
        fl = np.maximum(row_floor, noise / (0.5 * hk))
        done = bool((two_step <= np.maximum(SPREAD_REL_TOL * np.abs(d3), fl)).all())
        if done or k >= max_halvings:
            value[:, j], error[:, j] = d3, np.maximum(e1, two_step)
            side = "lower" if dj > 0 else "upper"
            if k == 0 and done:
                reason = ""
            elif done:
                reason = (f"at the {side} end of its travel, and not smooth within the one-sided stencil: "
                          f"step h/{2 ** k}, where two step sizes agree")
            else:
                reason = (f"at the {side} end of its travel, and not smooth within the one-sided stencil "
                          f"down to h/{2 ** k}: value at the smallest step")
            records[j] = ColumnRecord(float(h[j]), float(hk), "forward-3" if dj > 0 else "backward-3", reason,
                                      False, None, None, k, int(spent[j]))
            return True
        return False

    def central_refined(j: int, k: int, d, spread, fw, bw, sides, bend, smooth, fl) -> bool:
        """Decide column j at level k >= 1 from its level statistics; True when finished."""
        hk = h[j] * 2.0 ** -k
        q = 3 if points == 3 else 5
        st = history[j]
        st["sides"].append((fw, bw))
        st["values"].append(d)
        if smooth:
            value[:, j], error[:, j] = d, np.maximum(spread, sides)
            rough_fw, rough_bw = st["sides"][-2]
            records[j] = ColumnRecord(
                float(h[j]), float(hk), f"central-{q}",
                f"not smooth inside the base stencil (forward and backward slopes {st['first'][0]:.3g} % apart, "
                f"same-stencil spread {st['first'][1]:.3g} %): step h/{2 ** k}, where the stencil is smooth",
                False, None, None, k, int(spent[j]), rough_left_slope=rough_bw.copy(),
                rough_right_slope=rough_fw.copy(), rough_step=float(2.0 * hk))
            return True
        last = st["sides"][-3:]
        # Each side's slope agrees (within SIDES_REL_TOL, the test that found the kink) over
        # three step sizes, or over two when both sides are straight at this step (within
        # SPREAD_REL_TOL: a V, the kink of a table or an abs() at the trim).
        tols = [np.maximum(SIDES_REL_TOL * np.abs(last[-1][which]), fl) for which in (0, 1)]
        size = np.minimum(np.abs(fw), np.abs(bw))
        straight = bool((bend <= np.maximum(SPREAD_REL_TOL * size, fl)).all())
        if k >= 2 or straight:
            converged = True
            for which in (0, 1):
                converged &= bool((np.abs(last[-1][which] - last[-2][which]) <= tols[which]).all())
                if not straight:
                    converged &= bool((np.abs(last[-2][which] - last[-3][which]) <= tols[which]).all())
            if converged:
                value[:, j] = 0.5 * (fw + bw)
                error[:, j] = np.maximum(0.5 * sides, np.maximum(np.abs(fw - last[-2][0]), np.abs(bw - last[-2][1])))
                rec = ColumnRecord(float(h[j]), float(hk), "mean-of-one-sided-3", "", True, bw.copy(), fw.copy(),
                                   k, int(spent[j]), fl.copy())
                diff = rec.left_right_max_rel_diff(floor=fl)
                records[j] = replace(rec, reason=f"kink at the trim: left and right slopes differ by up to "
                                                 f"{100.0 * diff:.3g} % (steps down to h/{2 ** k}); "
                                                 f"the value is their mean")
                return True
        if k >= max_halvings:
            value[:, j] = d
            error[:, j] = np.maximum(np.maximum(spread, sides), np.abs(d - st["values"][-2]))
            records[j] = ColumnRecord(
                float(h[j]), float(hk), f"central-{q}",
                f"not smooth down to h/{2 ** k} (forward and backward slopes {_rel(sides, d, fl):.3g} % apart "
                f"there): value at the smallest step", False, None, None, k, int(spent[j]),
                rough_left_slope=bw.copy(), rough_right_slope=fw.copy(), rough_step=float(hk))
            return True
        return False

    active += [j for j in sided if not one_sided_level(j, 0)]
    k = 0
    while active:
        k += 1
        requests = []
        for j in active:
            if direction[j]:
                requests.append((j, direction[j] * 2.0 ** -(k + 1)))
            else:
                requests += [(j, -(2.0 ** -k)), (j, 2.0 ** -k)]
        run(requests)
        still = [j for j in active if direction[j] and not one_sided_level(j, k)]
        cols = [j for j in active if not direction[j]]
        scale = 2.0 ** -k
        for j in cols:
            # Few columns get here: one at a time, on 1-D arrays.
            hk = float(h[j] * scale)
            fl = np.maximum(row_floor, noise / hk)
            stats = _refined_level({c: cache[(j, c * scale)] for c in (-2, -1, 1, 2)}, f0, hk, points, fl)
            if not central_refined(j, k, *stats, fl):
                still.append(j)
        active = still
    return JacobianEstimate(value=value, error=error, points=points, steps=h.copy(), evaluations=len(cache),
                            columns=tuple(records))
