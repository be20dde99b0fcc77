"""Corners and multiple roots on a traced boundary (AEDC-TR-75 Sec. 5, Figs. 6-8).

- Root pairs: which root is the conjugate of which, and which member of a pair stands for
  both (the one with Im >= 0), so that a crossing is followed by one index.
- Dual directions (Figs. 6-7): when a second root reaches the boundary zone, the two
  boundary lines are intersected and the corner refined by Newton steps on both real
  parts (solved); the trace leaves along the tangent that turns right of the last
  movement and keeps the other root stable; an exploratory solve P* inside the corner
  confirms the travel direction (Fig. 8) -- :func:`dual_direction`.
- Multiple-root points (dG/dlambda -> 0): seen coming from the squared gap of two roots
  extrapolated to zero (:func:`meeting_distance`); the trace circles the point with
  exploratory solves and follows the stable arc counter-clockwise from where it came in
  to the boundary at its other end (:func:`explore`). On the boundary a double root is at
  lambda = 0, so the vertex is solved from F_0 = F_1 = 0 (coefficients only); elsewhere
  it is where the two boundary tangents meet.

The functions that solve take the :class:`~jsblin.stability.region._tracer.Tracer` whose
solves, corners and multiple-root points they add to.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from jsblin.stability.movement import match_roots
from jsblin.stability.region._plane import Plane, rot_right
from jsblin.stability.region.results import MultipleRootPoint

if TYPE_CHECKING:
    from jsblin.stability.region._tracer import Tracer

__all__ = [
    "conjugate_index",
    "upper_member",
    "root_kind",
    "mutual_nearest",
    "meeting_distance",
    "explore",
    "dual_direction",
]


def conjugate_index(lam: np.ndarray, k: int) -> int | None:
    """The conjugate of root k when it is complex."""
    values = lam.tolist() if isinstance(lam, np.ndarray) else list(lam)
    scale = max(1.0, max(abs(v) for v in values))
    if abs(values[k].imag) <= 1e-9 * scale:
        return None
    target = values[k].conjugate()
    return min((i for i in range(len(values)) if i != k), key=lambda i: abs(values[i] - target))


def upper_member(lam: np.ndarray, k: int) -> int:
    """The member with Im >= 0 of root k's pair (k itself when real)."""
    j = conjugate_index(lam, k)
    if j is not None and lam[k].imag < 0:
        return j
    return k


def root_kind(lam: np.ndarray, k: int) -> str:
    """``"real"`` or ``"complex"``: the kind of root k (and of the crossing it makes)."""
    return "real" if conjugate_index(lam, k) is None else "complex"


def mutual_nearest(lam: np.ndarray, k: int) -> bool:
    """Root k's nearest root has k as its own nearest one."""
    values = lam.tolist()
    n = len(values)
    if n < 2:
        return False

    def nearest(i: int) -> int:
        return min((m for m in range(n) if m != i), key=lambda m: abs(values[m] - values[i]))

    return nearest(nearest(k)) == k


def meeting_distance(lam: np.ndarray, t: np.ndarray, k: int, step: np.ndarray) -> float:
    """How many ``step`` vectors away root k meets another root.

    Linear extrapolation of each squared gap (lambda_k - lambda_m)^2, which passes zero
    linearly through a multiple root; the nearest meeting, inf when no root approaches.
    """
    move = (t @ step).tolist()
    values = lam.tolist()
    if not (math.isfinite(move[k].real) and math.isfinite(move[k].imag)):
        return math.inf
    best = math.inf
    n = len(values)
    for m in range(n):
        if m == k:
            continue
        # only a root whose nearest neighbour is k can be meeting it (a pair meeting
        # elsewhere has tangents that blow up without concerning k)
        if min((i for i in range(n) if i != m), key=lambda i: abs(values[i] - values[m])) != k:
            continue
        diff = values[k] - values[m]
        d = diff * diff
        rate = (d.conjugate() * 2.0 * diff * (move[k] - move[m])).real
        if math.isfinite(rate) and rate < 0.0:
            best = min(best, abs(d) ** 2 / -rate)
    return best


