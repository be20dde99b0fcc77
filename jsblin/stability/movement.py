"""Root movement: how the roots of G move when the design parameters move (AEDC-TR-75 Sec. 2-3).

The tangent matrix of Eq. 20, A_ij = -(dG/dx_j) / (dG/dlambda) at root lambda_i, gives
Delta lambda = A Delta X (Eq. 21). After each step the error of the moved roots is
estimated, without solving G, from the coefficient-root relations: the product of the
roots (Eq. 22, error Eq. 29) and their sum (Eq. 23, error Eq. 30). When the error passes
the tolerance G is re-solved; the step is halved after two excessive errors in a row
and doubled after two acceptable ones in a row, never on one alone (the guard against
"racing", p. 17). Where two roots are about to meet (dG/dlambda -> 0, a multiple root)
the linear approximation is invalid; the next point is re-solved (a restart) and the
multiple-root point is located between the two points by the sign change of the pair's
discriminant.

Errors are reported in two forms:

- ``product_error`` = |prod(lambda) - (-1)^n F_0/F_n| and ``sum_error`` =
  |sum(lambda) + F_(n-1)/F_n|, Eq. 29 and 30 in the form the report evaluates in its
  Eq. 84 (the modulus of the difference; Eq. 29 as printed subtracts moduli, which can
  vanish for wrong roots of the right size).
- ``control_error`` = max(product_error / S, sum_error), S = max_k |prod_(i != k)
  lambda_i|: the product error divided by its sensitivity to one root, so both are in
  root units (1/s for time-domain systems) and one tolerance serves every equation.
  The sum error alone is blind whenever F_(n-1) is affine in X (then the sum of the
  linearly moved roots is exact), which is the case for every affine matrix (F_(n-1) =
  -trace A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from jsblin.errors import UsageError
from jsblin.stability.polynomial import CharacteristicEquation

__all__ = [
    "ErrorEstimate",
    "MultipleRoot",
    "RootMovement",
    "RootSolver",
    "StepController",
    "error_estimates",
    "tangent_matrix",
    "tangents_from_coefficients",
    "match_roots",
    "collision_risk",
    "march",
]


@dataclass(frozen=True)
class ErrorEstimate:
    """Error of a set of approximate roots from the coefficient-root relations.

    Attributes
    ----------
    product_error : float
        |prod(lambda) - (-1)^n F_0/F_n| (Eq. 22, 29), in root units to the power n.
    sum_error : float
        |sum(lambda) + F_(n-1)/F_n| (Eq. 23, 30), root units.
    control_error : float
        max(product_error / S, sum_error) with S the product's sensitivity to one root:
        the figure the step control compares with its tolerance, root units.
    """

    product_error: float
    sum_error: float
    control_error: float


@dataclass(frozen=True)
class MultipleRoot:
    """A point where two roots of G meet (dG/dlambda = 0 there).

    Attributes
    ----------
    point : ndarray, shape (l,)
        Design parameters at the estimated multiple-root point.
    s : float
        Its position along the path it was found on (path units).
    root : complex
        The double root (the mean of the meeting pair).
    roots : ndarray, shape (n,)
        All roots solved nearest to the point (at ``point`` itself, or at the closest
        solve when it was found by extrapolation).
    """

    point: np.ndarray
    s: float
    root: complex
    roots: np.ndarray


@dataclass(frozen=True, eq=False)
class RootMovement:
    """Roots followed along a straight path X(s) = X_start + s * direction by Eq. 21.

    Attributes
    ----------
    names : tuple of str
        Design parameter names.
    direction : ndarray, shape (l,)
        The path direction (parameter units per path unit).
    s : ndarray, shape (m,)
        Path position of every point, from 0.
    points : ndarray, shape (m, l)
        Design parameters at every point.
    roots : ndarray, shape (m, n), complex
        The roots carried along: moved by Eq. 21, replaced by G's exact roots where
        ``resolved``; each column is one root followed through the path.
    tangents : ndarray, shape (m, n), complex
        d lambda / d s at every point (Eq. 20 times the direction).
    steps : ndarray, shape (m,)
        The step that reached each point (0 for the first).
    resolved : ndarray of bool, shape (m,)
        True where G was solved at that point (the start when no roots were given, a
        re-start after an excessive error or near a multiple root).
    product_error, sum_error, control_error : ndarray, shape (m,)
        :class:`ErrorEstimate` of the moved roots at every point, before any re-solve
        (0 where the point was solved without a prediction, i.e. the start).
    multiple_roots : tuple of MultipleRoot
        Multiple-root points crossed by the path.
    solves : int
        Characteristic-equation solves this movement used.
    """

    names: tuple[str, ...]
    direction: np.ndarray
    s: np.ndarray
    points: np.ndarray
    roots: np.ndarray
    tangents: np.ndarray
    steps: np.ndarray
    resolved: np.ndarray
    product_error: np.ndarray
    sum_error: np.ndarray
    control_error: np.ndarray
    multiple_roots: tuple[MultipleRoot, ...]
    solves: int


def error_estimates(coefficients: np.ndarray, roots: np.ndarray) -> ErrorEstimate:
    """The Eq. 29 and Eq. 30 error estimates of ``roots`` against ``coefficients``.

    Parameters
    ----------
    coefficients : ndarray, shape (n + 1,)
        F_0 .. F_n at the point.
    roots : ndarray, shape (n,)
        Approximate roots there.
    """
    f = [float(v) for v in np.asarray(coefficients, dtype=float)]
    lam = [complex(v) for v in np.asarray(roots, dtype=complex).reshape(-1)]
    n = len(lam)
    # plain complex arithmetic: this runs at every step and n is small
    prefix = [1.0 + 0j]
    for v in lam:
        prefix.append(prefix[-1] * v)
    product_error = abs(prefix[-1] - (-1) ** n * f[0] / f[n])
    sum_error = abs(sum(lam) + f[n - 1] / f[n])
    if n == 1:
        return ErrorEstimate(product_error, sum_error, max(product_error, sum_error))
    suffix = 1.0 + 0j
    sensitivity = 0.0
    for i in range(n - 1, -1, -1):
        sensitivity = max(sensitivity, abs(prefix[i] * suffix))  # prod over the others of root i
        suffix *= lam[i]
    if sensitivity > 0.0:
        scaled = product_error / sensitivity
    else:
        scaled = 0.0 if product_error == 0.0 else math.inf
    return ErrorEstimate(float(product_error), float(sum_error), float(max(scaled, sum_error)))


def tangents_from_coefficients(coefficients: np.ndarray, gradient: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """Eq. 20: A_ij = -(dG/dx_j)/(dG/dlambda) at each root, shape (n, k), complex.

    Where dG/dlambda vanishes (a multiple root) the row is not finite.
    """
    lam = np.atleast_1d(np.asarray(roots, dtype=complex))
    c = np.asarray(coefficients, dtype=float)
    powers = lam[:, None] ** np.arange(c.size)
    gx = powers @ gradient  # Eq. 15
    gl = powers[:, :-1] @ (c[1:] * np.arange(1, c.size))  # Eq. 16
    if gl.all():
        return -gx / gl[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return -gx / gl[:, None]


def tangent_matrix(eq: CharacteristicEquation, x: np.ndarray, roots: np.ndarray,
                   params: Sequence[int | str] | None = None) -> np.ndarray:
    """The tangent matrix of Eq. 20 at ``x`` and ``roots``, shape (n, k), complex.

    Parameters
    ----------
    eq : CharacteristicEquation
    x : ndarray, shape (l,)
        Design parameters (absolute).
    roots : ndarray, shape (n,)
        Roots (exact or approximate) at ``x``; the partial derivatives are evaluated there,
        as the report does at its approximate points P_i^k.
    params : sequence of int or str, optional
        Which columns (parameter indices or names); all when omitted.
    """
    idx = _indices(eq, params)
    f, df = eq.gradient(np.asarray(x, dtype=float), idx)
    return tangents_from_coefficients(f, df, roots)


def match_roots(reference: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """``roots`` reordered so that root i is the one nearest ``reference[i]`` (optimal assignment)."""
    ref = np.asarray(reference, dtype=complex)
    new = np.asarray(roots, dtype=complex)
    if ref.size <= 1:
        return new.copy()
    from scipy.optimize import linear_sum_assignment

    cost = np.abs(ref[:, None] - new[None, :])
    if not np.isfinite(cost).all():
        return new.copy()
    rows, cols = linear_sum_assignment(cost)
    out = np.empty_like(new)
    out[rows] = new[cols]
    return out


def collision_risk(roots: np.ndarray, moves: np.ndarray, fraction: float = 0.5) -> np.ndarray:
    """Roots whose predicted move brings them too close to another root for Eq. 21 to hold.

    Root k is at risk when it and its nearest neighbour m approach each other and the
    change of their distance, |d lambda_k - d lambda_m|, exceeds ``fraction`` of that
    distance: near a multiple root dG/dlambda -> 0 and the tangents blow up. Roots that
    move apart (just after a multiple root) are not at risk.

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    lam = np.asarray(roots, dtype=complex).tolist()
    dl = np.asarray(moves, dtype=complex).tolist()
    n = len(lam)
    out = np.zeros(n, dtype=bool)
    if n < 2:
        return out
    if not all(math.isfinite(z.real) and math.isfinite(z.imag) for z in dl):
        out[:] = True
        return out
    # plain complex arithmetic: n is small and this runs at every step
    for k in range(n):
        gap, m = min((abs(lam[k] - lam[i]), i) for i in range(n) if i != k)
        sep = lam[k] - lam[m]
        rel = dl[k] - dl[m]
        approaching = (sep * rel.conjugate()).real < 0.0
        out[k] = approaching and abs(rel) > fraction * gap
    return out


