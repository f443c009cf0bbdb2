"""Model files: both TOML forms, one clear error per bad file, ``linval tf``; the
shipped derivative tables against what their sources print.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.cli import main
from linval.errors import ConfigError, ModelError
from linval.linear import augment
from linval.linear.modelfile import load_model
from linval.linear.solve import modes, solve
from tests.helpers import ROOT

EXAMPLES = ROOT / "examples"
EX58 = EXAMPLES / "f104_example58.toml"
AMERICAN = EXAMPLES / "f104_american.toml"

GOOD_MODEL = """
[model]
name = "toy"
states = ["u", "w"]
inputs = ["eta"]
A = [[-1.0, 0.5], [0.0, -2.0]]
B = [[0.0], [1.0]]
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "m.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_matrix_form_defaults(tmp_path):
    m = load_model(_write(tmp_path, GOOD_MODEL))
    assert m.name == "toy" and m.outputs == ("u", "w")
    assert_allclose(m.C, np.eye(2))
    assert_allclose(m.D, np.zeros((2, 1)))


def test_example58_file(tmp_path):
    m = load_model(EX58)
    assert m.states == ("u", "alpha", "q", "theta", "h")
    assert m.outputs == ("u", "alpha", "q", "theta", "h", "gamma")
    assert m.condition["V0"] == 305.0 and m.condition["theta_e"] == 0.0


def test_american_example_equals_example58():
    am = augment.add_gamma(augment.alpha_for_w(load_model(AMERICAN)))
    ex = load_model(EX58)
    s58, sam = solve(ex), solve(am)
    assert_allclose(sam.denominator.coefficients, s58.denominator.coefficients, rtol=1e-6)
    for out in ex.outputs:
        t58, tam = s58.transfer_function(out, "eta"), sam.transfer_function(out, "eta")
        # the example file's entries are printed to 4-5 digits
        assert tam.numerator.gain == pytest.approx(t58.numerator.gain, rel=2e-5)
        assert_allclose(
            tam.numerator.coefficients, t58.numerator.coefficients, rtol=2e-5, atol=1e-9
        )
    # a_z = ẇ − V0 q = −V0 γ̇ = −ḧ in level flight: N_az = −s² N_h
    h = sam.transfer_function("h", "eta").numerator.coefficients
    az = sam.transfer_function("az", "eta").numerator.coefficients
    assert_allclose(az, -np.append(h, [0.0, 0.0]), rtol=1e-9, atol=1e-9)


def test_derivative_form_converts_degrees(tmp_path):
    p = _write(
        tmp_path,
        """
[derivatives]
notation = "American"
V0 = 800.0
theta_e = 2.0
Xu = -0.02
Mw = -0.005
outputs = ["u", "w", "q", "theta", "h", "az"]
""",
    )
    m = load_model(p)
    assert m.condition["theta_e"] == pytest.approx(math.radians(2.0))
    assert m.A[0, 3] == pytest.approx(-32.174 * math.cos(math.radians(2.0)))
    conc = load_model(
        _write(
            tmp_path,
            """
[derivatives]
notation = "concise"
V0 = 300.0
x_u = -0.1
m_eta = -4.0
""",
        )
    )
    assert conc.states == ("u", "w", "q", "theta") and conc.B[2, 0] == -4.0


