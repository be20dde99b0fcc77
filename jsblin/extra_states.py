"""States beyond the nine body-axis ones, and the vocabulary of ``--with``.

The linear model's state vector is TM-78710 Table II's nine body-axis states
(``u, w, q, theta, v, p, r, phi, psi``), then the extra states asked for with
``with_states`` (CLI ``--with KIND[,KIND...]``), always in the order of
:data:`EXTRA_STATES` whatever the order asked, so that one state set has one layout.

Each kind is one :class:`ExtraState` record here; the layers that must know more about
it keep that in one table of their own, keyed by the same kind, and a test checks that
every kind has an entry in each:

- :mod:`jsblin.session` (``_EXTRA_IO``): the JSBSim properties that set it, read it and
  give its derivative in the same zero-dt evaluation as the body accelerations;
- :mod:`jsblin.perturbation` (``extra_state_steps``): its perturbation size;
- :mod:`jsblin.modes` reads :attr:`ExtraState.axis`, :attr:`ExtraState.mode` and
  :attr:`ExtraState.scale` from here to name the root the state brings.

Kinds
-----
``engines``
    the engines' own states after the others: a turbine's N2 [%] (``engine<i>_n2``), a
    piston engine's propeller RPM (``engine<i>_rpm``) and manifold pressure [Pa]
    (``engine<i>_map``): see :mod:`jsblin.engine_states`. Their names depend on the aircraft, so
    :func:`state_names` leaves them out and the session adds them.
``fcs``
    the FCS's first-order dynamic elements after the others (the engines' too): each
    residualized lag, washout and lead-lag filter and each actuator lag, named after the
    element's output property (``fcs/yaw-damper-washout``, ``fcs/elevator-actuator``), the
    state ``z = output - (c1/c3) input`` of JSBSim's lead-lag form with the model's own
    coefficients: see :mod:`jsblin.fcs_dynamics`. Named by the session, like the engines'.
``altitude``
    ``h`` [m], the height above sea level (JSBSim's ``position/h-sl-ft``), whose rate is
    ``h_dot = u sin(theta) - v sin(phi) cos(theta) - w cos(phi) cos(theta)`` on a flat
    Earth. With it, A carries how density and thrust change with height: on the 737 at
    TM-78710 condition VI the phugoid period goes from 117.9 s (9 states) to 102 s, which
    JSBSim flies, and a slow real root, the ``height`` mode, appears.
"""

from __future__ import annotations

from dataclasses import dataclass

from jsblin.errors import UnknownNameError, UsageError
from jsblin.linear import BODY_STATE_UNITS, BODY_STATES

__all__ = ["ExtraState", "EXTRA_STATES", "WITH_KINDS", "parse_with", "resolve_with", "state_names",
           "state_units", "kinds_of_states", "is_fcs_state"]

@dataclass(frozen=True)
class ExtraState:
    """One kind of extra state.

    Attributes
    ----------
    kind : str
        The word ``--with`` takes (``"altitude"``).
    name : str
        The state's name in models and files (``"h"``).
    unit : str
        Its SI unit (``"m"``).
    axis : str
        ``"lon"`` or ``"lat"``: the axis whose modes it joins (for the mode namer).
    mode : str
        The name of the real root the state adds to its axis (``"height"``).
    scale : str
        How the mode namer makes its eigenvector component comparable with the angles:
        ``"energy_height"`` divides it by ``V^2 / g`` (so that the phugoid's exchange of
        height for speed, ``g dh = V du``, weighs ``dh`` as much as ``du / V``).
    description : str
        One line for help texts.
    per_engine : bool
        The kind stands for one state per engine (``engines``) or per FCS element (``fcs``) of
        the aircraft: its names and units are the session's (:mod:`jsblin.engine_states`,
        :mod:`jsblin.fcs_dynamics`), not ``name``/``unit``.
    """

    kind: str
    name: str
    unit: str
    axis: str
    mode: str
    scale: str
    description: str
    per_engine: bool = False


