"""JSBSim's FGLinearization models in jsblin (issue 15 item 5): a round trip of a real
FGLinearization model of the 737 (condition VI, bare airframe), its modes against jsblin's own
linearization with the altitude state, and ``jsblin modes --matrix`` on FGLinearization's names."""

import json

import numpy as np
import pytest

import jsblin
from jsblin.errors import UsageError
from jsblin.fglinearization import FGL_STATES, to_fglinearization


@pytest.fixture(scope="module")
def fgl(trimmed, plain_fdm):
    """FGLinearization of the 737 at jsblin's trim of condition VI (JSBSim's own trim from it)."""
    import jsbsim

    from jsblin.session import _quiet_fds

    session, tp = trimmed("737", condition="VI", fcs="off")
    fdm = plain_fdm(session.runtime)
    for name, value in tp.properties.items():
        fdm[name] = value
    fdm["ic/terrain-elevation-ft"] = fdm["ic/h-sl-ft"] - 5000.0
    for i in range(session.n_engines):
        fdm[f"propulsion/engine[{i}]/set-running"] = 1
    fdm.run_ic()
    with _quiet_fds():
        fdm.do_trim(1)
    return jsbsim.FGLinearization(fdm)


def test_round_trip(fgl):
    """from_fglinearization then to_fglinearization gives FGLinearization's names, units and
    matrices back (rel 1e-13; the left-out Latitude and Longitude come back as zeros)."""
    model = jsblin.LinearModel.from_fglinearization(fgl, aircraft="737")
    assert model.states == ("vt", "alpha", "q", "theta", "beta", "p", "r", "phi", "psi", "h")
    assert model.state_units[0] == "m/s" and model.state_units[-1] == "m"
    assert model.inputs == ("throttle", "aileron", "elevator", "rudder")
    back = to_fglinearization(model)
    assert back["x_names"] == list(fgl.x_names) and back["x_units"] == list(fgl.x_units)
    assert back["u_names"] == list(fgl.u_names)
    keep = [k for k, n in enumerate(fgl.x_names) if FGL_STATES[n][1] is not None]
    for key, ref in (("A", fgl.system_matrix), ("B", fgl.input_matrix), ("C", fgl.output_matrix)):
        ref = np.asarray(ref, dtype=float)
        got = back[key]
        rows = np.ix_(keep, keep) if key in ("A", "C") else (keep, slice(None))
        assert np.allclose(got[rows], ref[rows], rtol=1e-13, atol=1e-300), key
    assert np.allclose(back["x0"][keep], np.asarray(fgl.x0)[keep], rtol=1e-13)
    dropped = [k for k in range(len(keep) + 2) if k not in keep]
    assert np.all(back["A"][:, dropped] == 0.0)


def test_modes_agree_with_jsblin(fgl):
    """The FGLinearization model, converted and taken to body axes, has jsblin's modes (10 states
    with h): short period, Dutch roll and roll within 0.1 %, phugoid within 1 %."""
    from jsblin.api import open_session
    from jsblin.linearize import linearize
    from jsblin.trim import trim

    theirs = jsblin.modes(jsblin.LinearModel.from_fglinearization(fgl).to_axes("body"))
    session = open_session("737", condition="VI", fcs="off", with_states=("altitude",))
    ours = jsblin.modes(linearize(session, trim(session)))
    for name, tol in (("short_period", 1e-3), ("dutch_roll", 1e-3), ("roll", 1e-3), ("phugoid", 1e-2)):
        a, b = theirs.get(name).eigenvalues[0], ours.get(name).eigenvalues[0]
        assert abs(a - b) < tol * abs(b), (name, a, b)


def test_modes_matrix_takes_fglinearization_names(fgl, tmp_path, run_cli):
    """``jsblin modes --matrix`` on FGLinearization's 12 states (A and x0 as it gives them) names
    the modes (it rejected 'Latitude' before issue 15); a wrong unit is a one-line error."""
    path = tmp_path / "fgl.json"
    path.write_text(json.dumps({"states": list(fgl.x_names), "A": np.asarray(fgl.system_matrix).tolist(),
                                "x0": list(fgl.x0)}))
    status, out, err = run_cli(["modes", "--matrix", path, "--json"])
    assert status == 0, err
    names = [m["name"] for m in json.loads(out)["modes"]]
    assert {"short_period", "phugoid", "dutch_roll", "roll", "spiral", "height"} <= set(names)
    assert "Latitude, Longitude" in err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"states": list(fgl.x_names), "A": np.asarray(fgl.system_matrix).tolist(),
                               "state_units": ["m/s"] + list(fgl.x_units)[1:]}))
    status, out, err = run_cli(["modes", "--matrix", bad])
    assert status == 2 and "Vt is in ft/s; got 'm/s'" in err and len(err.strip().splitlines()) == 1


def test_foreign_names_are_refused():
    """A model whose inputs are not FGLinearization's four commands is refused in one line."""
    with pytest.raises(UsageError, match="not an input of FGLinearization"):
        jsblin.LinearModel.from_fglinearization({"system_matrix": np.eye(3), "input_matrix": np.zeros((3, 1)),
                                                 "x_names": ["Vt", "Alpha", "Beta"], "u_names": ["Flaps"]})
