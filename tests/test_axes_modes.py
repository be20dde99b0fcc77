"""Mode naming is the same in body, stability and wind axes.

Source: TM-78710's similarity transform (A_D = S^-1 A S) leaves the eigenvalues
unchanged, so the named modes of the transformed model must be the body model's, root
for root. Checked on Table II's A matrix (tests/data/reference/tcv_b737_approach.json) with
Table I's trim state.
"""

import json

import numpy as np
import pytest

from jsblin.linear import BODY_STATE_UNITS, BODY_STATES, LinearModel, to_axes
from jsblin.modes import modes

from _data import REFERENCE_DIR

REF = REFERENCE_DIR / "tcv_b737_approach.json"


def _table_ii_model() -> LinearModel:
    doc = json.loads(REF.read_text())
    x0 = np.array([doc["trim_states"][k] for k in doc["states"]])
    A, B = np.array(doc["A"]), np.array(doc["B"])
    return LinearModel(aircraft="tcv", states=BODY_STATES, state_units=BODY_STATE_UNITS,
                       inputs=tuple(doc["controls"]), input_units=tuple(doc["control_units"]),
                       x0=x0, u0=np.zeros(B.shape[1]), xdot0=np.zeros(9), A=A, B=B,
                       A_error=np.zeros_like(A), B_error=np.zeros_like(B))


@pytest.mark.parametrize("axes", ["stability", "wind"])
def test_modes_named_alike_in_every_axes(axes):
    """TM-78710 Table II's model in each axes keeps every mode's name and its body-axis roots within rel
    1e-9 (eigenvalues are invariant under S^-1 A S)."""
    body = _table_ii_model()
    other = to_axes(body, axes)
    t_body, t_other = modes(body), modes(other)
    assert t_body.names() == t_other.names()
    for mb, mo in zip(t_body, t_other):
        a = np.sort_complex(np.asarray(mb.eigenvalues))
        b = np.sort_complex(np.asarray(mo.eigenvalues))
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12), (mb.name, a, b)
