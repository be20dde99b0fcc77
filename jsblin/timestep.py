"""The time step of JSBSim's nonlinear flight: fine enough that its own integration error is small.

A linear model is judged by how closely JSBSim's nonlinear flight follows it, so the flight
must carry much less error of its own than the criterion it is judged by. JSBSim's default
integrators (FGPropagate's constructor) are explicit and low order:

- body rates (``vPQRi``): rectangular Euler, ``x += h xdot``;
- attitude (the ECI quaternion): rectangular Euler, from the current rates;
- velocities (the inertial velocity): second-order Adams-Bashforth,
  ``x += h (3/2 xdot_k - 1/2 xdot_k-1)``;
- position: third-order Adams-Bashforth.

In the body-axis states of the linear model (u, w, q, theta, v, p, r, phi, psi) that makes
p, q, r and the Euler angles first order, and u, v, w second order in their force part but
first order in their kinematic part ``-omega x V`` (the body axes turn with the
Euler-stepped attitude: ``v_dot = ... - u r`` carries the Dutch roll's heading into v).

On a mode with eigenvalue lambda one Euler step multiplies by ``1 + lambda h`` instead of
``exp(lambda h)``: the flown eigenvalue is ``lambda - lambda^2 h / 2 + O(h^2)``, so the
error of that mode's motion grows as ``|lambda|^2 h t / 2`` while the mode lasts. For the
737's Dutch roll at condition VI (-0.36 +- 3.02j 1/s) that is 2.3 % RMS over 15 s at
1/120 s, most of the 2.6 % its rudder doublet missed by. How much of each mode a state
carries depends on the input and on the state's own excursion (the aileron's p shows the
Dutch roll's error four times more than its roll mode's), so the rule measures the error
where it is judged: it flies the linear model with JSBSim's integrators and exactly, for
the inputs that will be flown, and compares them with the project's normalized RMS.

The rule (:func:`choose_time_step`):

1. ``|lambda|_max h <= 0.1`` over the eigenvalues of A (:data:`STEP_BOUND`): every mode
   resolved, a tenth of its time constant per step (Euler is stable to 2, AB2 to 1, and the
   error is then first order in h to a few percent);
2. for every excitation (an input and the states judged on it, with their bound), JSBSim's
   integration error predicted on the linear model is at most a tenth of the bound
   (:data:`ERROR_SHARE`: 0.2 % for the 2 % criterion);
3. the step is JSBSim's 1/120 s halved until both hold, but never more than
   :data:`MAX_STEPS_PER_RUN` steps per run (JSBSim costs 10 to 25 us a step: a 15 s
   validation, four axes and the unforced run, costs about 0.2 s at 1/120 s and 3 to 6 s at
   the cap's 1/3840 s). When the cap binds, :class:`StepChoice` says so and by how much.

The error is first order in h, so it is computed at the coarsest step meeting (1),
extrapolated to the step that meets (2), and computed again there (the value reported).

The step must be chosen before JSBSim loads the model (FCS filters, actuators and
kinematic elements compute their coefficients from the step they see at loading), so a
command that needs a finer step than the session it linearized with loads a new one; the
zero-dt trim and the linear model do not depend on the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from jsblin.errors import UsageError

__all__ = ["StepChoice", "Excitation", "choose_time_step", "integration_error", "jsbsim_scheme_response",
           "STEP_BOUND", "ERROR_SHARE", "BASE_DT_S", "MAX_STEPS_PER_RUN", "finest_step_s"]

STEP_BOUND = 0.1
"""Largest ``|lambda|_max h`` of a step (dimensionless)."""
ERROR_SHARE = 0.1
"""JSBSim's predicted integration error is held to this share of the criterion it is judged by."""
BASE_DT_S = 1.0 / 120.0
"""JSBSim's usual step, s: the coarsest tried."""
MAX_STEPS_PER_RUN = 65536
"""The most steps one run may take (the cost cap): 1/3840 s for a 15 s run."""

_DEFAULT_DURATION_S = 15.0
_BODY_STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
_VELOCITIES = ("u", "v", "w")
_RATES = ("p", "q", "r")