BAD = {
    "missing key": (
        GOOD_MODEL.replace("A = [[-1.0, 0.5], [0.0, -2.0]]\n", ""),
        ModelError,
        "model.A",
        "missing",
    ),
    "wrong shape": (
        GOOD_MODEL.replace("B = [[0.0], [1.0]]", "B = [[0.0], [1.0], [2.0]]"),
        ModelError,
        "model.B",
        "expected a 2x1 matrix",
    ),
    "ragged row": (
        GOOD_MODEL.replace("[0.0, -2.0]]", "[0.0]]"),
        ModelError,
        "model.A[1]",
        "row 1 has 1 entries",
    ),
    "non-numeric": (GOOD_MODEL.replace("0.5]", '"half"]'), ModelError, "model.A[0][1]", "'half'"),
    "unknown model key": (
        GOOD_MODEL + "Bmat = 1\n",
        ConfigError,
        "model.Bmat",
        "unknown key 'Bmat'; did you mean",
    ),
    "unknown notation": (
        '[derivatives]\nnotation = "british"\nV0 = 300.0\n',
        ConfigError,
        "derivatives.notation",
        "american, concise",
    ),
    "singular M": (
        '[derivatives]\nnotation = "american"\nV0 = 300.0\ntheta_e = 0.0\nZwdot = 1.0\n',
        ModelError,
        "derivatives.Zwdot",
        "singular",
    ),
    "missing V0": (
        '[derivatives]\nnotation = "american"\ntheta_e = 0.0\nXu = -0.1\n',
        ModelError,
        "derivatives.V0",
        "missing",
    ),
    "unknown derivative": (
        '[derivatives]\nnotation = "american"\nV0 = 300.0\ntheta_e = 0.0\nMalpha = -3.0\n',
        ConfigError,
        "derivatives.Malpha",
        "American derivative",
    ),
    "no table": ("[modle]\nA = 1\n", ConfigError, "modle", "did you mean 'model'"),
    "not toml": ("[model\n", ConfigError, None, "not valid TOML"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_files_name_file_key_and_reason(tmp_path, case):
    text, cls, key, reason = BAD[case]
    p = _write(tmp_path, text)
    with pytest.raises(cls) as exc:
        load_model(p)
    err = exc.value
    assert err.file == str(p)
    assert err.key == key
    assert reason in err.reason
    assert str(err).startswith(str(p)) and reason in str(err)


def test_cli_tf_prints_the_solution(capsys):
    assert main(["tf", str(EX58)]) == 0
    out = capsys.readouterr().out
    assert "Δ(s) = s (s^2 + " in out
    assert sum(1 for line in out.splitlines() if line.strip().startswith("N_eta^")) == 6
    assert "short period" in out and "phugoid" in out and "height" in out


def test_cli_tf_json(capsys):
    assert main(["tf", str(EX58), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["outputs"] == ["u", "alpha", "q", "theta", "h", "gamma"]
    assert len(doc["transfer_functions"]) == 6
    h = next(t for t in doc["transfer_functions"] if t["output"] == "h")
    assert h["gain"] == pytest.approx(305 * 0.0725, rel=1e-12)  # V0 · (−z_η/V0) · (−1)
    assert [0.0, 0.0] not in h["roots"]
    theta = next(t for t in doc["transfer_functions"] if t["output"] == "theta")
    assert [0.0, 0.0] in theta["roots"]


def test_cli_tf_augments_and_reports_errors(tmp_path, capsys):
    assert main(["tf", str(AMERICAN), "--alpha", "--gamma", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["states"] == ["u", "alpha", "q", "theta", "h"] and "gamma" in doc["outputs"]
    bad = _write(tmp_path, BAD["singular M"][0])
    assert main(["tf", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "derivatives.Zwdot" in err and "singular" in err


# --------------------------------------------------------------------------------------------------
# The shipped derivative tables through the linear toolkit, against what their sources print.
#
# These files also carry a [jsbsim] table for `linval jsbsim-model`; `linval tf` reads the same
# file and ignores it.
def _mode(model, name):
    return next(m for m in modes(model) if m.name == name)


def test_cook_f104_table_in_american_form_gives_example_5_8():
    """The American-notation table (w state) and the book's matrices ([u, α, q, θ, h]) are two
    formulations of one aircraft: the characteristic polynomials must agree."""
    table = solve(load_model(EXAMPLES / "derivatives" / "cook_f104.toml"))
    book = solve(load_model(EXAMPLES / "f104_example58.toml"))
    assert_allclose(
        np.sort_complex(table.denominator.roots),
        np.sort_complex(book.denominator.roots),
        rtol=1e-9,
        atol=1e-12,
    )


def test_nelson_navion_modes_as_printed():
    """Nelson, Flight Stability and Automatic Control, Navion at sea level: short period
    λ = −2.5 ± 2.59j, phugoid λ = −0.017 ± 0.213j (to the printed digits)."""
    m = load_model(EXAMPLES / "derivatives" / "nelson_navion.toml")
    sp, ph = _mode(m, "short period"), _mode(m, "phugoid")
    lam_sp = complex(max(sp.eigenvalues, key=lambda z: complex(z).imag))
    lam_ph = complex(max(ph.eigenvalues, key=lambda z: complex(z).imag))
    # within half a unit of the last printed digit (Nelson's 2.59 is 2.60 here: the table
    # is Nelson's rounded derivatives, his roots come from unrounded ones)
    assert abs(lam_sp.real - -2.5) <= 0.05 and abs(lam_sp.imag - 2.59) <= 0.015
    assert abs(lam_ph.real - -0.017) <= 0.0005 and abs(lam_ph.imag - 0.213) <= 0.0005
