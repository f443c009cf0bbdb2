"""The error decomposition's algebra (linval.validation.decompose): known parts
recovered exactly, the diagnosis words.
"""

import numpy as np
import pytest

from linval.validation.decompose import diagnose, error_model, parts_at, worst


# -- the algebra, on signals built from known parts --------------------------------------------
def test_error_model_recovers_known_parts_exactly():
    """y(a, dt) = a y1 + a² y2 + a³ y3 + a c dt against a ŷ1: each part comes back exactly."""
    t = np.linspace(0, 10, 501)
    y1, y2, y3, c = np.sin(t), 0.3 * np.cos(2 * t), -0.05 * t, 0.2 * np.sin(3 * t)
    yhat1 = 0.97 * y1  # a 3 % model error
    dt = 1 / 240

    def flight(a, step):
        return {"x": a * y1 + a * a * y2 + a**3 * y3 + a * c * step}, {"x": a * yhat1}

    a1, a2 = 0.1, 0.2
    em = error_model(
        (a1, flight(a1, dt), flight(-a1, dt)),
        (a2, flight(a2, dt), flight(-a2, dt)),
        (a1, *flight(a1, dt / 2)),
        ["x"],
    )
    np.testing.assert_allclose(em.k_model["x"], y1 - yhat1, atol=1e-12)
    np.testing.assert_allclose(em.k_integration["x"], c * dt, atol=1e-12)
    np.testing.assert_allclose(em.k_cubic["x"], y3, atol=1e-9)
    a = 0.15
    ref, pred = flight(a, dt)
    p = parts_at(em, "x", "-", a, ref["x"], pred["x"], excited=True, failed=False)
    assert p.model == pytest.approx(np.max(np.abs(a * (y1 - yhat1))), rel=1e-9)
    assert p.integration == pytest.approx(np.max(np.abs(a * c * dt)), rel=1e-9)
    assert p.nonlinear == pytest.approx(np.max(np.abs(a * a * y2 + a**3 * y3)), rel=1e-9)
    # the model part is 3 % of y1's peak, the linear peak 0.97 of it: 3.09 % > 3 %
    assert p.diagnosis == "model"


def test_diagnosis_words_and_order():
    assert diagnose(0.01, 0.001, 0.5, 1.0, excited=True, failed=False) == "holds"
    assert diagnose(0.2, 0.001, 0.0, 1.0, excited=True, failed=False) == "nonlinear"
    assert diagnose(0.01, 0.001, 0.0, 1.0, excited=True, failed=True) == "nonlinear"
    assert diagnose(0.5, 0.05, 0.0, 1.0, excited=True, failed=True) == "model"
    assert diagnose(0.5, 0.05, 0.0, 1.0, excited=False, failed=True) == "not excited"
    assert diagnose(0.0, 0.02, 0.0, 1.0, excited=True, failed=False, threshold=0.01) == "model"
    assert worst(["holds", "nonlinear", "not excited"]) == "nonlinear"
    assert worst(["holds", "model"]) == "model"
    assert worst([]) == "not excited"