@dataclass(frozen=True, eq=False)
class Excitation:
    """One input to be flown and what it is judged on, for the step rule.

    Attributes
    ----------
    label : str
        How messages name it (``"rudder doublet"``).
    du_model : callable
        ``du_model(t_s) -> ndarray (N, m)``: the model's input perturbations at the sample
        times ``t_s`` (s), in the model's input units.
    states : tuple of str
        The states judged on it.
    bound : float
        The criterion they are judged by (normalized RMS, e.g. 0.02).
    """

    label: str
    du_model: Callable[[np.ndarray], np.ndarray]
    states: tuple[str, ...]
    bound: float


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
        Both parts of the rule hold at ``dt_s``.
    given : bool
        The step was given (by the user, or by the session already loaded): kept, checked.
    message : str
        One line: the step and why, or the warning.
    integration_error : tuple of (str, str, float, float)
        ``(excitation, state, predicted normalized RMS, bound it is held to)`` at ``dt_s``
        for every judged state, the largest share of its bound first.
    n_steps : int
        Steps of one run of ``duration_s``.
    capped : bool
        The step is the finest the cap allows and the rule still does not hold there.
    duration_s : float
        The run length the rule was applied for, s.
    """

    dt_s: float
    fastest_rad_s: float
    product: float
    bound: float
    ok: bool
    given: bool
    message: str
    integration_error: tuple = ()
    n_steps: int = 0
    capped: bool = False
    duration_s: float = _DEFAULT_DURATION_S

    @property
    def worst_error(self) -> tuple[str, str, float, float] | None:
        """The judged state whose predicted error takes the largest share of its bound."""
        return self.integration_error[0] if self.integration_error else None

    def to_dict(self) -> dict:
        """JSON-ready: the step, its rate, why, and the predicted integration error per state."""
        return {"dt_s": self.dt_s, "rate_hz": 1.0 / self.dt_s, "n_steps": self.n_steps,
                "duration_s": self.duration_s, "given": self.given, "ok": self.ok, "capped": self.capped,
                "fastest_mode_per_s": self.fastest_rad_s, "lambda_h": self.product, "lambda_h_bound": self.bound,
                "error_share": ERROR_SHARE, "max_steps_per_run": MAX_STEPS_PER_RUN, "message": self.message,
                "predicted_integration_error": [
                    {"excitation": e, "state": s, "normalized_rms": _finite(v), "bound": b}
                    for e, s, v, b in self.integration_error]}


def finest_step_s(duration_s: float, base_dt_s: float = BASE_DT_S, max_steps: int = MAX_STEPS_PER_RUN) -> float:
    """The finest step of the ladder ``base / 2^k`` a run of ``duration_s`` may take under the cap, s."""
    dt = base_dt_s
    while duration_s / (dt / 2.0) <= max_steps * (1.0 + 1e-12):
        dt /= 2.0
    return dt


def jsbsim_scheme_response(model: Any, du_model_inputs: np.ndarray, dt_s: float) -> np.ndarray:
    """The linear perturbation stepped as JSBSim's default integrators step the aircraft.

    Rates and attitude (p, q, r, theta, phi, psi) by rectangular Euler; the force part of
    u, v, w by second-order Adams-Bashforth (its history starts at the first derivative,
    as FGPropagate::InitializeDerivatives), their kinematic part ``-omega x V`` (linearized
    about the trim's velocity and rates) by Euler, as the body axes turn with the
    Euler-stepped attitude.

    Parameters
    ----------
    model : LinearModel
        Body axes: ``A``, ``B``, ``x0``, ``states`` (u, w, q, theta, v, p, r, phi, psi).
    du_model_inputs : ndarray, shape (N, m)
        Input perturbations at each sample, model input units (``du[k]`` acts over step k).
    dt_s : float
        Step h, s.

    Returns
    -------
    ndarray, shape (N, n)
        ``dx``, SI; row 0 is zero.
    """
    du = np.asarray(du_model_inputs, dtype=float)
    return _flights(model, [du], dt_s)[1][0]


def integration_error(model: Any, excitations: Sequence[Excitation], dt_s: float,
                      duration_s: float = _DEFAULT_DURATION_S) -> tuple[tuple[str, str, float, float], ...]:
    """JSBSim's integration error predicted on the linear model, per excitation and judged state.

    The normalized RMS (the project's metric, :func:`jsblin.response.mismatch`) of the
    linear model flown by :func:`jsbsim_scheme_response` against its exact solution, over
    ``duration_s`` at ``dt_s``.

    Returns
    -------
    tuple of (excitation, state, normalized RMS, bound)
        ``bound`` is :data:`ERROR_SHARE` of the excitation's; the largest share first.
    """
    if not excitations:
        return ()
    n_steps = int(round(duration_s / dt_s))
    t_s = np.arange(n_steps + 1) * dt_s
    dus = [np.asarray(e.du_model(t_s), dtype=float) for e in excitations]
    exact, scheme = _flights(model, dus, dt_s)
    states = list(model.states)
    out = []
    for e, x_e, x_s in zip(excitations, exact, scheme):
        for s in e.states:
            j = states.index(s)
            excursion = float(np.max(np.abs(x_e[:, j])))
            value = (float(np.sqrt(np.mean((x_s[:, j] - x_e[:, j]) ** 2))) / excursion
                     if excursion > 0.0 else float("nan"))
            out.append((e.label, s, value, ERROR_SHARE * e.bound))
    return tuple(sorted(out, key=lambda r: -_share(r)))


def choose_time_step(model: Any, dt_s: float | None = None, *, excitations: Sequence[Excitation] = (),
                     duration_s: float = _DEFAULT_DURATION_S, bound: float = STEP_BOUND,
                     base_dt_s: float = BASE_DT_S, max_steps: int = MAX_STEPS_PER_RUN) -> StepChoice:
    """The step for flying the linear model ``model`` with ``excitations`` (the rule above).

    Parameters
    ----------
    model : LinearModel or ndarray
        The body-axis model (``A``, ``B``, ``x0``, ``states``); a bare state matrix A
        (1/s) applies the resolution part of the rule only (no excitations).
    dt_s : float, optional
        A step already fixed (given by the user, or the step a session was loaded at), s:
        kept, and checked against the rule.
    excitations : sequence of Excitation
        The inputs to be flown and the states judged on them.
    duration_s : float
        Length of one run, s (for the error and the cap).
    bound : float
        Largest ``|lambda| dt`` allowed.
    base_dt_s : float
        The coarsest step, s (halved from there).
    max_steps : int
        The most steps per run: the finest step is the ladder's last under it.

    Returns
    -------
    StepChoice
    """
    A = np.asarray(model.A if hasattr(model, "A") else model, dtype=float)
    if excitations and not hasattr(model, "B"):
        raise UsageError("the step rule needs the linear model (A, B, x0, states) to predict JSBSim's "
                         "integration error of the inputs, got a bare matrix")
    if not (duration_s > 0.0 and math.isfinite(duration_s)):
        raise UsageError(f"duration_s must be a positive number of seconds, got {duration_s!r}")
    eig = np.linalg.eigvals(A) if A.size else np.zeros(0)
    finite = eig[np.isfinite(eig)]
    fastest = float(np.max(np.abs(finite))) if finite.size else 0.0
    finest = finest_step_s(duration_s, base_dt_s, max_steps)

    def errors(h: float) -> tuple:
        return integration_error(model, excitations, h, duration_s) if excitations else ()

    if dt_s is not None:
        errs = errors(float(dt_s))
        return _choice(float(dt_s), fastest, bound, errs, duration_s, given=True, capped=False,
                       base_dt_s=base_dt_s, finest=finest)
    dt = base_dt_s
    while fastest * dt > bound and dt / 2.0 >= finest * (1.0 - 1e-12):
        dt /= 2.0
    errs = errors(dt)
    worst = max((_share(e) for e in errs), default=0.0)
    if worst > 1.0 and dt > finest:
        # First order in h: halve as many times as the share needs, then measure again there.
        halvings = max(1, math.ceil(math.log2(worst)))
        dt = max(dt / 2.0 ** halvings, finest)
        errs = errors(dt)
        while max((_share(e) for e in errs), default=0.0) > 1.0 and dt / 2.0 >= finest * (1.0 - 1e-12):
            dt /= 2.0
            errs = errors(dt)
    ok = fastest * dt <= bound and max((_share(e) for e in errs), default=0.0) <= 1.0
    return _choice(dt, fastest, bound, errs, duration_s, given=False, capped=not ok and dt <= finest * (1 + 1e-12),
                   base_dt_s=base_dt_s, finest=finest)


# ---------------------------------------------------------------- helpers


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _share(entry: tuple) -> float:
    value, held_to = entry[2], entry[3]
    return value / held_to if math.isfinite(value) and held_to > 0.0 else 0.0


def _step_text(dt_s: float) -> str:
    rate = 1.0 / dt_s
    return f"1/{rate:.0f} s" if abs(rate - round(rate)) < 1e-6 * rate else f"{dt_s:.4g} s"


def _choice(dt: float, fastest: float, bound: float, errs: tuple, duration_s: float, *, given: bool,
            capped: bool, base_dt_s: float, finest: float) -> StepChoice:
    product = fastest * dt
    resolved = product <= bound
    worst = errs[0] if errs else None
    small = worst is None or _share(worst) <= 1.0
    ok = resolved and small
    n_steps = int(round(duration_s / dt))
    err_text = ""
    if worst is not None:
        e, s, v, b = worst
        err_text = (f"JSBSim's integration error, predicted on the linear model, {100 * v:.3g} % on {s} "
                    f"({e}) {'within' if _share(worst) <= 1.0 else 'over'} a tenth of its "
                    f"{100 * b / ERROR_SHARE:g} % bound")
    lam_text = f"|lambda|max dt = {product:.3g}"
    if given:
        head = f"step {_step_text(dt)} (given, {n_steps} steps)"
    elif dt == base_dt_s:
        head = f"step {_step_text(dt)} (JSBSim's rate, {n_steps} steps)"
    else:
        halvings = round(math.log2(base_dt_s / dt))
        head = f"step {_step_text(dt)} (JSBSim's 1/120 s halved {halvings} times, {n_steps} steps)"
    parts = [head + ":", lam_text + (f" <= {bound:g}" if resolved else f" > {bound:g}")]
    if err_text:
        parts[-1] += ";"
        parts.append(err_text)
    msg = " ".join(parts)
    if not resolved:
        msg += (f"; the fastest mode ({fastest:.3g} 1/s) is too fast for JSBSim's explicit integrators at "
                f"this step")
    if capped:
        msg += (f"; the cap of {MAX_STEPS_PER_RUN} steps per run binds (finest step {_step_text(finest)}), so that "
                f"much of the mismatch is JSBSim's own integration error, not the linear model's")
    elif given and not ok:
        msg += "; the rule asks for a finer step" + (f" (--dt {bound / fastest:.3g} or less resolves the fastest "
                                                     f"mode)" if not resolved and fastest > 0.0 else "")
    return StepChoice(dt_s=float(dt), fastest_rad_s=fastest, product=product, bound=bound, ok=ok, given=given,
                      message=msg, integration_error=errs, n_steps=n_steps, capped=capped, duration_s=float(duration_s))


def _kinematic_matrix(model: Any) -> np.ndarray:
    """``d(-omega x V)/dx`` in the body-axis states, about the trim's velocity and rates (1/s, m/s)."""
    states = list(model.states)
    n = len(states)
    K = np.zeros((n, n))
    if not all(s in states for s in _VELOCITIES + _RATES):
        return K
    x0 = np.asarray(model.x0, dtype=float)
    iv = [states.index(s) for s in _VELOCITIES]
    iw = [states.index(s) for s in _RATES]
    V0 = x0[iv]
    W0 = x0[iw]

    def cross(a: np.ndarray) -> np.ndarray:
        return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])

    # -(dw x V0) - (W0 x dV) = [V0x] dw - [W0x] dV
    K[np.ix_(iv, iw)] = cross(V0)
    K[np.ix_(iv, iv)] = -cross(W0)
    return K