class StepController:
    """The step rule of AEDC-TR-75 p. 16-17.

    After an excessive error G is re-solved; after a second excessive error in a row the
    step is also halved; after two acceptable errors in a row it is doubled. A change of
    step needs two equal verdicts in a row again, so the step never alternates between
    doubling and halving ("racing").

    Parameters
    ----------
    step : float
        Initial step (path units).
    tolerance : float
        Largest acceptable ``control_error`` (root units).
    min_step, max_step : float
        Bounds of the step.
    """

    def __init__(self, step: float, *, tolerance: float, min_step: float, max_step: float):
        if not (step > 0 and tolerance > 0 and 0 < min_step <= max_step):
            raise UsageError(f"step control needs step, tolerance > 0 and 0 < min_step <= max_step, "
                             f"got step={step}, tolerance={tolerance}, min_step={min_step}, max_step={max_step}")
        self.tolerance = float(tolerance)
        self.min_step = float(min_step)
        self.max_step = float(max_step)
        self.step = float(min(max(step, min_step), max_step))
        self._last: bool | None = None

    def update(self, error: float) -> bool:
        """Record the error at a new point; True when it is excessive (re-solve G there)."""
        excessive = not (error <= self.tolerance)
        if self._last is not None and excessive == self._last:
            self.step = min(self.max_step, self.step * 2.0) if not excessive else max(self.min_step, self.step / 2.0)
            self._last = None
        else:
            self._last = excessive
        return excessive

    def halve(self) -> bool:
        """Halve the step now (a lost boundary zone, Fig. 9); False when already at the minimum."""
        if self.step <= self.min_step:
            return False
        self.step = max(self.min_step, self.step / 2.0)
        self._last = None
        return True


