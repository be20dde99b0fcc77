"""The outputs of a linear model, ``delta y = C delta x + D delta u``.

Besides the states themselves, a control engineer needs the quantities autopilots and
flying-qualities criteria are written in. They are built here from the same trim and the
same Jacobian as A and B:

- kinematic outputs, analytic in the body-axis trim state (``D = 0``): ``alpha =
  atan2(w, u)``, ``beta = asin(v / V)``, ``vt = |(u, v, w)|`` (the true airspeed; named
  ``vt`` as the wind-axis state is, so that no case-insensitive reader confuses it with
  ``v``; ``V`` is accepted as its alias), ``h_dot = u sin(theta) - v sin(phi) cos(theta)
  - w cos(phi) cos(theta)`` (JSBSim's ``-v_down``) and ``gamma = asin(h_dot / V)``, all
  rad or m/s;
- load factors, in g of :data:`jsblin.units.G0_M_S2`: the specific force at the c.g. is
  the acceleration ``(u_dot, v_dot, w_dot) + (omega + 2 Omega) x (u, v, w)`` (JSBSim's
  velocities and rates are relative to the rotating Earth, whose rate is Omega) less
  gravity ``g (-sin theta, sin phi cos theta, cos phi cos theta)``, with ``u_dot, v_dot,
  w_dot`` the rows of A and B (so their error estimates carry over); ``nz`` is minus its z
  component (1 in level flight), ``ny`` its y component. At a point ``r`` from the c.g.
  (``nz_at_m``, body axes x forward, y right, z down, m) ``nz_p`` and ``ny_p`` add
  ``omega_dot x r + omega x (omega x r)``, ``omega_dot`` the rows of p_dot, q_dot, r_dot.

The kinematic terms are differentiated by the complex step (exact to rounding). Gravity is
the model's own, read from A (JSBSim's varies with height and latitude and holds the
centrifugal term: 9.754 m/s^2 for the 737 at 6096 m on the equator), since the specific
force does not depend on the attitude; the load factors are then in standard g (G0 =
9.80665 m/s^2) as JSBSim's ``accelerations/Nz`` is (tests/test_outputs.py compares them).
Pure math: never imports jsbsim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jsblin.errors import UnknownNameError, UsageError
from jsblin.units import G0_M_S2

__all__ = ["OUTPUTS", "OUTPUT_UNITS", "POINT_OUTPUTS", "OutputSet", "output_set", "resolve_outputs",
           "parse_outputs", "parse_point"]

OUTPUTS = ("alpha", "beta", "gamma", "vt", "nz", "ny", "h_dot")
"""The derived outputs every body-axis model gets by default, after its states."""

POINT_OUTPUTS = ("nz_p", "ny_p")
"""The load factors at the point ``nz_at_m``, added when a point is given."""

OUTPUT_UNITS = {"alpha": "rad", "beta": "rad", "gamma": "rad", "vt": "m/s", "nz": "g", "ny": "g",
                "h_dot": "m/s", "nz_p": "g", "ny_p": "g"}
"""The unit of each derived output."""

_ALIASES = {"V": "vt"}
_EARTH_RATE_RAD_S = 7.292115e-5  # WGS84's, which JSBSim's planet turns at
_NEEDS = ("u", "w", "q", "theta", "v", "p", "r", "phi")


@dataclass(frozen=True, eq=False)
class OutputSet:
    """The outputs of one model: names, units, C, D, their trim values and error estimates.

    Attributes
    ----------
    names, units : tuple of str
    C : ndarray, shape (k, n)
        Output per state, in output units per state unit.
    D : ndarray, shape (k, m)
        Output per input.
    y0 : ndarray, shape (k,)
        The outputs at the trim.
    C_error, D_error : ndarray
        Estimated absolute errors (from A's and B's for the load factors; 0 for the
        kinematic rows, which are exact derivatives).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    C: np.ndarray
    D: np.ndarray
    y0: np.ndarray
    C_error: np.ndarray
    D_error: np.ndarray