def _flights(model: Any, dus: Sequence[np.ndarray], dt_s: float) -> tuple[list, list]:
    """Exact (zero-order hold) and JSBSim-scheme perturbations for each input history, one loop."""
    from jsblin.response import coeff

    A = np.asarray(model.A, dtype=float)
    B = np.asarray(model.B, dtype=float)
    n = A.shape[0]
    h = float(dt_s)
    states = list(model.states)
    translational = np.array([s in _VELOCITIES for s in states], dtype=float)
    rotational = 1.0 - translational
    K = _kinematic_matrix(model) * translational[:, None]
    F = A - K
    disc = coeff(A, B, h, "exact")
    R, T = np.diag(rotational), np.diag(translational)
    # z = [dx_exact, dx_scheme, g_prev]: g is the force part of the derivative (AB2's history)
    M = np.zeros((3 * n, 3 * n))
    M[:n, :n] = disc.eah
    M[n:2 * n, n:2 * n] = np.eye(n) + h * (R @ A + 1.5 * T @ F + T @ K)
    M[n:2 * n, 2 * n:] = -0.5 * h * T
    M[2 * n:, n:2 * n] = F
    G = np.vstack([disc.p, h * (R + 1.5 * T) @ B, B])
    N = dus[0].shape[0]
    E = len(dus)
    du = np.stack([np.asarray(d, dtype=float).reshape(N, -1) for d in dus], axis=2)  # (N, m, E)
    forcing = np.einsum("im,kme->kie", G, du)
    z = np.zeros((N, 3 * n, E))
    z[0, 2 * n:] = B @ du[0]  # the AB2 history starts at the first derivative
    for k in range(N - 1):
        z[k + 1] = M @ z[k] + forcing[k]
    exact = [z[:, :n, e] for e in range(E)]
    scheme = [z[:, n:2 * n, e] for e in range(E)]
    return exact, scheme
