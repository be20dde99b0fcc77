"""Generic numerics the analysis modules share (private: no public API).

- :func:`bracketed_zero`: the zero of a scalar function of one variable nearest a start
  point, bracketed then refined by the Illinois variant of false position (the
  re-flight verification of :mod:`jsblin.derivatives` solves with it, both on the
  affine model and on re-linearized JSBSim models).

The other one-dimensional solves of the package are not this one: the Routh-Hurwitz
boundary (:mod:`jsblin.stability.routh`) bisects a boolean predicate on arrays of
segments at once, and the root locus (:mod:`jsblin.stability.locus`) takes Newton steps
with the analytic tangent of the crossing root; both keep their own loops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["ZeroSearch", "bracketed_zero"]


@dataclass(frozen=True)
class ZeroSearch:
    """How a bracketed solve of ``f(s) = 0`` along a line ended (see :func:`bracketed_zero`)."""

    s: float
    value: float
    converged: bool
    evaluations: int
    note: str


def bracketed_zero(f, f0: float, guess: float, *, xtol: float, ftol: float, max_evals: int,
                    max_distance: float, min_step: float) -> ZeroSearch:
    """The zero of ``f`` nearest ``s = 0`` (``f(0) = f0`` given): bracket, then Illinois.

    The search steps from 0 by 1.5 ``guess`` (clipped to ``[min_step, max_distance]``), then
    by secant extrapolations overshot by half again (so a locally linear ``f`` is
    bracketed by the next step), at most 4 times the previous step; if ``|f|`` grows on
    the first step it tries the other side once. Inside a sign change it runs the
    Illinois variant of false position, which keeps the zero bracketed and so converges
    on any continuous ``f`` (``max Re`` of a set of roots is continuous but has kinks
    where the largest root changes). Converged when ``|f| <= ftol`` or the bracket is
    at most ``xtol`` wide; otherwise ``note`` says why not and ``s`` is the last
    estimate (NaN when no sign change was found). A non-finite ``f`` stops the solve.
    """
    if not math.isfinite(f0):
        return ZeroSearch(math.nan, f0, False, 0, "f is not finite at the start")
    if abs(f0) <= ftol:
        return ZeroSearch(0.0, f0, True, 0, "already within ftol at the start")
    evals = 0
    # the first step overshoots the guess by half, so a good guess brackets at once
    step = 1.5 * guess if (math.isfinite(guess) and guess != 0.0) else min_step
    step = math.copysign(min(max(abs(step), min_step), max_distance), step)
    s_prev, f_prev, s = 0.0, f0, step
    turned = False
    while True:
        if evals >= max_evals:
            return ZeroSearch(math.nan, math.nan, False, evals,
                               f"no sign change after {evals} evaluations (searched to s = {s_prev:+.3g})")
        fs = f(s)
        evals += 1
        if not math.isfinite(fs):
            return ZeroSearch(math.nan, fs, False, evals, f"f is not finite at s = {s:+.3g}")
        if abs(fs) <= ftol:
            return ZeroSearch(s, fs, True, evals, "within ftol")
        if (fs > 0.0) != (f_prev > 0.0):
            break
        if abs(fs) < abs(f_prev):
            last = s - s_prev
            d = -1.5 * fs * last / (fs - f_prev)  # same sign as last: f approaches zero that way
            d = math.copysign(min(max(abs(d), xtol), 4.0 * abs(last)), last)
            s_prev, f_prev, s = s, fs, s + d
        elif not turned:
            turned = True
            s_prev, f_prev, s = 0.0, f0, -step
        else:
            return ZeroSearch(math.nan, math.nan, False, evals,
                               "|f| grows on both sides of the start: no zero found nearby")
        if abs(s) > max_distance:
            return ZeroSearch(math.nan, math.nan, False, evals,
                               f"no sign change within {max_distance:.3g} of the start")
    a, fa, b, fb = s_prev, f_prev, s, fs
    while abs(b - a) > xtol:
        if evals >= max_evals:
            c = b - fb * (b - a) / (fb - fa)
            return ZeroSearch(c, math.nan, False, evals,
                               f"bracket still {abs(b - a):.2g} wide after {evals} evaluations")
        c = b - fb * (b - a) / (fb - fa)
        if not min(a, b) < c < max(a, b):
            c = 0.5 * (a + b)
        fc = f(c)
        evals += 1
        if not math.isfinite(fc):
            return ZeroSearch(math.nan, fc, False, evals, f"f is not finite at s = {c:+.3g}")
        if abs(fc) <= ftol:
            return ZeroSearch(c, fc, True, evals, "within ftol")
        if (fc > 0.0) != (fb > 0.0):
            a, fa = b, fb
        else:
            fa *= 0.5  # Illinois: the end kept twice in a row has its weight halved
        b, fb = c, fc
    return ZeroSearch(b, fb, True, evals, "bracket within xtol")