def parse_outputs(text: str) -> tuple[str, ...]:
    """``--outputs``'s comma list (``"alpha,nz,q"``) as names; ``V`` stands for ``vt``."""
    names = tuple(_ALIASES.get(p.strip(), p.strip()) for p in str(text).split(",") if p.strip())
    if not names:
        raise UsageError(f"outputs takes a comma-separated list of output names; got {text!r}", parameter="outputs")
    return names


def parse_point(text: str) -> tuple[float, float, float]:
    """``--nz-at``'s ``X,Y,Z`` (m from the c.g., body axes x forward, y right, z down)."""
    try:
        xyz = tuple(float(p) for p in str(text).split(","))
    except ValueError:
        xyz = ()
    if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
        raise UsageError(f"nz_at_m takes three numbers X,Y,Z in m from the c.g. (body axes: x forward, y right, "
                         f"z down); got {text!r}", parameter="nz_at_m")
    return xyz  # type: ignore[return-value]


def resolve_outputs(states, outputs=None, nz_at_m=None) -> tuple[str, ...]:
    """The output names of a model with body-axis ``states``: ``outputs`` checked, or the
    default (the states, then :data:`OUTPUTS`, then :data:`POINT_OUTPUTS` with a point).

    Raises
    ------
    UnknownNameError
        A name that is neither a state nor a derived output (the message lists them).
    UsageError
        A name given twice, a point output without ``nz_at_m``, or a derived output of a
        model that lacks the body-axis states it needs.
    """
    states = tuple(states)
    derivable = all(s in states for s in _NEEDS)
    known = OUTPUTS + (POINT_OUTPUTS if nz_at_m is not None else ())
    if outputs is None:
        return states + (tuple(o for o in known if o not in states) if derivable else ())
    if isinstance(outputs, str):
        outputs = parse_outputs(outputs)
    names = tuple(_ALIASES.get(str(o), str(o)) for o in outputs)
    allowed = states + tuple(o for o in known if o not in states)
    for name in names:
        if name in POINT_OUTPUTS and nz_at_m is None and name not in states:
            raise UsageError(f"output {name!r} is the load factor at a point: give nz_at_m (X,Y,Z in m)",
                             parameter="outputs")
        if name not in allowed:
            raise UnknownNameError(f"unknown output {name!r}; outputs are among: {', '.join(allowed)} "
                                   f"(V for vt)", parameter="outputs")
        if name not in states and not derivable:
            raise UsageError(f"output {name!r} needs the body-axis states {', '.join(_NEEDS)}; the model has "
                             f"{', '.join(states)}", parameter="outputs")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f"output {twice[0]!r} is asked for twice; give each output once", parameter="outputs")
    return names


