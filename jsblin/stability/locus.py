"""The modified root locus of AEDC-TR-75 Sec. 3: one design parameter, roots by Eq. 21.

From the base point (the poles) the roots are moved by the tangent vectors of Eq. 20
in steps of the parameter, with the error estimates and step rule of
:mod:`jsblin.stability.movement`. A branch ends at the end of the requested range or,
without one, where every zero of Eq. 24 (H = sum dF_i/dx_j lambda^i, at the base point)
has a root of G near it (the rest having gone to infinity). The first point where a
root crosses into the right half-plane is reported (Sec. 5.2, "the values of the
parameter and the roots are printed at the first point of instability").

The exact loci beside the approximate ones (Figs. 1, 2, 10) are G's roots solved at the
approximation's parameter values and on a fine even grid between them; they are counted
apart (``exact_solves``) from the method's own ``solves``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jsblin.errors import UsageError
from jsblin.stability.movement import MultipleRoot, RootSolver, march, match_roots, tangents_from_coefficients
from jsblin.stability.polynomial import CharacteristicEquation

__all__ = ["Crossing", "LocusBranch", "RootLocus", "root_locus", "locus_zeros"]

_LOCUS_POINTS = 201  # exact-locus samples per branch (drawing only)


@dataclass(frozen=True)
class Crossing:
    """The first crossing of a root into the right half-plane along a branch.

    Attributes
    ----------
    value : float
        Parameter value where the real part passes zero (interpolated between the last
        stable and the first unstable point).
    root : complex
        The crossing root there (the member with Im >= 0 of a complex pair), 1/s.
    kind : str
        ``"real"`` or ``"complex"`` (a pair crossing at +-j omega).
    mode : str or None
        The equation's name for that crossing (:meth:`CharacteristicEquation.crossing_mode`).
    first_unstable_value : float
        Parameter value of the first unstable point of the branch.
    first_unstable_roots : ndarray, shape (n,)
        The roots there.
    """

    value: float
    root: complex
    kind: str
    mode: str | None
    first_unstable_value: float
    first_unstable_roots: np.ndarray


@dataclass(frozen=True, eq=False)
class LocusBranch:
    """One direction of the locus from the base point (Fig. 1: increasing, Fig. 2: decreasing).

    Attributes
    ----------
    direction : int
        +1 (parameter increasing) or -1.
    values : ndarray, shape (m,)
        Parameter values of the points, from the base value.
    roots : ndarray, shape (m, n), complex
        The approximate roots (Eq. 21; exact where ``resolved``), one column per root.
    exact_roots : ndarray, shape (m, n), complex
        G's roots at the same values, matched to the columns of ``roots``.
    locus_values : ndarray, shape (k,)
        A fine even grid of the parameter over the branch, for drawing the exact loci.
    locus_roots : ndarray, shape (k, n), complex
        G's roots there, each column followed continuously from the poles.
    tangents : ndarray, shape (m, n), complex
        d lambda / d x at each point (1/s per parameter unit).
    steps : ndarray, shape (m,)
        Parameter step that reached each point (signed; 0 at the base).
    resolved : ndarray of bool, shape (m,)
        Where G was re-solved (the re-starts of Tables 1-2).
    product_error, sum_error, control_error : ndarray, shape (m,)
        Eq. 29 and 30 estimates before any re-solve (see :mod:`~jsblin.stability.movement`).
    multiple_roots : tuple of MultipleRoot
        Multiple-root points the branch crossed.
    first_unstable : Crossing or None
        The first crossing into instability, None when the branch stays stable (or
        starts unstable).
    end : str
        Why the branch ended: ``"range"``, ``"zeros"`` or ``"max_points"``.
    solves : int
        Characteristic-equation solves the branch used.
    """

    direction: int
    values: np.ndarray
    roots: np.ndarray
    exact_roots: np.ndarray
    locus_values: np.ndarray
    locus_roots: np.ndarray
    tangents: np.ndarray
    steps: np.ndarray
    resolved: np.ndarray
    product_error: np.ndarray
    sum_error: np.ndarray
    control_error: np.ndarray
    multiple_roots: tuple[MultipleRoot, ...]
    first_unstable: Crossing | None
    end: str
    solves: int


@dataclass(frozen=True, eq=False)
class RootLocus:
    """A modified root locus of one design parameter.

    Attributes
    ----------
    name : str
        The parameter.
    label : str
        Its axis label (name and unit).
    base_value : float
        Its base value.
    base_point : ndarray, shape (l,)
        All design parameters at the base point.
    poles : ndarray, shape (n,)
        Roots at the base point.
    zeros : ndarray, shape (m,)
        Roots of H, Eq. 24 (m <= n; n - m loci go to infinity).
    branches : tuple of LocusBranch
        Decreasing and/or increasing from the base value.
    tolerance : float
        Control-error tolerance used (root units).
    solves : int
        Characteristic-equation solves of the method (all branches, with the base).
    exact_solves : int
        Solves spent on the exact loci drawn beside the approximation.
    """

    name: str
    label: str
    base_value: float
    base_point: np.ndarray
    poles: np.ndarray
    zeros: np.ndarray
    branches: tuple[LocusBranch, ...]
    tolerance: float
    solves: int
    exact_solves: int

    def to_dict(self) -> dict:
        """JSON-ready dict: the ``root_locus.json`` document (without the aircraft)."""
        from jsblin.stability._json import nums, pairs

        loc = self
        return {
            "parameter": loc.name,
            "label": loc.label,
            "base_value": float(loc.base_value),
            "poles": pairs(loc.poles),
            "zeros": pairs(loc.zeros),
            "tolerance": float(loc.tolerance),
            "solves": int(loc.solves),
            "exact_solves": int(loc.exact_solves),
            "branches": [{
                "direction": "increasing" if b.direction > 0 else "decreasing",
                "end": b.end,
                "values": [float(v) for v in b.values],
                "roots": [pairs(r) for r in b.roots],
                "exact_roots": [pairs(r) for r in b.exact_roots],
                "tangents": [pairs(t) for t in b.tangents],
                "resolved": [bool(r) for r in b.resolved],
                "product_error": nums(b.product_error),
                "sum_error": nums(b.sum_error),
                "multiple_roots": [{"value": float(loc.base_value + b.direction * m.s),
                                    "root": [m.root.real, m.root.imag]} for m in b.multiple_roots],
                "first_unstable": None if b.first_unstable is None else {
                    "value": b.first_unstable.value,
                    "root": [b.first_unstable.root.real, b.first_unstable.root.imag],
                    "kind": b.first_unstable.kind, "mode": b.first_unstable.mode,
                    "first_unstable_value": b.first_unstable.first_unstable_value,
                    "first_unstable_roots": pairs(b.first_unstable.first_unstable_roots)},
                "solves": int(b.solves),
            } for b in loc.branches],
        }


def locus_zeros(eq: CharacteristicEquation, name: str, point: np.ndarray | None = None) -> np.ndarray:
    """The zeros of the locus in ``name``: roots of H = sum_i (dF_i/dx_j) lambda^i (Eq. 24).

    Parameters
    ----------
    point : ndarray, optional
        Where the derivatives are taken (the base point by default).
    """
    j = eq.index(name)
    x = eq.base_values if point is None else np.asarray(point, dtype=float)
    _, df = eq.gradient(x, (j,))
    h = df[:, 0].copy()
    scale = float(np.max(np.abs(h))) if h.size else 0.0
    if scale == 0.0:
        return np.zeros(0, dtype=complex)
    h[np.abs(h) < 1e-12 * scale] = 0.0  # exact structural zeros, not round-off, set the degree
    nz = np.flatnonzero(h)
    h = h[: nz[-1] + 1]
    if h.size <= 1:
        return np.zeros(0, dtype=complex)
    return np.roots(h[::-1]).astype(complex)


def _crossing(eq: CharacteristicEquation, solver: RootSolver, x0: np.ndarray, j: int, values: np.ndarray,
              roots: np.ndarray) -> Crossing | None:
    """First passage of a root into Re > 0 along a branch that starts stable.

    The crossing between the last stable and the first unstable point (the stable end
    confirmed by a solve, earlier points tried when it is not) is refined by Newton steps
    on the crossing root's real part, each point solved, kept inside that bracket.
    """
    re = roots.real
    if np.any(re[0] >= 0.0):
        return None
    unstable = np.flatnonzero(np.any(re > 0.0, axis=1))
    if unstable.size == 0:
        return None
    m = int(unstable[0])
    k = int(np.argmax(re[m]))
    x = x0.copy()
    # the moved roots may notice the crossing late: step back until a solve is stable
    a = m - 1
    while a > 0:
        x[j] = values[a]
        if np.all(solver.solve(x).real < 0.0):
            break
        a -= 1
    lo, hi = values[a], values[m]  # stable end, unstable end
    v, lam = float(hi), roots[m]
    for _ in range(16):
        x[j] = v
        lam = match_roots(lam, solver.solve(x))
        f, df = eq.gradient(x, (j,))
        slope = float(tangents_from_coefficients(f, df, lam)[k, 0].real)
        r = float(lam[k].real)
        if r > 0:
            hi = v
        else:
            lo = v
        if abs(r) <= 1e-10 * max(1.0, float(np.max(np.abs(lam)))):
            break
        v_new = v - r / slope if slope != 0.0 and np.isfinite(slope) else 0.5 * (lo + hi)
        if not min(lo, hi) < v_new < max(lo, hi):
            v_new = 0.5 * (lo + hi)
        if abs(v_new - v) <= 1e-12 * max(1.0, abs(v)):
            break
        v = v_new
    root = complex(lam[k])
    scale = max(1.0, float(np.max(np.abs(lam))))
    kind = "complex" if abs(root.imag) > 1e-9 * scale else "real"
    if kind == "complex" and root.imag < 0:
        root = root.conjugate()
    if kind == "real":
        root = complex(root.real, 0.0)
    return Crossing(value=float(v), root=root, kind=kind, mode=eq.crossing_mode(lam, k),
                    first_unstable_value=float(values[m]), first_unstable_roots=roots[m].copy())


def root_locus(eq: CharacteristicEquation, name: str, *, value_range: tuple[float, float] | None = None,
               step: float | None = None, tolerance: float | None = None, max_step: float | None = None,
               zero_radius: float | None = None, max_points: int = 400) -> RootLocus:
    """The modified root locus of parameter ``name`` (Sec. 3, Figs. 1, 2 and 10).

    Parameters
    ----------
    eq : CharacteristicEquation
    name : str
        The design parameter to vary; the others stay at their base values.
    value_range : (float, float), optional
        ``(low, high)`` absolute values with low <= base <= high: the branches run from
        the base value down to ``low`` and up to ``high``. Without it both branches run
        until every zero of Eq. 24 has a root within ``zero_radius``.
    step : float, optional
        Initial parameter step (default: range / 100, or 5 % of max(|base|, 0.1)).
    tolerance : float, optional
        Control-error tolerance, root units (default 2 % of the largest pole modulus).
    max_step : float, optional
        Largest step (default range / 10; unbounded without a range).
    zero_radius : float, optional
        "Near a zero" (default 2 % of max(1, largest zero modulus)).
    max_points : int
        Points per branch at most.

    Returns
    -------
    RootLocus

    Raises
    ------
    UnknownNameError
        ``name`` is not a parameter of ``eq``.
    UsageError
        A range that does not contain the base value, or non-positive step/tolerance.
    """
    j = eq.index(name)
    x0 = eq.base_values.copy()
    v0 = float(x0[j])
    solver = RootSolver(eq)
    poles = solver.solve(x0)
    zeros = locus_zeros(eq, name)
    if value_range is not None:
        lo, hi = (float(v) for v in value_range)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise UsageError(f"range of {name} must be two finite numbers LOW < HIGH, got {lo:g}, {hi:g}")
        if not lo <= v0 <= hi:
            raise UsageError(f"range of {name} must contain its base value {v0:g}, got {lo:g} to {hi:g}")
        spans = [(-1, v0 - lo), (+1, hi - v0)]
        width = hi - lo
    else:
        spans = [(-1, np.inf), (+1, np.inf)]
        width = None
    step = float(step if step is not None else (width / 100.0 if width else 0.05 * max(abs(v0), 0.1)))
    scale = float(np.max(np.abs(poles))) if poles.size else 1.0
    tolerance = float(tolerance if tolerance is not None else 0.02 * max(scale, 1e-12))
    if not (step > 0 and tolerance > 0):
        raise UsageError(f"step and tolerance must be positive, got step={step:g}, tolerance={tolerance:g}")
    if max_step is None:
        # without a range the steps may grow by doubling as the roots approach the zeros
        max_step = width / 10.0 if width else step * 2.0**20
    radius = float(zero_radius if zero_radius is not None else
                   0.02 * max(1.0, float(np.max(np.abs(zeros))) if zeros.size else 1.0))

    def near_zeros(s: float, x: np.ndarray, lam: np.ndarray, t: np.ndarray) -> bool:
        if zeros.size == 0 or s == 0.0:
            return False
        return bool(np.all(np.min(np.abs(zeros[:, None] - lam[None, :]), axis=1) <= radius))

    branches = []
    exact_solves = 0
    for sign, span in spans:
        if span <= 0:
            continue
        e = np.zeros_like(x0)
        e[j] = float(sign)
        unbounded = not np.isfinite(span)
        count0 = solver.count
        mv = march(eq, x0, e, length=span if not unbounded else 1e300, step=min(step, span),
                   tolerance=tolerance, max_step=max_step, min_step=step / 1024.0, roots=poles,
                   stop=near_zeros if unbounded else None, max_points=max_points, solver=solver)
        crossing = _crossing(eq, solver, x0, j, mv.points[:, j], mv.roots)
        values = mv.points[:, j]
        exact = eq.roots_many(mv.points)
        exact = np.array([match_roots(a, b) for a, b in zip(mv.roots, exact)])
        fine = np.linspace(values[0], values[-1], _LOCUS_POINTS)
        xs = np.repeat(x0[None, :], fine.size, axis=0)
        xs[:, j] = fine
        dense = eq.roots_many(xs)
        dense[0] = match_roots(poles, dense[0])
        for m in range(1, fine.size):
            dense[m] = match_roots(dense[m - 1], dense[m])
        exact_solves += len(values) + fine.size
        if unbounded:
            end = "zeros" if near_zeros(mv.s[-1], mv.points[-1], mv.roots[-1], mv.tangents[-1]) else "max_points"
        else:
            end = "range" if mv.s[-1] >= span * (1 - 1e-12) else "max_points"
        branches.append(LocusBranch(
            direction=int(sign), values=values, roots=mv.roots, exact_roots=exact,
            locus_values=fine, locus_roots=dense,
            tangents=mv.tangents * sign, steps=mv.steps * sign, resolved=mv.resolved,
            product_error=mv.product_error, sum_error=mv.sum_error, control_error=mv.control_error,
            multiple_roots=mv.multiple_roots,
            first_unstable=crossing, end=end, solves=solver.count - count0))
    return RootLocus(name=name, label=eq.label(name), base_value=v0, base_point=x0, poles=poles,
                     zeros=zeros, branches=tuple(branches), tolerance=tolerance,
                     solves=solver.count, exact_solves=exact_solves)