EXTRA_STATES: dict[str, ExtraState] = {
    "altitude": ExtraState(kind="altitude", name="h", unit="m", axis="lon", mode="height",
                           scale="energy_height",
                           description="h [m], height above sea level, as the 10th state (after psi)"),
    "engines": ExtraState(kind="engines", name="", unit="", axis="lon", mode="engine_spool", scale="none",
                          description="each engine's own states after the others: a turbine's N2 [%] (engine<i>_n2), "
                                      "a piston engine's propeller RPM (engine<i>_rpm) and manifold pressure [Pa] "
                                      "(engine<i>_map); the throttle as input",
                          per_engine=True),
    "fcs": ExtraState(kind="fcs", name="", unit="", axis="fcs", mode="fcs", scale="none",
                      description="each FCS lag, washout and lead-lag filter and actuator lag as a state named "
                                  "after the element (fcs/yaw-damper-washout); the pilot's commands as inputs",
                      per_engine=True),
}
"""The registry: kind -> :class:`ExtraState`, in the order the states follow psi."""

WITH_KINDS = tuple(EXTRA_STATES)
"""The kinds ``--with`` accepts."""


def resolve_with(with_states) -> tuple[ExtraState, ...]:
    """The records of ``with_states`` (kinds), in registry order.

    Parameters
    ----------
    with_states : sequence of str
        Kinds such as ``("altitude",)``; ``()`` for none.

    Raises
    ------
    UnknownNameError
        A kind that is not in :data:`EXTRA_STATES` (the message lists those that are).
    UsageError
        A kind given twice, or ``with_states`` a bare string.
    """
    if isinstance(with_states, str):
        raise UsageError(f"with_states must be a tuple of kinds such as ('altitude',), not the string "
                         f"{with_states!r}", parameter="with_states")
    kinds = [str(k) for k in with_states]
    for k in kinds:
        if k not in EXTRA_STATES:
            raise UnknownNameError(f"unknown extra state {k!r}; with_states takes kinds among: "
                                   f"{', '.join(WITH_KINDS)}", parameter="with_states")
    twice = sorted({k for k in kinds if kinds.count(k) > 1})
    if twice:
        raise UsageError(f"extra state {twice[0]!r} is asked for twice in with_states; give each kind once",
                         parameter="with_states")
    return tuple(e for kind, e in EXTRA_STATES.items() if kind in kinds)


def parse_with(text: str) -> tuple[str, ...]:
    """Parse ``--with``'s comma list (``"altitude"``) into kinds in registry order.

    An empty string gives ``()``. Raises like :func:`resolve_with`.
    """
    kinds = [p.strip() for p in str(text).split(",") if p.strip()]
    return tuple(e.kind for e in resolve_with(kinds))


def state_names(with_states=()) -> tuple[str, ...]:
    """The state names of a model with these extra states: the nine body-axis states, then theirs."""
    return BODY_STATES + tuple(e.name for e in resolve_with(with_states) if not e.per_engine)


def state_units(with_states=()) -> tuple[str, ...]:
    """The SI units of :func:`state_names`."""
    return BODY_STATE_UNITS + tuple(e.unit for e in resolve_with(with_states) if not e.per_engine)


def kinds_of_states(states) -> tuple[str, ...]:
    """The kinds whose states appear among ``states`` (names), in registry order."""
    from jsblin.engine_states import is_engine_state

    names = set(states)
    found = {"engines": any(is_engine_state(n) for n in names), "fcs": any(is_fcs_state(n) for n in names)}
    return tuple(e.kind for e in EXTRA_STATES.values() if (found[e.kind] if e.per_engine else e.name in names))


def is_fcs_state(name: str) -> bool:
    """Whether ``name`` is an FCS element's state (``--with fcs``): an FCS property (``fcs/...``)."""
    from jsblin.carryover import is_fcs_property

    return is_fcs_property(name)