def output_set(states, state_units, x0, xdot0, A, B, A_error=None, B_error=None, *, outputs=None,
               nz_at_m=None, latitude_rad: float = 0.0) -> OutputSet:
    """C, D, y0 and their errors for a body-axis model (see the module's docstring).

    Parameters
    ----------
    states, state_units : sequence of str
        The model's body-axis states (``u, w, q, theta, v, p, r, phi, psi``, extra
        states after) and their units.
    x0, xdot0 : array_like, shape (n,)
        Trim state and the state derivative left there, SI.
    A, B : array_like
        The model's Jacobians; A_error, B_error their error estimates (NaN when absent).
    outputs : sequence of str, optional
        Names (:func:`resolve_outputs`); default the states and every derived output.
    nz_at_m : (x, y, z), optional
        The point of ``nz_p``, ``ny_p``, m from the c.g. in body axes.
    latitude_rad : float
        Where the aircraft flies on the rotating Earth (the Coriolis term of the
        specific force, ``2 Omega x V``, about 0.0035 g per rad of heading at the equator).

    Returns
    -------
    OutputSet
    """
    states = tuple(states)
    names = resolve_outputs(states, outputs, nz_at_m)
    x0 = np.asarray(x0, dtype=float)
    xdot0 = np.asarray(xdot0, dtype=float)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, m = A.shape[0], B.shape[1]
    Ae = np.zeros_like(A) if A_error is None else np.nan_to_num(np.asarray(A_error, dtype=float))
    Be = np.zeros_like(B) if B_error is None else np.nan_to_num(np.asarray(B_error, dtype=float))
    unit_of = dict(zip(states, state_units))
    rows = {}
    for name in names:
        if name in states:
            c = np.zeros(n)
            c[states.index(name)] = 1.0
            rows[name] = (c, np.zeros(m), float(x0[states.index(name)]), np.zeros(n), np.zeros(m))
    derived = [nm for nm in names if nm not in rows]
    if derived:
        rows.update(_derived_rows(states, x0, xdot0, A, B, Ae, Be, derived, nz_at_m, latitude_rad))
    C = np.array([rows[nm][0] for nm in names]).reshape(len(names), n)
    D = np.array([rows[nm][1] for nm in names]).reshape(len(names), m)
    y0 = np.array([rows[nm][2] for nm in names], dtype=float)
    Ce = np.array([rows[nm][3] for nm in names]).reshape(len(names), n)
    De = np.array([rows[nm][4] for nm in names]).reshape(len(names), m)
    units = tuple(unit_of[nm] if nm in unit_of else OUTPUT_UNITS[nm] for nm in names)
    return OutputSet(names, units, C, D, y0, Ce, De)


def _kinematics(x, i, lat_rad, point, g):
    """The kinematic parts of the outputs at state ``x`` (complex-safe, for the complex-step
    derivative): alpha, beta, vt, h_dot, gamma, the specific force's terms beyond the
    body accelerations (``(omega + 2 Omega) x V`` less gravity, m/s^2, x y z) and, at the
    point, ``omega x (omega x r)`` (y z)."""
    u, w, q, th, v, p, r, ph = (x[i[s]] for s in _NEEDS)
    psi = x[i["psi"]] if "psi" in i else 0.0
    st, ct, sf, cf, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph), np.sin(psi), np.cos(psi)
    V = np.sqrt(u * u + v * v + w * w)
    h_dot = u * st - v * sf * ct - w * cf * ct
    # The Earth's rate in body axes: NED (cos lat, 0, -sin lat) turned by psi, theta, phi.
    on, od = _EARTH_RATE_RAD_S * math.cos(lat_rad), -_EARTH_RATE_RAD_S * math.sin(lat_rad)
    ox = ct * cp * on - st * od
    oy = (sf * st * cp - cf * sp) * on + sf * ct * od
    oz = (cf * st * cp + sf * sp) * on + cf * ct * od
    a, b, c = p + 2 * ox, q + 2 * oy, r + 2 * oz
    out = [np.arctan(w / u), np.arcsin(v / V), V, h_dot, np.arcsin(h_dot / V),
           b * w - c * v + g * st, c * u - a * w - g * sf * ct, a * v - b * u - g * cf * ct]
    if point is not None:
        rx, ry, rz = point
        dot = p * rx + q * ry + r * rz
        om2 = p * p + q * q + r * r
        out += [q * dot - ry * om2, r * dot - rz * om2]
    return out


def _model_gravity(A, i, jac) -> float:
    """The gravity the model has, m/s^2, from its own Jacobian: the specific force (aero and
    thrust) does not depend on the attitude, so the attitude columns of the velocity rows
    are gravity's and the Coriolis term's alone. Least squares over theta, phi (and psi)
    of u_dot, v_dot, w_dot; G0 when the model has no such columns."""
    rows = [i["u"], i["v"], i["w"]]
    cols = [i[s] for s in ("theta", "phi", "psi") if s in i]
    _, K0 = jac(0.0)
    _, K1 = jac(1.0)
    unit = (K1 - K0)[5:8][:, cols]  # gravity's share per m/s^2 of g (the kinematics are linear in g)
    # A's attitude columns are the acceleration less the specific force: -(kinematic terms).
    target = -np.asarray(A)[np.ix_(rows, cols)] - K0[5:8][:, cols]
    norm = float(np.sum(unit * unit))
    if not norm > 0.0 or not np.all(np.isfinite(target)):
        return G0_M_S2
    g = float(np.sum(unit * target) / norm)
    return g if 0.5 * G0_M_S2 < g < 1.5 * G0_M_S2 else G0_M_S2


