"""Sweeps: session reuse, point lists and grids, executors, resume, failures.

The reference for every matrix here is an independent computation: a freshly loaded
:class:`~jsblin.session.Session` trimmed and linearized in this process, or the same
sweep run by another executor. Nothing is compared with numbers copied from our own
output.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

from jsblin.aircraft import named_condition, resolve_config
from jsblin.errors import UsageError
from jsblin.linearize import linearize
from jsblin.session import Session
from jsblin.trim import trim


def _fresh(config, root, condition, fcs):
    session = Session(config, root, condition, fcs)
    return linearize(session, trim(session))


@pytest.mark.parametrize("fcs", ["off", "on"])
def test_retargeted_session_is_bit_identical_to_a_fresh_one(fcs):
    """A session retargeted through conditions I-VIII (same Table VI mass) in a shuffled
    order, with a nonlinear run in between, gives exactly the trim, A and B of a freshly
    loaded session at each condition (reference: the fresh sessions). With the FCS on
    the 737's yaw damper filters carry state, which the retarget must reset too."""
    config, root = resolve_config("737")
    ids = ["I", "II", "IV", "VI", "VIII"]
    conditions = {i: named_condition(config, i, cg="aft") for i in ids}
    fresh = {i: _fresh(config, root, conditions[i], fcs) for i in ids}
    order = ids * 2
    random.Random(7).shuffle(order)
    session = Session(config, root, conditions[order[0]], fcs)
    for k, cid in enumerate(order):
        if k:
            session.retarget(conditions[cid])
        tp = trim(session)
        model = linearize(session, tp)
        assert np.array_equal(model.A, fresh[cid].A), cid
        assert np.array_equal(model.B, fresh[cid].B), cid
        assert np.array_equal(model.x0, fresh[cid].x0), cid
        assert model.trim == fresh[cid].trim, cid
        if k == 3:
            # Time integration moves filters, engines and actuators off their trim state.
            u = np.tile(tp.u, (120, 1))
            u[:30, 2] += 2.0
            session.simulate(tp.x, u)


def test_retarget_refuses_another_mass():
    """The runtime copy holds weight, c.g. and inertias: another c.g. needs a new Session."""
    config, root = resolve_config("737")
    session = Session(config, root, named_condition(config, "VI", cg="fwd"), "off")
    with pytest.raises(UsageError, match="cg_mac"):
        session.retarget(named_condition(config, "VI", cg="aft"))
