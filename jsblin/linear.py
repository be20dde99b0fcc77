"""The linear perturbation model ``delta x_dot = A delta x + B delta u`` and its files.

States are ordered as TM-78710 Table II (``u, w, q, theta, v, p, r, phi, psi``) in
body axes; :func:`to_axes` gives the stability-axis and (V, alpha, beta) wind forms by
the similarity transform of TM-78710 (``A_D = S^-1 A S``, ``B_D = S^-1 B``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["LinearModel", "BODY_STATES", "BODY_STATE_UNITS"]

BODY_STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
BODY_STATE_UNITS = ("m/s", "m/s", "rad/s", "rad", "m/s", "rad/s", "rad/s", "rad", "rad")


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A linear perturbation model about a trim point.

    Attributes
    ----------
    aircraft : str
        Aircraft name as given to jsblin (e.g. ``"737"``).
    states, state_units : tuple of str
        State names and units (SI), in the order of the rows of ``A``.
    inputs, input_units : tuple of str
        Input names and units (thrust in N, surfaces in deg), columns of ``B``.
    x0 : ndarray, shape (n,)
        Trim state, SI.
    u0 : ndarray, shape (m,)
        Trim inputs, in ``input_units``.
    xdot0 : ndarray, shape (n,)
        ``f(x0, u0)``: the state derivative left at the trim point, SI.
    A : ndarray, shape (n, n)
        State Jacobian, SI (1/s for like units).
    B : ndarray, shape (n, m)
        Input Jacobian, state-derivative units per input unit.
    A_error, B_error : ndarray
        Estimated absolute error of every entry of ``A`` and ``B`` (same units): the
        spread between the Lagrange formulas / step sizes, TM-78710 p. 9.
    axes : str
        ``"body"``, ``"stability"`` or ``"wind"``.
    points : int
        The Lagrange formula used: 3, 5 or 7.
    steps : dict
        Perturbation used per state and input name, in their units.
    condition : dict
        The flight condition requested and achieved (JSON-ready).
    trim : dict
        ``converged``, ``how``, ``residuals`` and ``properties`` (JSON-ready).
    provenance : dict
        Versions, options (``fcs``, ``step_scale``) and the runtime model used.
    """

    aircraft: str
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    inputs: tuple[str, ...]
    input_units: tuple[str, ...]
    x0: np.ndarray
    u0: np.ndarray
    xdot0: np.ndarray
    A: np.ndarray
    B: np.ndarray
    A_error: np.ndarray
    B_error: np.ndarray
    axes: str = "body"
    points: int = 5
    steps: dict[str, float] = field(default_factory=dict)
    condition: dict[str, Any] = field(default_factory=dict)
    trim: dict[str, Any] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)