def _derived_rows(states, x0, xdot0, A, B, Ae, Be, names, point, lat_rad):
    n, m = A.shape[0], B.shape[1]
    i = {s: states.index(s) for s in (*_NEEDS, "psi") if s in states}
    u, w, v = (float(x0[i[s]]) for s in ("u", "w", "v"))
    if not (u > 0.0 and math.sqrt(u * u + v * v + w * w) > 0.0):
        raise UsageError(f"the derived outputs need a forward trim speed u > 0 m/s; got u {u}, v {v}, w {w}")
    point = None if point is None else tuple(float(c) for c in point)
    x = np.asarray(x0, dtype=float)

    # Complex-step derivative (exact to rounding for these analytic relations), every column
    # at once: column 0 the trim, column j + 1 the trim with an imaginary step in state j. The
    # kinematics are affine in g, so two evaluations (g = 0 and g = 1) give them at any g.
    h = 1e-30
    X = np.repeat(x.astype(complex)[:, None], n + 1, axis=1)
    X[np.arange(n), np.arange(1, n + 1)] += 1j * h
    parts = []
    for g in (0.0, 1.0):
        values = np.array(_kinematics(X, i, lat_rad, point, g))  # each row depends on X: shape (n + 1,)
        parts.append((values[:, 0].real.copy(), values[:, 1:].imag / h))

    def jac(g):
        (k00, K0), (k01, K1) = parts
        return k00 + g * (k01 - k00), K0 + g * (K1 - K0)

    k0, K = jac(_model_gravity(A, i, jac))
    zn, zm = np.zeros(n), np.zeros(m)
    out = {key: (K[k], zm, k0[k], zn, zm) for k, key in enumerate(("alpha", "beta", "vt", "h_dot", "gamma"))}
    g = G0_M_S2  # load factors are in standard g, as JSBSim's accelerations/Nz
    iu, iv, iw = i["u"], i["v"], i["w"]
    # The specific force at the c.g.: the rows of A and B, plus the kinematic terms.
    f = {ax: (A[row] + K[5 + k], B[row], xdot0[row] + k0[5 + k], Ae[row], Be[row])
         for k, (ax, row) in enumerate((("x", iu), ("y", iv), ("z", iw)))}
    out["nz"] = tuple(-c / g if k < 3 else c / g for k, c in enumerate(f["z"]))
    out["ny"] = tuple(c / g for c in f["y"])
    if point is not None:
        rx, ry, rz = point
        ip, iq, ir = i["p"], i["q"], i["r"]
        # omega_dot x r: linear in the rows of p_dot, q_dot, r_dot.
        for name, base, (ra, ca), (rb, cb), kk, sign in (
                ("ny_p", out["ny"], (ir, rx), (ip, -rz), 8, 1.0),
                ("nz_p", out["nz"], (ip, ry), (iq, -rx), 9, -1.0)):
            C_ = ca * A[ra] + cb * A[rb] + K[kk]
            D_ = ca * B[ra] + cb * B[rb]
            y_ = ca * xdot0[ra] + cb * xdot0[rb] + k0[kk]
            Ce_ = abs(ca) * Ae[ra] + abs(cb) * Ae[rb]
            De_ = abs(ca) * Be[ra] + abs(cb) * Be[rb]
            out[name] = (base[0] + sign * C_ / g, base[1] + sign * D_ / g, base[2] + sign * y_ / g,
                         base[3] + Ce_ / g, base[4] + De_ / g)
    return {nm: out[nm] for nm in names}