class RootSolver:
    """Solves G for its roots and counts the solves (the cost the report economizes).

    One solver can serve several marches and searches, so that their solves add up in
    one count (a locus or a map reports the total).

    Parameters
    ----------
    eq : CharacteristicEquation
        The equation to solve.

    Attributes
    ----------
    eq : CharacteristicEquation
    count : int
        Solves so far.
    """

    def __init__(self, eq: CharacteristicEquation):
        self.eq = eq
        self.count = 0

    def solve(self, x: np.ndarray) -> np.ndarray:
        """G's roots at the design parameters ``x`` (absolute, shape (l,)), shape (n,), complex;
        counted."""
        self.count += 1
        return self.eq.roots(x)


def _indices(eq: CharacteristicEquation, params: Sequence[int | str] | None) -> tuple[int, ...]:
    if params is None:
        return tuple(range(len(eq.names)))
    return tuple(eq.index(p) if isinstance(p, str) else int(p) for p in params)


def _is_real(lam: np.ndarray) -> np.ndarray:
    scale = max(1.0, float(np.max(np.abs(lam)))) if lam.size else 1.0
    return np.abs(lam.imag) <= 1e-9 * scale


def _type_changes(before: np.ndarray, after: np.ndarray) -> list[tuple[int, int]]:
    """Pairs of (matched) roots that went from a complex pair to two reals or back."""
    rb, ra = _is_real(before), _is_real(after)
    changed = np.flatnonzero(rb != ra)
    pairs: list[tuple[int, int]] = []
    used: set[int] = set()
    for i in changed:
        if i in used:
            continue
        side = before if not rb[i] else after  # the complex side names the partner
        others = [j for j in changed if j != i and j not in used]
        if not others:
            continue
        j = min(others, key=lambda m: abs(side[m] - np.conj(side[i])))
        pairs.append((int(i), int(j)))
        used.update((int(i), int(j)))
    return pairs


