"""One call from Python: an aircraft and a flight condition in, a trim, a linear model or a
validation out.

>>> import jsblin
>>> model = jsblin.trim_and_linearize("737", condition="VI", fcs="off")   # doctest: +SKIP

These functions are what ``jsblin trim``, ``jsblin trim-and-linearize`` and ``jsblin
validate`` do, with the flags as keyword arguments named as the flags are
(``altitude_ft``, ``mach``, ``vc_kts``, ``gamma_deg``, ``cg``, ``hold``, ``fcs``,
``root``, ``with_states``); :func:`open_session` is the one place both the command line
and these functions turn them into a loaded :class:`~jsblin.session.Session`.
"""

from __future__ import annotations

import inspect
from typing import Any

from jsblin.errors import UsageError

__all__ = ["open_session", "trim", "trim_and_linearize", "validate"]


def open_session(aircraft: str, *, condition: str | None = None, cg: str | float | None = None, hold: str = "mach",
                 altitude_ft: float | None = None, mach: float | None = None, vc_kts: float | None = None,
                 gamma_deg: float | None = None, fcs: str | None = None, with_states=(), root=None,
                 extra_functions: tuple = (), dt_s: float | None = None, steady=None):
    """A :class:`~jsblin.session.Session` of ``aircraft`` loaded at a flight condition.

    Parameters
    ----------
    aircraft : str
        A jsblin aircraft (``"737"``) or any JSBSim model of the wheel or of ``root``.
    condition : str, optional
        A named condition of a jsblin aircraft (``"VI"``), with ``cg`` (``"fwd"``,
        ``"aft"`` or a fraction of the MAC) and ``hold`` (``"mach"`` or ``"vc"``).
    altitude_ft, mach, vc_kts, gamma_deg : float, optional
        An explicit condition (ft, Mach or calibrated airspeed in kt, flight-path angle in
        deg), with the model's stock mass properties.
    fcs : {"on", "off"}, optional
        Default the aircraft's own.
    with_states : tuple of str
        Extra states (``("altitude",)``).
    root : path, optional
        Another JSBSim root.
    extra_functions : tuple
        XML functions added to the runtime copy (stability-map increments).
    dt_s : float, optional
        The step of the session's flights, s (default JSBSim's 1/120 s).
    steady : jsblin.steady.SteadyFlight, optional
        The kind of steady flight (a turn, a glide, sideslip, an engine out); default
        wings-level flight.

    Raises
    ------
    UsageError
        A named condition combined with explicit values, ``cg`` or ``hold`` without a
        condition, or no condition at all (the parameters are named in ``parameter``).
    UnknownNameError
        An unknown aircraft or condition.
    """
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    explicit = [name for name, value in (("altitude_ft", altitude_ft), ("mach", mach), ("vc_kts", vc_kts),
                                         ("gamma_deg", gamma_deg)) if value is not None]
    if condition is not None and explicit:
        raise UsageError(f"condition cannot be combined with {', '.join(explicit)}: give a named condition or "
                         "explicit values, not both", parameter=("condition", *explicit))
    if condition is None and cg is not None:
        raise UsageError("cg needs condition (explicit values fly the stock mass properties)",
                         parameter=("cg", "condition"))
    if condition is None and hold != "mach":
        raise UsageError("hold needs condition (with explicit values, give mach or vc_kts)",
                         parameter=("hold", "condition", "mach", "vc_kts"))
    config, jsbsim_root = resolve_config(aircraft, root)
    if condition is not None:
        cond = named_condition(config, condition, cg=None if cg is None else str(cg), hold=hold)
    else:
        if altitude_ft is None and mach is None and vc_kts is None:
            known = config.condition_ids()
            hint = f" or condition ID ({', '.join(known)})" if known else ""
            raise UsageError(f"no flight condition: give altitude_ft H (mach M | vc_kts V){hint}",
                             parameter=("altitude_ft", "mach", "vc_kts", "condition"))
        cond = explicit_condition(config.name, altitude_ft=altitude_ft, mach=mach, vc_kt=vc_kts, gamma_deg=gamma_deg)
    if steady is not None:
        cond = cond.with_steady(steady)
    kwargs: dict[str, Any] = {"with_states": tuple(with_states)}
    if dt_s is not None:
        kwargs["dt_s"] = dt_s
    return Session(config, jsbsim_root, cond, fcs or config.default_fcs, extra_functions, **kwargs)


def _steady(steady_flight: dict):
    """The :class:`~jsblin.steady.SteadyFlight` of the keywords (``bank_deg``, ``glide``, ...),
    or None for wings-level flight; a one-line error for a keyword it does not take."""
    if not steady_flight:
        return None
    from jsblin.steady import steady_flight as build

    allowed = [p.name for p in inspect.signature(build).parameters.values() if p.kind is p.KEYWORD_ONLY]
    unknown = sorted(set(steady_flight) - set(allowed))
    if unknown:
        raise UsageError(f"unknown steady-flight parameter {unknown[0]!r}; steady flight takes: {', '.join(allowed)}",
                         parameter=(unknown[0],))
    return build(**steady_flight)


def _trim_in(session, strict: bool):
    from jsblin.trim import trim as trim_session

    return trim_session(session, strict=strict)


def _session_args(aircraft, condition, cg, hold, altitude_ft, mach, vc_kts, gamma_deg, fcs, with_states, root,
                  steady_flight):
    # gamma_deg = 0 is level flight, what a named condition flies too: not a conflict.
    return open_session(aircraft, condition=condition, cg=cg, hold=hold, altitude_ft=altitude_ft, mach=mach,
                        vc_kts=vc_kts, gamma_deg=None if condition is not None and gamma_deg == 0.0 else gamma_deg,
                        fcs=fcs, with_states=with_states, root=root, steady=_steady(steady_flight))


