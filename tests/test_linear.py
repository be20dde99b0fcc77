"""LinearModel: axis transforms (TM-78710's S), files, python-control.

Sources: Tables II and IV of TM-78710 (reference/tcv_b737_approach.json) for the
eigenvalue checks; rotations and the (V, alpha, beta) chain rule written out here for
the transforms.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from jsblin.errors import UsageError
from jsblin.jacobian import jacmat
from jsblin.linear import (
    BODY_STATE_UNITS,
    BODY_STATES,
    LinearModel,
    load_json,
    load_mat,
    load_npz,
    model_from_dict,
    save_json,
    save_mat,
    save_npz,
    to_axes,
    to_control,
)

from _data import REFERENCE_DIR

REF = REFERENCE_DIR
IU, IW, IQ, ITH, IV, IP, IR, IPHI, IPSI = range(9)


def _tcv():
    return json.loads((REF / "tcv_b737_approach.json").read_text())


def _tcv_model(**kw) -> LinearModel:
    ref = _tcv()
    A, B = np.array(ref["A"], dtype=float), np.array(ref["B"], dtype=float)
    fields = dict(
        aircraft="737", states=BODY_STATES, state_units=BODY_STATE_UNITS,
        inputs=tuple(ref["controls"]), input_units=tuple(ref["control_units"]),
        x0=np.array([ref["trim_states"][k] for k in ref["states"]], dtype=float),
        u0=np.array(list(ref["trim_controls"].values()), dtype=float),
        xdot0=np.array(list(ref["trim_state_derivatives"].values()), dtype=float),
        A=A, B=B, A_error=1e-3 * np.abs(A), B_error=1e-3 * np.abs(B),
        points=5, steps={"u": 0.62, "w": 0.25}, condition={"id": "approach", "alt_m": 457.2},
        trim={"converged": True, "how": "table I"}, provenance={"source": "TM-78710 Tables I-III"},
    )
    fields.update(kw)
    return LinearModel(**fields)


def _eig(a):
    return np.sort_complex(np.linalg.eigvals(a))


# ------------------------------------------------------------------- axes

def test_table_ii_eigenvalues_are_table_iv():
    """Fixture check: eig(TM-78710 Table II) has each of Table IV's roots within 0.2 % of its size (4
    printed digits)."""
    ev = _eig(_tcv_model().A)
    for row in _tcv()["eigenvalues_table_iv"]:
        target = complex(row["re"], abs(row["im"]))
        assert np.min(np.abs(ev - target)) <= 2e-3 * max(abs(target), 1e-2)


@pytest.mark.parametrize("axes", ["stability", "wind"])
def test_eigenvalues_invariant(axes):
    """S^-1 A S of TM-78710 Table II's body-axis model has A's eigenvalues within 1e-12 (similarity
    invariance)."""
    m = _tcv_model()
    d = to_axes(m, axes)
    np.testing.assert_allclose(_eig(d.A), _eig(m.A), atol=1e-12)
    assert d.axes == axes


def test_stability_axes_of_a_known_rotation():
    """A body model built by hand as R A_s R^T from a random stability-axis A_s (alpha0 0.2 rad) comes back
    as A_s and B_s within 1e-13, with u_s0 = V_T."""
    rng = np.random.default_rng(7)
    alpha0 = 0.2
    c, s = math.cos(alpha0), math.sin(alpha0)
    R = np.eye(9)  # x_b = R x_s: (u, w) and (p, r) rotated by alpha0 about y
    R[np.ix_([IU, IW], [IU, IW])] = [[c, -s], [s, c]]
    R[np.ix_([IP, IR], [IP, IR])] = [[c, -s], [s, c]]
    A_s = rng.normal(size=(9, 9))
    B_s = rng.normal(size=(9, 3))
    vt = 150.0
    x0 = np.zeros(9)
    x0[IU], x0[IW], x0[ITH] = vt * c, vt * s, 0.05
    m = LinearModel("t", BODY_STATES, BODY_STATE_UNITS, ("a", "b", "c"), ("deg",) * 3, x0, np.zeros(3),
                    np.zeros(9), R @ A_s @ R.T, R @ B_s, np.zeros((9, 9)), np.zeros((9, 3)))
    d = to_axes(m, "stability")
    np.testing.assert_allclose(d.A, A_s, atol=1e-13)
    np.testing.assert_allclose(d.B, B_s, atol=1e-13)
    assert d.states == ("u_s", "w_s", "q", "theta", "v", "p_s", "r_s", "phi", "psi")
    assert d.x0[IU] == pytest.approx(vt, rel=1e-15) and d.x0[IW] == 0.0 and d.x0[ITH] == 0.05


def test_stability_axes_entries_by_formula():
    """Stability-axis entries of TM-78710 Table II's model equal the hand rotation formulas (X_u = c^2 X_u
    + cs (X_w + Z_u) + s^2 Z_w, ...) within rel 1e-12, w_dot/q within 1 % of V_T = 63.1 m/s."""
    m = _tcv_model()
    A = m.A
    al = math.atan2(m.x0[IW], m.x0[IU])
    c, s = math.cos(al), math.sin(al)
    d = to_axes(m, "stability").A
    assert d[IU, IU] == pytest.approx(c * c * A[IU, IU] + c * s * (A[IU, IW] + A[IW, IU]) + s * s * A[IW, IW],
                                      rel=1e-12)
    assert d[IW, IQ] == pytest.approx(-s * A[IU, IQ] + c * A[IW, IQ], rel=1e-12)
    assert d[IV, IP] == pytest.approx(c * A[IV, IP] + s * A[IV, IR], rel=1e-12)   # Y_p_s
    assert d[IP, IV] == pytest.approx(c * A[IP, IV] + s * A[IR, IV], rel=1e-12)   # L_v_s
    # With Table II's alpha0 = 2.6 deg the stability-axis w_dot/q is about u_s0 = V_T.
    assert d[IW, IQ] == pytest.approx(63.1, rel=1e-2)


def _wind_system():
    """A nonlinear body-axis system with an exact equilibrium at X0 (f(X0, U0) = 0)."""
    rng = np.random.default_rng(3)
    M = rng.normal(scale=0.5, size=(9, 9))
    N = rng.normal(scale=0.5, size=(9, 2))
    Q = rng.normal(scale=0.01, size=(9, 9))
    x0 = np.array([120.0, 9.0, 0.0, 0.07, -4.0, 0.0, 0.0, 0.1, 0.3])
    u0 = np.array([1.0, -2.0])

    def f(x, u):
        dx, du = x - x0, u - u0
        return M @ dx + N @ du + Q @ (dx * dx) + 0.01 * np.sin(dx).sum() * du[0]

    return f, x0, u0, M, N


def _body_from_wind(xd):
    vt, al, be = xd[IU], xd[IW], xd[IV]
    xb = xd.copy()
    xb[IU] = vt * math.cos(al) * math.cos(be)
    xb[IW] = vt * math.sin(al) * math.cos(be)
    xb[IV] = vt * math.sin(be)
    return xb


def _wind_rates(xb, xb_dot):
    """V_dot, alpha_dot, beta_dot from body velocities and accelerations (chain rule)."""
    u, w, v = xb[IU], xb[IW], xb[IV]
    ud, wd, vd = xb_dot[IU], xb_dot[IW], xb_dot[IV]
    vt = math.sqrt(u * u + v * v + w * w)
    vt_dot = (u * ud + v * vd + w * wd) / vt
    out = xb_dot.copy()
    out[IU] = vt_dot
    out[IW] = (u * wd - w * ud) / (u * u + w * w)
    out[IV] = (vd * vt - v * vt_dot) / (vt * math.sqrt(u * u + w * w))
    return out


def test_wind_form_is_the_jacobian_in_v_alpha_beta():
    """At an equilibrium the wind form S^-1 A S, S^-1 B equals the Jacobian of the system rewritten in (V,
    alpha, beta), differentiated independently by JACMAT's 7-point formula, within rel 1e-7 and abs
    1e-9."""
    f, x0, u0, M, N = _wind_system()
    m = LinearModel("t", BODY_STATES, BODY_STATE_UNITS, ("e", "t"), ("deg", "N"), x0, u0, np.zeros(9),
                    M, N, np.zeros((9, 9)), np.zeros((9, 2)))
    d = to_axes(m, "wind")
    vt = math.sqrt(x0[IU] ** 2 + x0[IW] ** 2 + x0[IV] ** 2)
    assert d.x0[IU] == pytest.approx(vt) and d.x0[IW] == pytest.approx(math.atan2(x0[IW], x0[IU]))
    assert d.x0[IV] == pytest.approx(math.asin(x0[IV] / vt))
    np.testing.assert_allclose(_body_from_wind(d.x0), x0, rtol=1e-14, atol=1e-13)

    def fd(xd):
        xb = _body_from_wind(xd)
        return _wind_rates(xb, f(xb, u0))

    def fdu(u):
        return _wind_rates(x0, f(x0, u))

    h = np.full(9, 1e-3)
    h[IU] = 0.1
    A_num = jacmat(fd, d.x0, h, 7)
    B_num = jacmat(fdu, u0, np.full(2, 1e-3), 7)
    np.testing.assert_allclose(d.A, A_num, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(d.B, B_num, rtol=1e-7, atol=1e-9)
    assert d.states == ("vt", "alpha", "q", "theta", "beta", "p", "r", "phi", "psi")
    assert d.state_units[IU] == "m/s" and d.state_units[IW] == "rad" and d.state_units[IV] == "rad"


@pytest.mark.parametrize("axes", ["stability", "wind"])
def test_error_propagation_is_conservative(axes):
    """For 200 random dA, dB within the body-axis error estimates |S^-1 dA S| and |S^-1 dB| stay within the
    transformed estimates (rel 1e-12): the bound |S^-1| |A_error| |S| holds."""
    m = _tcv_model()
    d = to_axes(m, axes)
    S = np.asarray(d.provenance["axes_transform"]["S"])
    S_inv = np.linalg.inv(S)
    rng = np.random.default_rng(11)
    for _ in range(200):
        dA = m.A_error * rng.choice([-1.0, 1.0], size=m.A.shape) * rng.uniform(0, 1, size=m.A.shape)
        dB = m.B_error * rng.choice([-1.0, 1.0], size=m.B.shape)
        assert np.all(np.abs(S_inv @ dA @ S) <= d.A_error * (1 + 1e-12) + 1e-300)
        assert np.all(np.abs(S_inv @ dB) <= d.B_error * (1 + 1e-12) + 1e-300)
    assert np.all(d.A_error >= 0.0)


@pytest.mark.parametrize("axes", ["stability", "wind"])
def test_back_to_body_and_across(axes):
    """body -> axes -> body recovers TM-78710 Table II's model within rel 1e-12 (x0 bit for bit), and
    stability <-> wind equals going through body within rel 1e-11."""
    m = _tcv_model()
    d = to_axes(m, axes)
    b = to_axes(d, "body")
    np.testing.assert_allclose(b.A, m.A, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b.B, m.B, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(b.x0, m.x0)
    assert b.states == m.states and b.axes == "body" and "axes_transform" not in b.provenance
    other = "wind" if axes == "stability" else "stability"
    np.testing.assert_allclose(to_axes(d, other).A, to_axes(m, other).A, rtol=1e-11, atol=1e-12)
    assert m.to_axes(axes).states == d.states  # the method is the function


def test_unknown_axes():
    """An unknown axes name is a UsageError listing body, stability, wind and the name given (errors.py's
    rule)."""
    with pytest.raises(UsageError, match="body, stability, wind.*'earth'"):
        to_axes(_tcv_model(), "earth")


def test_missing_states_for_transform():
    """A model without u, w cannot be rotated: a UsageError naming 'u' (errors.py's rule)."""
    m = LinearModel("t", ("x",), ("m",), (), (), np.zeros(1), np.zeros(0), np.zeros(1), np.zeros((1, 1)),
                    np.zeros((1, 0)), np.zeros((1, 1)), np.zeros((1, 0)))
    with pytest.raises(UsageError, match="'u'"):
        to_axes(m, "stability")


# ------------------------------------------------------------------ files

def _assert_same_bits(a: LinearModel, b: LinearModel):
    for key in ("x0", "u0", "xdot0", "A", "B", "A_error", "B_error"):
        x, y = np.asarray(getattr(a, key)), np.asarray(getattr(b, key))
        assert x.shape == y.shape, key
        assert x.dtype == y.dtype == np.float64, key
        assert x.tobytes() == y.tobytes(), key
    for key in ("aircraft", "states", "state_units", "inputs", "input_units", "axes", "points",
                "steps", "condition", "trim", "provenance"):
        assert getattr(a, key) == getattr(b, key), key


_SAVERS = {"json": (save_json, load_json), "npz": (save_npz, load_npz), "mat": (save_mat, load_mat)}


@pytest.mark.parametrize("fmt", ["json", "npz", "mat"])
def test_round_trip_awkward_values(tmp_path, fmt):
    """1/3, a subnormal, -0.0, 1e300 and Table II itself come back bit for bit."""
    m = _tcv_model()
    A = m.A.copy()
    A[0, 0], A[0, 1], A[0, 2], A[0, 3], A[1, 0] = 1 / 3, 5e-324, -0.0, 1e300, -math.pi
    m = _tcv_model(A=A, provenance={"source": "x", "nested": {"k": [1, 2.5, None], "flag": True}})
    save, load = _SAVERS[fmt]
    path = tmp_path / f"linear_model.{fmt}"
    assert save(m, path) == path
    back = load(path)
    _assert_same_bits(m, back)
    assert math.copysign(1.0, back.A[0, 2]) == -1.0
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no temporary left


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_round_trip_random_models(tmp_path, data):
    """Random shapes (n 1..9, m 0..7) and finite floats round-trip bit for bit through JSON, NPZ and MAT
    (hypothesis; DESIGN.md's file formats)."""
    n = data.draw(st.integers(1, 9))
    m_in = data.draw(st.integers(0, 7))
    fl = st.floats(allow_nan=False, allow_infinity=False, width=64)

    def arr(shape):
        return data.draw(arrays(np.float64, shape, elements=fl))

    model = LinearModel(
        aircraft=data.draw(st.text(min_size=1, max_size=8, alphabet="abc737-_")),
        states=tuple(f"s{i}" for i in range(n)), state_units=("m/s",) * n,
        inputs=tuple(f"in{i}" for i in range(m_in)), input_units=("deg",) * m_in,
        x0=arr((n,)), u0=arr((m_in,)), xdot0=arr((n,)), A=arr((n, n)), B=arr((n, m_in)),
        A_error=np.abs(arr((n, n))), B_error=np.abs(arr((n, m_in))),
        axes="body", points=data.draw(st.sampled_from([3, 5, 7])),
        steps={f"s{i}": data.draw(st.floats(1e-9, 1e3)) for i in range(n)},
    )
    for fmt, (save, load) in _SAVERS.items():
        path = tmp_path / f"m.{fmt}"
        save(model, path)
        _assert_same_bits(model, load(path))


def test_json_schema_and_extra(tmp_path):
    """The JSON holds DESIGN.md's linear_model.json keys, the extra ones and Table II's A[w,q] = 63.01435
    exactly; an extra key may not shadow a model key and to_dict round-trips bit for bit."""
    m = _tcv_model()
    path = save_json(m, tmp_path / "linear_model.json", extra={"modes": [{"name": "phugoid"}]})
    doc = json.loads(path.read_text())
    for key in ("aircraft", "condition", "trim", "states", "state_units", "inputs", "input_units",
                "x0", "u0", "xdot0", "A", "B", "A_error", "B_error", "axes", "jacobian", "provenance"):
        assert key in doc, key
    assert doc["jacobian"] == {"points": 5, "steps": {"u": 0.62, "w": 0.25}}
    assert doc["modes"] == [{"name": "phugoid"}]
    assert doc["A"][1][2] == 63.01435
    with pytest.raises(UsageError, match="A"):
        m.to_dict(extra={"A": 1})
    _assert_same_bits(m, model_from_dict(m.to_dict()))


def test_json_nan_is_null(tmp_path):
    """Strict JSON (RFC 8259 has no NaN): a NaN error estimate is written as null and read back as NaN."""
    err = np.zeros((9, 9))
    err[2, 3] = math.nan
    path = save_json(_tcv_model(A_error=err), tmp_path / "m.json")
    text = path.read_text()
    assert "NaN" not in text and "null" in text
    assert math.isnan(load_json(path).A_error[2, 3])


def test_numpy_scalars_in_dicts(tmp_path):
    """numpy scalars in condition, trim and provenance are written as plain JSON numbers and read back
    equal exactly."""
    m = _tcv_model(condition={"alt_m": np.float64(457.2), "n": np.int64(3), "ok": np.bool_(True)})
    back = load_json(save_json(m, tmp_path / "m.json"))
    assert back.condition == {"alt_m": 457.2, "n": 3, "ok": True}


def test_failed_write_leaves_nothing(tmp_path):
    """An unserialisable extra raises and the directory is exactly empty afterwards (DESIGN.md: no
    half-written file)."""
    with pytest.raises(TypeError):
        save_json(_tcv_model(), tmp_path / "m.json", extra={"bad": object()})
    assert list(tmp_path.iterdir()) == []


def test_loading_a_foreign_file_names_file_and_key(tmp_path):
    """JSON, NPZ and MAT files that are not jsblin models are UsageErrors naming the file and the missing
    or misshapen key (errors.py's rule, exact words)."""
    p = tmp_path / "other.json"
    p.write_text('{"hello": 1}')
    with pytest.raises(UsageError, match=r"other\.json.*'aircraft'"):
        load_json(p)
    doc = _tcv_model().to_dict()
    del doc["B"]
    p.write_text(json.dumps(doc))
    with pytest.raises(UsageError, match=r"other\.json.*'B'"):
        load_json(p)
    doc = _tcv_model().to_dict()
    doc["A"] = doc["A"][:3]
    p.write_text(json.dumps(doc))
    with pytest.raises(UsageError, match="'A' must have shape"):
        load_json(p)
    q = tmp_path / "x.npz"
    np.savez(q, A=np.zeros((2, 2)))
    with pytest.raises(UsageError, match=r"x\.npz.*missing key 'B'"):
        load_npz(q)
    import scipy.io

    r = tmp_path / "x.mat"
    scipy.io.savemat(r, {"A": np.zeros((2, 2))})
    with pytest.raises(UsageError, match=r"x\.mat.*missing key 'B'"):
        load_mat(r)
    t = tmp_path / "text.json"
    t.write_text("not json")
    for loader in (load_json, load_npz, load_mat):
        with pytest.raises(UsageError, match="text.json"):
            loader(t)


# -------------------------------------------------------------- to_control

def test_to_control_names_and_matrices():
    """to_control gives python-control's StateSpace with the model's A and B bit for bit, C = I, D = 0,
    named signals and poles equal to eig(A) within 1e-12."""
    m = _tcv_model()
    sys_ = to_control(m)
    assert list(sys_.input_labels) == list(m.inputs)
    assert list(sys_.output_labels) == list(m.states)
    assert list(sys_.state_labels) == list(m.states)
    np.testing.assert_array_equal(sys_.A, m.A)
    np.testing.assert_array_equal(sys_.B, m.B)
    np.testing.assert_array_equal(sys_.C, np.eye(9))
    np.testing.assert_array_equal(sys_.D, np.zeros((9, 7)))
    np.testing.assert_allclose(np.sort_complex(sys_.poles()), _eig(m.A), atol=1e-12)
    w = m.to_axes("wind").to_control()
    assert list(w.state_labels)[:2] == ["vt", "alpha"]


def test_import_is_light():
    """Importing jsblin.linear imports neither python-control nor scipy.io (DESIGN.md's import rule,
    exact)."""
    code = "import sys, jsblin.linear; print('control' in sys.modules, 'scipy.io' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