def _discriminant(lam: np.ndarray, i: int, j: int) -> float:
    # (l_i - l_j)^2 is real for a conjugate pair (< 0) and for two reals (> 0)
    return float(((lam[i] - lam[j]) ** 2).real)


def _locate_multiple_root(solver: RootSolver, start: np.ndarray, direction: np.ndarray,
                          s_a: float, roots_a: np.ndarray, s_b: float, roots_b: np.ndarray,
                          pair: tuple[int, int]) -> MultipleRoot:
    """The multiple-root point between two path points, by the discriminant's sign change.

    One solve at the linear estimate, then a secant step inside the bracket.
    """
    i, j = pair
    d_a, d_b = _discriminant(roots_a, i, j), _discriminant(roots_b, i, j)
    m_a, m_b = 0.5 * (roots_a[i] + roots_a[j]), 0.5 * (roots_b[i] + roots_b[j])
    s_star = s_a + (s_b - s_a) * d_a / (d_a - d_b) if d_a != d_b else 0.5 * (s_a + s_b)
    exact = solver.solve(start + s_star * direction)
    # the meeting pair: the two roots nearest the pair's interpolated mean
    guess = m_a + (s_star - s_a) / (s_b - s_a) * (m_b - m_a)
    p, q = (int(v) for v in np.argsort(np.abs(exact - guess))[:2])
    d_s = float(((exact[p] - exact[q]) ** 2).real)
    m_s = 0.5 * (exact[p] + exact[q])
    # secant inside the half of the bracket where the sign changes
    if (d_s < 0) == (d_a < 0):
        (s_lo, d_lo, m_lo), (s_hi, d_hi, m_hi) = (s_star, d_s, m_s), (s_b, d_b, m_b)
    else:
        (s_lo, d_lo, m_lo), (s_hi, d_hi, m_hi) = (s_a, d_a, m_a), (s_star, d_s, m_s)
    w = d_lo / (d_lo - d_hi) if d_lo != d_hi else 0.0
    s_root = s_lo + (s_hi - s_lo) * w
    root = complex((m_lo + w * (m_hi - m_lo)).real, 0.0)
    return MultipleRoot(point=start + s_root * direction, s=float(s_root), root=root, roots=exact)