def explore(tr: Tracer, p: np.ndarray, lam: np.ndarray, t: np.ndarray, k: int, direction: np.ndarray,
            multiple: bool, step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
    """Go around a multiple-root (or unresolved corner) point ahead of ``p``.

    The vertex is recorded as a multiple-root point when ``multiple`` (a meeting of
    roots was seen coming) or when a double root at zero (F_0 = F_1 = 0) lies there,
    as a corner otherwise. Returns (vertex, exit point, exact roots at the exit,
    crossing root there), or None. ``step`` is the trace's current step (fraction of the
    limit widths): the point is looked for a few steps ahead at most.
    """
    h = step
    # distance along the boundary to where root k meets its nearest neighbour
    s_star = meeting_distance(lam, t, k, direction * tr.W)
    s_star = float(np.clip(s_star if np.isfinite(s_star) else h, 2.0 * tr.zone, 4.0 * max(h, 2.0 * tr.zone)))
    c = p + s_star * direction * tr.W
    r = max(1.6 * s_star, 4.0 * tr.zone)
    # on the boundary a double root is at lambda = 0: F_0 = F_1 = 0 there; circle it
    v = _double_zero_root(tr.plane, c)
    if v is not None and tr.plane.inside(v) and tr.scaled_distance(v, c) <= 3.0 * r:
        # a small circle about the exact point: the wedge's other side, however narrow
        # the region becomes beyond it, is the first boundary met
        c, r = v, 4.0 * tr.zone
        multiple = True
    else:
        v = None
    rel = (p - c) / tr.W
    phi0 = math.atan2(rel[1], rel[0]) if np.hypot(*rel) > 1e-9 else math.atan2(-direction[1], -direction[0])

    def probe(phi: float) -> tuple[bool, np.ndarray, np.ndarray]:
        q = c + r * np.array([math.cos(phi), math.sin(phi)]) * tr.W
        if not tr.plane.inside(q):
            return False, q, np.full(lam.shape, np.nan + 0j)
        roots = tr.solve(q)
        return tr.stable(roots), q, roots

    def arc(angles: np.ndarray):
        """The first stable sample counter-clockwise from the entry and the unstable one after it."""
        flags = [probe(a) for a in angles]
        stable = [f[0] for f in flags]
        j_s = next((j for j in range(len(angles)) if stable[j]), None)
        if j_s is None:
            return None
        j_u = next((j for j in range(j_s + 1, len(angles)) if not stable[j]), None)
        return None if j_u is None else (angles, flags, j_u)

    found = arc(phi0 + 2.0 * math.pi * np.arange(tr.ring) / tr.ring)
    if found is None:
        # a narrow wedge (a cusp) slips between the samples: look closely beside the entry
        found = arc(phi0 + np.linspace(-math.pi / 8, math.pi / 2, 4 * tr.ring))
    if found is None:
        return None
    angles, flags, j_u = found
    a_lo, a_hi = angles[j_u - 1], angles[j_u]
    hi_roots = flags[j_u][2]
    for _ in range(10):
        mid = 0.5 * (a_lo + a_hi)
        ok, _, roots = probe(mid)
        if ok:
            a_lo = mid
        else:
            a_hi, hi_roots = mid, roots
    q_in = c + r * np.array([math.cos(a_lo), math.sin(a_lo)]) * tr.W
    q_out = c + r * np.array([math.cos(a_hi), math.sin(a_hi)]) * tr.W
    if not np.all(np.isfinite(hi_roots)):
        return None
    k1 = upper_member(hi_roots, int(np.argmax(hi_roots.real)))
    point, roots, k1 = tr.refine_on_line(q_in, match_roots(hi_roots, tr.solve(q_in)), q_out, hi_roots, True)
    t1 = tr.tangents(point, roots)
    g0 = t[k].real * tr.W
    g1 = t1[k1].real * tr.W
    vertex = _intersect(p / tr.W, rot_right(g0), point / tr.W, rot_right(g1))
    if vertex is None or tr.scaled_distance(vertex * tr.W, c) > 3.0 * r:
        vertex_p = c
    else:
        vertex_p = vertex * tr.W
    if multiple and v is not None:
        vertex_p = v
    vertex_p = np.clip(vertex_p, tr.plane.lo, tr.plane.hi)
    if tr.scaled_distance(point, p) < tr.zone and root_kind(roots, k1) == root_kind(lam, k):
        return None  # back where it came in: no way around found
    roots_v = tr.solve(vertex_p)
    if multiple:
        tr.multiple.append(MultipleRootPoint(point=vertex_p, roots=roots_v))
    else:
        tr.corners.append(vertex_p)
    return vertex_p, point, roots, k1


def _double_zero_root(plane: Plane, start: np.ndarray) -> np.ndarray | None:
    """Newton on F_0 = F_1 = 0 (G(0) = G'(0) = 0, a double root at zero) from ``start``.

    Uses only the coefficients and their plane gradients (no root is solved); None
    when it does not converge.
    """
    p = np.array(start, dtype=float)
    for _ in range(12):
        f, df = plane.coefficients_and_gradient(p)
        res = f[:2]
        jac = df[:2]
        scale = np.abs(jac).sum(axis=1) * plane.width  # size of a full-width change
        if np.all(np.abs(res) <= 1e-12 * np.maximum(scale, 1e-300)):
            return p
        try:
            dp = np.linalg.solve(jac, -res)
        except np.linalg.LinAlgError:
            return None
        if not np.isfinite(dp).all():
            return None
        p = p + dp
    return None


def dual_direction(tr: Tracer, p: np.ndarray, lam: np.ndarray, t: np.ndarray, k: int, j: int,
                   last: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray, int, float] | None:
    """The corner where root j's boundary meets root k's (Figs. 6-8).

    Returns (corner, exact roots there, the root to follow on, travel sign), or None
    when the corner is not resolved by the tangent lines (then :func:`explore`). ``step`` is
    the trace's current step: a corner farther than a few steps ahead is not this one.
    """
    gs = tr.scaled_gradients(t)
    a = np.array([gs[k], gs[j]])
    b = -np.array([lam[k].real, lam[j].real])
    try:
        du = np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(du)) or np.linalg.norm(du) > 4.0 * max(step, tr.zone):
        return None
    corner = np.clip(p + du * tr.W, tr.plane.lo, tr.plane.hi)
    roots = match_roots(lam + t @ (du * tr.W), tr.solve(corner))
    tc = tr.tangents(corner, roots)
    gc = tr.scaled_gradients(tc)
    # Newton on both real parts with solved roots: the linearized corner from p is only
    # first order; no convergence means no simple corner (a multiple root: explore)
    for _ in range(4):
        if not np.all(np.isfinite(gc[[k, j]])):
            return None
        if max(abs(roots[k].real) / np.linalg.norm(gc[k]), abs(roots[j].real) / np.linalg.norm(gc[j])) \
                <= 0.01 * tr.zone:
            break
        try:
            du = np.linalg.solve(np.array([gc[k], gc[j]]), -np.array([roots[k].real, roots[j].real]))
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(du)) or np.linalg.norm(du) > 4.0 * max(step, tr.zone):
            return None
        corner = np.clip(corner + du * tr.W, tr.plane.lo, tr.plane.hi)
        roots = match_roots(roots, tr.solve(corner))
        tc = tr.tangents(corner, roots)
        gc = tr.scaled_gradients(tc)
    else:
        return None
    # root j not actually at its boundary: no corner, go on along k
    if roots[j].real < -2.0 * tr.zone * np.linalg.norm(gc[j]):
        return corner, roots, k, 1.0
    best = None
    for r_idx, other in ((k, j), (j, k)):
        leave = rot_right(gc[r_idx])
        norm = np.linalg.norm(leave)
        if norm == 0:
            continue
        leave = leave / norm
        if leave @ gc[other] > 1e-9 * np.linalg.norm(gc[other]):
            continue  # would make the other root unstable
        turn = math.atan2(last[0] * leave[1] - last[1] * leave[0], last @ leave)
        if best is None or turn < best[0]:
            best = (turn, r_idx, leave)
    if best is None:
        return None
    _, r_idx, leave = best
    # exploratory point P* (Fig. 8): inside the corner, on the bisector of the way out and
    # the way back, which stays inside even a narrow wedge
    inward = leave - last
    if np.linalg.norm(inward) < 1e-6:
        inward = rot_right(leave)
    probe = corner + 3.0 * tr.zone * inward / np.linalg.norm(inward) * tr.W
    sign = 1.0
    if tr.plane.inside(probe) and not tr.stable(tr.solve(probe)):
        sign = -1.0
    tr.corners.append(corner)
    return corner, roots, upper_member(roots, r_idx), sign

# the trace


def _intersect(p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray | None:
    """Intersection of the lines p + a u and q + b v (None when parallel)."""
    m = np.array([[u[0], -v[0]], [u[1], -v[1]]])
    if abs(np.linalg.det(m)) < 1e-12 * (np.linalg.norm(u) * np.linalg.norm(v) + 1e-300):
        return None
    a, _ = np.linalg.solve(m, q - p)
    return p + a * u
