"""The time step of JSBSim's nonlinear flight: fine enough for the model's fastest mode.

JSBSim integrates the body rates by rectangular Euler and the velocities by second-order
Adams-Bashforth (its defaults: ``simulation/integrator/rate/rotational = 1``,
``rate/translational = 3``; FGPropagate.cpp). Both are explicit: on a mode with
eigenvalue lambda, Euler's step multiplies by ``1 + lambda dt`` instead of
``exp(lambda dt)``, so the time constant it flies is off by about ``|lambda| dt / 2``
(stable only while ``|lambda| dt < 2``; AB2's real-axis limit is 1). A linear model
compared with such a flight sees that error as mismatch: the 737's aileron doublet at
120 Hz (roll mode -2.9 1/s, ``|lambda| dt`` = 0.024) leaves 3 % on r that halves with
the step.

The rule: ``|lambda|_max dt <= 0.1`` (about 5 % on the fastest time constant, 0.5 % per
step), over the eigenvalues of the linear model. JSBSim's 1/120 s is kept when it
satisfies it; otherwise the step is halved (1/240, 1/480, ... down to 1/1920 s) until it
does. A step given by the user is kept and checked. When even the finest step fails, or
the given one does, :class:`StepChoice` says so and the caller warns.

The step must be chosen before JSBSim loads the model (FCS filters, actuators and
kinematic elements compute their coefficients from the step they see at loading), so a
command that needs a finer step than the session it linearized with loads a new one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StepChoice", "choose_time_step", "STEP_BOUND", "BASE_DT_S", "FINEST_DT_S"]

STEP_BOUND = 0.1
BASE_DT_S = 1.0 / 120.0
FINEST_DT_S = 1.0 / 1920.0


@dataclass(frozen=True)
class StepChoice:
    """The step of a nonlinear flight and how it meets the rule.

    Attributes
    ----------
    dt_s : float
        The step to fly, s.
    fastest_rad_s : float
        Largest |eigenvalue| of the linear model, 1/s.
    product : float
        ``fastest_rad_s * dt_s`` (dimensionless).
    bound : float
        The rule's bound on ``product``.
    ok : bool
        ``product <= bound``.
    given : bool
        The step was given by the user (kept as given).
    message : str
        One line: the step and why, or the warning.
    """

    dt_s: float
    fastest_rad_s: float
    product: float
    bound: float
    ok: bool
    given: bool
    message: str


def choose_time_step(A: np.ndarray, dt_s: float | None = None, *, bound: float = STEP_BOUND,
                     base_dt_s: float = BASE_DT_S, finest_dt_s: float = FINEST_DT_S) -> StepChoice:
    """The step for flying the model whose state matrix is ``A``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix (1/s).
    dt_s : float, optional
        A step the user asked for, s: kept, and checked against the rule.
    bound : float
        Largest ``|lambda| dt`` allowed.
    base_dt_s, finest_dt_s : float
        The default step and the finest the halving goes to, s.

    Returns
    -------
    StepChoice
    """
    eig = np.linalg.eigvals(np.asarray(A, dtype=float))
    finite = eig[np.isfinite(eig)]
    fastest = float(np.max(np.abs(finite))) if finite.size else 0.0
    if dt_s is not None:
        product = fastest * dt_s
        ok = product <= bound
        msg = (f"step {dt_s:g} s (given): |lambda|max dt = {product:.3g}" +
               ("" if ok else f" > {bound:g}: JSBSim's explicit integrators cannot follow the fastest mode "
                              f"({fastest:.3g} 1/s) at this step; use --dt {_fine_enough(fastest, bound):.3g} "
                              f"or less"))
        return StepChoice(float(dt_s), fastest, product, bound, ok, True, msg)
    dt = base_dt_s
    while fastest * dt > bound and dt / 2.0 >= finest_dt_s * (1.0 - 1e-12):
        dt /= 2.0
    product = fastest * dt
    ok = product <= bound
    if ok:
        why = "JSBSim's rate" if dt == base_dt_s else f"halved from {base_dt_s:.4g} s for the fastest mode"
        msg = f"step {dt:.4g} s ({why}): |lambda|max dt = {product:.3g} <= {bound:g}"
    else:
        msg = (f"step {dt:.4g} s, the finest tried: |lambda|max dt = {product:.3g} > {bound:g}; the fastest mode "
               f"({fastest:.3g} 1/s) is too fast for JSBSim's explicit integrators, so its part of the "
               f"mismatch is JSBSim's integration error")
    return StepChoice(dt, fastest, product, bound, ok, False, msg)


def _fine_enough(fastest: float, bound: float) -> float:
    return bound / fastest if fastest > 0.0 else math.inf