def march(eq: CharacteristicEquation, start: np.ndarray, direction: np.ndarray, *,
          length: float | None = None, s_values: Sequence[float] | None = None,
          step: float | None = None, tolerance: float, min_step: float | None = None,
          max_step: float | None = None, roots: np.ndarray | None = None,
          stop: Callable[[float, np.ndarray, np.ndarray, np.ndarray], bool] | None = None,
          max_points: int = 10000, solver: RootSolver | None = None,
          evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None) -> RootMovement:
    """Follow the roots of G along X(s) = start + s * direction by Eq. 21 (Sec. 3).

    Either ``length`` (automatic steps by the rule of :class:`StepController`, from
    ``step``) or ``s_values`` (a prescribed schedule, starting at 0, as Tables 1-2 list
    it; then only re-solving follows the error) is given.

    Parameters
    ----------
    eq : CharacteristicEquation
    start : ndarray, shape (l,)
        First point (absolute parameters).
    direction : ndarray, shape (l,)
        Parameter change per path unit (e.g. a unit vector of one parameter, negated to
        decrease it).
    length : float, optional
        Path length to cover (the last step is cut to end exactly there).
    s_values : sequence of float, optional
        Prescribed path positions.
    step, min_step, max_step : float, optional
        Automatic-step bounds (path units); defaults ``length / 50``, ``step / 1024``,
        ``step * 64``.
    tolerance : float
        Largest acceptable control error (root units).
    roots : ndarray, shape (n,), optional
        Roots at ``start`` if known (they are then not solved there).
    stop : callable, optional
        ``stop(s, x, roots, tangents) -> bool`` after each point; True ends the march
        with that point.
    max_points : int
        Safety bound on the number of points.
    solver : RootSolver, optional
        The solver to count this march's solves on (a new one when omitted);
        ``RootMovement.solves`` is this march's share either way.
    evaluate : callable, optional
        ``x -> (F, dF/ds)``: the coefficients and their derivatives along the path at a
        point, when the caller has a faster way than ``eq.gradient``.

    Returns
    -------
    RootMovement
    """
    x0 = np.asarray(start, dtype=float)
    e = np.asarray(direction, dtype=float)
    if (length is None) == (s_values is None):
        raise UsageError("march needs exactly one of length and s_values")
    solver = solver or RootSolver(eq)
    count0 = solver.count
    schedule = None
    if s_values is not None:
        schedule = np.asarray(s_values, dtype=float)
        if schedule.size < 1 or schedule[0] != 0.0 or np.any(np.diff(schedule) <= 0):
            raise UsageError("s_values must start at 0 and increase")
        length = float(schedule[-1])
        if step is None:
            step = float(np.min(np.diff(schedule))) if schedule.size > 1 else 1.0
    assert length is not None
    step = float(step if step is not None else max(length, 1e-12) / 50.0)
    ctrl = StepController(step, tolerance=tolerance,
                          min_step=float(min_step if min_step is not None else step / 1024.0),
                          max_step=float(max_step if max_step is not None else step * 64.0))
    if evaluate is None:
        idx = tuple(int(i) for i in np.flatnonzero(e))  # only the parameters that move

        def evaluate(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            f, df = eq.gradient(x, idx)
            return f, df @ e[list(idx)]

    def tangent_along(x: np.ndarray, lam: np.ndarray, fd: tuple[np.ndarray, np.ndarray] | None = None
                      ) -> np.ndarray:
        f, ds = evaluate(x) if fd is None else fd
        return tangents_from_coefficients(f, ds[:, None], lam)[:, 0]

    resolved0 = roots is None
    lam = solver.solve(x0) if roots is None else np.asarray(roots, dtype=complex).copy()
    t = tangent_along(x0, lam)
    if not np.isfinite(t).all():
        lam = solver.solve(x0)
        resolved0 = True
        t = tangent_along(x0, lam)
    s_list, x_list, lam_list, t_list = [0.0], [x0], [lam], [t]
    h_list, res_list, pe, se, ce = [0.0], [resolved0], [0.0], [0.0], [0.0]
    multiple: list[MultipleRoot] = []
    s = 0.0
    k = 0
    ended = stop is not None and stop(0.0, x0, lam, t)
    while not ended and s < length * (1 - 1e-12) and len(s_list) < max_points:
        k += 1
        if schedule is not None:
            h = float(schedule[k] - s)
        else:
            h = min(ctrl.step, length - s)
        finite = bool(np.isfinite(t).all())
        dl = t * h if finite else np.zeros_like(lam)
        force = (not finite) or bool(np.any(collision_risk(lam, dl)))
        s_new = s + h if schedule is None else float(schedule[k])
        x_new = x0 + s_new * e
        lam_new = lam + dl
        fd = evaluate(x_new)
        err = error_estimates(fd[0], lam_new)
        excessive = ctrl.update(err.control_error)
        resolved = excessive or force
        if resolved:
            exact = match_roots(lam_new, solver.solve(x_new))
            for pair in _type_changes(lam, exact):
                multiple.append(_locate_multiple_root(solver, x0, e, s, lam, s_new, exact, pair))
            lam_new = exact
        t_new = tangent_along(x_new, lam_new, fd)
        if not np.isfinite(t_new).all() and not resolved:
            lam_new = match_roots(lam_new, solver.solve(x_new))
            resolved = True
            t_new = tangent_along(x_new, lam_new, fd)
        s, lam, t = s_new, lam_new, t_new
        s_list.append(s)
        x_list.append(x_new)
        lam_list.append(lam)
        t_list.append(t)
        h_list.append(h)
        res_list.append(resolved)
        pe.append(err.product_error)
        se.append(err.sum_error)
        ce.append(err.control_error)
        ended = stop is not None and stop(s, x_new, lam, t)
    return RootMovement(names=eq.names, direction=e, s=np.array(s_list), points=np.array(x_list),
                        roots=np.array(lam_list), tangents=np.array(t_list), steps=np.array(h_list),
                        resolved=np.array(res_list), product_error=np.array(pe), sum_error=np.array(se),
                        control_error=np.array(ce), multiple_roots=tuple(multiple),
                        solves=solver.count - count0)
