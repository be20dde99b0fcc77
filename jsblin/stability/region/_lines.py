"""Lines inside the stability region (AEDC-TR-75 Sec. 4.3, Figs. 4, 12, 13).

Constant-lambda (a real root), constant-damping (real part of a complex pair) and
constant-frequency (imaginary part) lines follow Re(Delta lambda_k) = 0 or Im(Delta
lambda_k) = 0 from seeds along the abscissa line through the base point, both ways, to
the boundary, the limits, or where the pair turns real.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from jsblin.stability.movement import collision_risk, error_estimates, match_roots, tangents_from_coefficients
from jsblin.stability.region._corners import conjugate_index, mutual_nearest, upper_member
from jsblin.stability.region._plane import rot_right
from jsblin.stability.region._tracer import Tracer, newton_step
from jsblin.stability.region.results import RegionLine

__all__ = ["region_lines"]


def region_lines(tr: Tracer, base: np.ndarray, base_roots: np.ndarray, p1, kinds: Sequence[str],
                  count: int) -> tuple[tuple[RegionLine, ...], int]:
    """Constant-lambda/damping/frequency lines through seeds on the abscissa line of the base point.

    Parameters
    ----------
    tr : Tracer
        The finished boundary trace (its plane, solver and tolerance).
    base : ndarray, shape (2,)
        The base point P0; ``base_roots`` its roots.
    p1 : ndarray, shape (2,) or None
        The first boundary point, where the abscissa line's stable stretch begins.
    kinds : sequence of str
        Of :data:`~jsblin.stability.region.results.LINE_KINDS`.
    count : int
        Seeds along the abscissa line.

    Returns
    -------
    lines : tuple of RegionLine
    solves : int
        Solves the lines took.
    """
    solves0 = tr.solver.count
    plane = tr.plane
    # the stable stretch of the abscissa line: from P1 (or x_min) to the first change on +x
    x_left = float(p1[0]) if (p1 is not None and abs(p1[1] - base[1]) < 1e-9 * tr.W[1]) else plane.lo[0]
    res = tr.line_search(base, base_roots, np.array([1.0, 0.0]), plane.hi[0] - base[0], True)
    x_right = float(res.points[-1][0]) if res.points else float(base[0])
    seeds_x = x_left + (x_right - x_left) * (np.arange(count) + 0.5) / count
    out: list[RegionLine] = []
    for sx in seeds_x:
        seed = np.array([sx, base[1]])
        lam = tr.solve(seed)
        if not tr.stable(lam):
            continue
        for k in range(lam.size):
            complex_root = conjugate_index(lam, k) is not None
            if complex_root and lam[k].imag < 0:
                continue
            for kind in kinds:
                if (kind == "lambda") == complex_root:
                    continue
                part = "im" if kind == "frequency" else "re"
                level = float(lam[k].imag if part == "im" else lam[k].real)
                pts = _follow_level(tr, seed, lam, k, part)
                out.append(RegionLine(kind=kind, level=level, points=pts, seed=seed))
    return tuple(out), tr.solver.count - solves0


def _follow_level(tr: Tracer, seed: np.ndarray, lam0: np.ndarray, k0: int, part: str,
                  max_points: int = 400) -> np.ndarray:
    """Points where Re (or Im) of root k stays at its seed value, both ways from the seed."""
    halves = []
    target = float(lam0[k0].imag if part == "im" else lam0[k0].real)
    for sgn in (1.0, -1.0):
        ctrl = tr.new_controller()
        p, lam, k = seed.copy(), lam0.copy(), k0
        was_complex = conjugate_index(lam, k) is not None
        t = tr.tangents(p, lam)
        pts = [p.copy()]
        length = 0.0
        while len(pts) < max_points and length < 6.0:
            tk = (t[k].imag if part == "im" else t[k].real) * tr.W
            gn = float(np.linalg.norm(tk))
            if not np.isfinite(gn) or gn == 0.0:
                break
            val = float(lam[k].imag if part == "im" else lam[k].real)
            d = sgn * rot_right(tk) / gn
            h = ctrl.step
            du = d * h / max(abs(d[0]), abs(d[1])) + (target - val) * tk / gn**2
            dx = du * tr.W
            dl = t @ dx
            risk = collision_risk(lam, dl)
            partner = conjugate_index(lam, k)
            if (risk[k] and mutual_nearest(lam, k)) or (partner is not None and risk[partner]):
                if ctrl.halve():
                    continue
                break  # the root is about to meet another: the line ends (e.g. at zero frequency)
            tau = tr.plane.exit_fraction(p, dx)
            p_new = np.clip(p + tau * dx, tr.plane.lo, tr.plane.hi)
            lam_new = lam + tau * dl
            f_new, df_new = tr.plane.coefficients_and_gradient(p_new)
            err = error_estimates(f_new, lam_new)
            # the followed root's own first-order error, -G/G' (no solve), as on the boundary
            own = abs(newton_step(f_new, complex(lam_new[k])))
            if ctrl.update(max(err.control_error, own)) or np.any(risk):
                lam_new = match_roots(lam_new, tr.solve(p_new))
            if (conjugate_index(lam_new, k) is not None) != was_complex or not tr.stable(lam_new):
                # crossed the boundary or the zero-frequency line: stop at the last good point
                if not tr.stable(lam_new):
                    crit = int(np.argmax(lam_new.real))
                    a, b = float(lam[crit].real), float(lam_new[crit].real)
                    w = a / (a - b) if a != b else 0.0
                    pts.append(p + w * (p_new - p))
                break
            pts.append(p_new)
            length += float(np.linalg.norm(du)) * tau
            p, lam = p_new, lam_new
            t = tangents_from_coefficients(f_new, df_new, lam_new)
            k = upper_member(lam, k) if was_complex else k
            if tau < 1.0:
                break
        # the moved roots may miss the end (a pair turned real): check the last points
        while len(pts) > 1:
            exact = tr.solve(pts[-1])
            m = int(np.argmin(np.abs(exact - lam[k])))
            same_kind = (conjugate_index(exact, m) is not None) == was_complex
            value = float(exact[m].imag if part == "im" else exact[m].real)
            if same_kind and abs(value - target) <= 2.0 * tr.tolerance:
                break
            pts.pop()
        halves.append(np.array(pts))
    return np.concatenate([halves[1][::-1], halves[0][1:]], axis=0)