def trim(aircraft, *, condition: str | None = None, cg: str | float | None = None, altitude_ft: float | None = None,
         mach: float | None = None, vc_kts: float | None = None, gamma_deg: float = 0.0, fcs: str | None = None,
         with_states=(), root=None, hold: str = "mach", strict: bool = False, **steady_flight):
    """Trim ``aircraft`` at a flight condition (``jsblin trim``).

    ``aircraft`` may also be a loaded :class:`~jsblin.session.Session`, which is trimmed at
    its own condition (:func:`jsblin.trim.trim`; the condition keywords must then be
    left out).

    Parameters
    ----------
    aircraft : str or Session
    condition, cg, altitude_ft, mach, vc_kts, gamma_deg, fcs, with_states, root, hold
        As :func:`open_session` (``gamma_deg`` in deg, 0 for level flight).
    strict : bool
        Fail instead of trimming the steady descent at the thrust limit.
    **steady_flight
        The kind of steady flight, as :func:`jsblin.steady.steady_flight` takes it
        (``bank_deg``, ``turn_rate_deg_s``, ``load_factor``, ``sideslip_deg``, ``glide``,
        ``engine_out``); default wings-level flight.

    Returns
    -------
    jsblin.trim.TrimPoint
        ``print()`` shows the table ``jsblin trim`` prints; a notebook renders it as HTML.
    """
    if not isinstance(aircraft, str):
        given = [k for k, v in (("condition", condition), ("cg", cg), ("altitude_ft", altitude_ft), ("mach", mach),
                                ("vc_kts", vc_kts), ("fcs", fcs), ("root", root)) if v is not None]
        if given or with_states or gamma_deg != 0.0 or steady_flight:
            raise UsageError(f"a session is trimmed at its own condition; got {', '.join(given) or 'condition keywords'}",
                             parameter=tuple(given))
        return _trim_in(aircraft, strict)
    session = _session_args(aircraft, condition, cg, hold, altitude_ft, mach, vc_kts, gamma_deg, fcs, with_states,
                            root, steady_flight)
    return _trim_in(session, strict)


def trim_and_linearize(aircraft: str, *, condition: str | None = None, cg: str | float | None = None,
                       altitude_ft: float | None = None, mach: float | None = None, vc_kts: float | None = None,
                       gamma_deg: float = 0.0, fcs: str | None = None, points: int = 5, with_states=(),
                       root=None, hold: str = "mach", strict: bool = False, axes: str = "body",
                       steps: str = "adaptive", step_scale: float = 1.0, outputs=None, nz_at_m=None,
                       **steady_flight):
    """Trim ``aircraft`` and linearize it there (``jsblin trim-and-linearize``).

    Parameters
    ----------
    aircraft : str
    condition, cg, altitude_ft, mach, vc_kts, gamma_deg, fcs, with_states, root, hold, strict
        As :func:`trim`.
    points : {3, 5, 7}
        The Lagrange formula.
    axes, steps, step_scale, outputs, nz_at_m
        As :func:`jsblin.linearize.linearize`.
    **steady_flight
        As :func:`trim`.

    Returns
    -------
    LinearModel
        With its trim in ``model.trim``; ``print(model)`` shows A, B, C and D as the
        command line does, ``jsblin.modes(model)`` its modes.
    """
    from jsblin.linearize import linearize
    from jsblin.outputs import resolve_outputs
    from jsblin.perturbation import check_step_scale

    check_step_scale(step_scale)  # before the trim, which takes seconds
    session = _session_args(aircraft, condition, cg, hold, altitude_ft, mach, vc_kts, gamma_deg, fcs, with_states,
                            root, steady_flight)
    resolve_outputs(session.states, outputs, nz_at_m)
    tp = _trim_in(session, strict)
    return linearize(session, tp, points=points, step_scale=step_scale, axes=axes, steps=steps, outputs=outputs,
                     nz_at_m=nz_at_m)


def validate(aircraft: str, *, condition: str | None = None, cg: str | float | None = None,
             altitude_ft: float | None = None, mach: float | None = None, vc_kts: float | None = None,
             gamma_deg: float = 0.0, fcs: str | None = None, points: int = 5, with_states=(), root=None,
             hold: str = "mach", strict: bool = False, steps: str = "adaptive", duration_s: float | None = None,
             **steady_flight):
    """Trim, linearize and validate ``aircraft`` against JSBSim (``jsblin validate``).

    Parameters
    ----------
    aircraft : str
    condition, cg, altitude_ft, mach, vc_kts, gamma_deg, fcs, points, with_states, root, hold, strict, steps
        As :func:`trim_and_linearize`.
    duration_s : float, optional
        Length of every run, s (default :data:`jsblin.validate.DURATION_S`).

    Returns
    -------
    jsblin.validate.Validation
        ``print()`` shows the table ``jsblin validate`` prints.
    """
    import importlib

    from jsblin.linearize import linearize

    module = importlib.import_module("jsblin.validate")  # the package's name `validate` is this function
    duration = module.DURATION_S if duration_s is None else duration_s
    session = _session_args(aircraft, condition, cg, hold, altitude_ft, mach, vc_kts, gamma_deg, fcs, with_states,
                            root, steady_flight)
    tp = _trim_in(session, strict)
    model = linearize(session, tp, points=points, steps=steps)
    flight, flight_tp, step = module.validation_session(session, tp, model, duration_s=duration, strict=strict)
    return module.validate(flight, flight_tp, model, duration_s=duration, step=step)
