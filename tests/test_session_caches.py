"""What a Session keeps between evaluations: property nodes by name, the Earth's radii by altitude.

Both must follow a change of altitude or speed (a retarget to another condition): the
references are JSBSim's own property access (``fdm[name]``) and the WGS84 radius of
curvature computed here from JSBSim's axes.
"""

from __future__ import annotations

import numpy as np
import pytest

from jsblin.aircraft import named_condition, resolve_config
from jsblin.session import Session
from jsblin.trim import trim
from jsblin.units import M_PER_FT

# FGInertial's WGS84 semi-major and semi-minor axes, ft.
_A_FT, _B_FT = 20925646.32546, 20855486.5951


@pytest.fixture(scope="module")
def session_and_conditions(jsblin_cache):
    config, root = resolve_config("737")
    conditions = {i: named_condition(config, i) for i in ("VI", "II")}
    return Session(config, root, conditions["VI"], "off"), conditions


def test_cached_nodes_read_and_write_the_live_values(session_and_conditions):
    """After a retarget to another altitude and Mach number, the session's cached property
    nodes read exactly what JSBSim's own ``fdm[name]`` reads (the altitude: the new
    condition's, to rounding of the ft conversion), and a write through them is what JSBSim
    then holds (exact equality)."""
    session, conditions = session_and_conditions
    names = ("ic/h-sl-ft", "velocities/vt-fps", "aero/alpha-rad", "fcs/elevator-cmd-norm")
    trim(session)
    before = {n: session.get_property(n) for n in names}  # the nodes are cached from here
    session.retarget(conditions["II"])
    trim(session)
    fdm = session.fdm
    for n in names:
        assert session.get_property(n) == fdm[n], n
    assert session.get_property("ic/h-sl-ft") == pytest.approx(conditions["II"].altitude_m / M_PER_FT, rel=1e-12)
    assert session.get_property("ic/h-sl-ft") != before["ic/h-sl-ft"]
    assert session.get_property("velocities/vt-fps") != before["velocities/vt-fps"]
    session.set_property("fcs/elevator-cmd-norm", 0.125)
    assert fdm["fcs/elevator-cmd-norm"] == 0.125
    session.retarget(conditions["VI"])


def test_horizon_rates_follow_altitude_and_speed(session_and_conditions):
    """Level flight north at the equator turns with the horizon at q = -V / (R_m + h), R_m =
    a (1 - e^2) the WGS84 meridian radius there (computed here from JSBSim's axes): at two
    altitudes (a retarget between them) and two speeds, within 1e-12 relative."""
    session, conditions = session_and_conditions
    e2 = 1.0 - (_B_FT / _A_FT) ** 2
    r_m = _A_FT * M_PER_FT * (1.0 - e2)
    try:
        for cid in ("VI", "II", "VI"):
            session.retarget(conditions[cid])
            h = conditions[cid].altitude_m
            for v in (150.0, 232.3):
                x = np.array([v, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
                p, q, r = session.horizon_rates_rad_s(x)
                assert q == pytest.approx(-v / (r_m + h), rel=1e-12), (cid, v)
                assert p == 0.0 and r == 0.0
                assert session.level_horizon_rates_rad_s(v, 0.0, 0.0, 0.0) == (p, q, r)
    finally:
        session.retarget(conditions["VI"])
