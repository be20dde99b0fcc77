"""Longitudinal and lateral blocks (issue 15 item 2): their eigenvalues are the full model's
modes of that axis (737 condition VI, bare airframe: a symmetric trim, so the coupling is tiny)."""

import numpy as np
import pytest

import jsblin
from jsblin.linearize import linearize


@pytest.fixture(scope="module")
def model(trimmed):
    session, tp = trimmed("737", condition="VI", fcs="off")
    return linearize(session, tp)


def _nearest(lam, roots):
    return float(np.min(np.abs(np.asarray(roots) - lam)))


def test_blocks_have_their_axis(model):
    """States, inputs and outputs of each block (exact names)."""
    lon, lat = model.longitudinal(), model.lateral()
    assert lon.states == ("u", "w", "q", "theta") and lat.states == ("v", "p", "r", "phi", "psi")
    assert lon.inputs == ("thrust", "elevator", "speedbrake") and lat.inputs == ("aileron", "rudder")
    assert lon.outputs == ("u", "w", "q", "theta", "alpha", "gamma", "vt", "nz", "h_dot")
    assert lat.outputs == ("v", "p", "r", "phi", "psi", "beta", "ny")
    assert lon.C.shape == (9, 4) and lat.D.shape == (7, 2)


def test_block_eigenvalues_are_the_full_models_modes(model):
    """Every eigenvalue of a block is within 1e-6 + 1e-4 |lambda| of the full model's mode of the
    same name (the names from jsblin.modes on each)."""
    full = jsblin.modes(model)
    for block, names in ((model.longitudinal(), ("short_period", "phugoid")),
                         (model.lateral(), ("dutch_roll", "roll", "spiral", "heading"))):
        table = jsblin.modes(block)
        assert set(names) <= set(table.names())
        for name in names:
            for lam in table.get(name).eigenvalues:
                ref = full.get(name).eigenvalues
                assert _nearest(lam, ref) < 1e-6 + 1e-4 * abs(lam), (name, lam, ref)


def test_engine_states_join_the_longitudinal_block(jsblin_cache):
    """With the engines' N2 as states (737 condition VI, --with engines), the longitudinal block
    keeps them and its eigenvalues include both spool roots of the full model (rel 1e-6)."""
    from jsblin.api import open_session
    from jsblin.trim import trim

    session = open_session("737", condition="VI", fcs="off", with_states=("engines",))
    full = linearize(session, trim(session))
    lon = full.longitudinal()
    assert lon.states == ("u", "w", "q", "theta", "engine0_n2", "engine1_n2")
    spools = [m.eigenvalues[0] for m in jsblin.modes(full) if m.name.endswith("_spool")]
    assert len(spools) == 2
    roots = np.linalg.eigvals(lon.A)
    for lam in spools:
        assert _nearest(lam, roots) < 1e-6 * abs(lam)
