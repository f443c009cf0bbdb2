"""Lateral-directional toolkit: concise, American (primed and unprimed) and Laplace forms.

The reference data set is Nelson's Navion (sea level, 176 ft/s), whose printed roots the
American table must reproduce; the other forms are written independently in these tests
(or in examples/navion_lateral_laplace.toml) and must agree with it to rounding.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.cli import main
from linval.errors import ModelError
from linval.linear import laplace
from linval.linear.lateral import (
    concise_lateral_derivatives,
    from_american_lateral,
    from_concise_lateral,
    primed,
)
from linval.linear.model import LinearModel
from linval.linear.modelfile import load_model
from linval.linear.solve import modes, solve
from tests.helpers import ROOT

V0, G = 176.0, 32.2

#: Nelson's printed Navion lateral derivatives (per radian of sideslip).
YB, LB, LP, LR, NB, NP, NR = -45.72, -15.982, -8.402, 2.193, 4.495, -0.3498, -0.7605

YZ, LXI, LZ, NXI, NZ = 12.24, -28.916, 2.548, -0.224, -4.597

#: A cross product of inertia for the primed/unprimed check (hypothetical for the Navion,
#: of the size a light aircraft has) [slug ft²].
IX, IZ, IXZ = 1048.0, 3530.0, 120.0

EXAMPLES = ROOT / "examples"
NAVION = EXAMPLES / "derivatives" / "nelson_navion_lateral.toml"
NAVION_LAPLACE = EXAMPLES / "navion_lateral_laplace.toml"


#: Agreement of two formulations of the same data: rounding of a few operations on
#: numbers of order 10 (condition of the eigenproblem ~1e2), far below the 1e-9 required.
FORMS_RTOL = 1e-9
#: Complex frequencies at which transfer functions are compared [rad/s].
S_POINTS = (0.3j, 1j, 2.4j, 0.5 + 3j, 10j, -0.2 + 0.05j)


def _mode(model, name):
    return next(m for m in modes(model) if m.name == name)


def _concise_navion(sideslip="beta", heading=False):
    """The concise form written from Nelson's numbers (per ft/s of v)."""
    d = {
        "y_v": YB / V0,
        "y_phi": G,
        "y_r": -V0,
        "l_v": LB / V0,
        "l_p": LP,
        "l_r": LR,
        "n_v": NB / V0,
        "n_p": NP,
        "n_r": NR,
        "y_zeta": YZ,
        "l_xi": LXI,
        "l_zeta": LZ,
        "n_xi": NXI,
        "n_zeta": NZ,
    }
    return from_concise_lateral(d, V0=V0, sideslip=sideslip, heading=heading)


def _freq(model: LinearModel, out: str, inp: str, s: complex) -> complex:
    i, j = model.output_index(out), model.input_index(inp)
    n = model.A.shape[0]
    x = np.linalg.solve(s * np.eye(n) - model.A, model.B[:, j])
    return complex(model.C[i] @ x + model.D[i, j])


def _same_tfs(a: LinearModel, b: LinearModel, outputs, inputs=("xi", "zeta")):
    for o in outputs:
        for u in inputs:
            for s in S_POINTS:
                assert_allclose(
                    _freq(a, o, u, s),
                    _freq(b, o, u, s),
                    rtol=FORMS_RTOL,
                    atol=1e-14,
                    err_msg=f"{o}/{u} at s={s}",
                )


def test_nelson_navion_lateral_roots_as_printed():
    """Nelson prints spiral −0.0088, roll −8.435, Dutch roll ≈ −0.49 ± 2.335j for this
    table (the real part as recalled is −0.487; the table gives −0.4894, which is within a
    rounding of the derivatives; the other three figures agree to the printed digits)."""
    m = load_model(NAVION)
    spiral, roll, dr = _mode(m, "spiral"), _mode(m, "roll"), _mode(m, "dutch roll")
    assert abs(spiral.eigenvalues[0].real - -0.0088) <= 0.00005
    assert abs(roll.eigenvalues[0].real - -8.435) <= 0.0005
    lam = max(dr.eigenvalues, key=lambda z: z.imag)
    assert abs(lam.imag - 2.335) <= 0.0005
    assert abs(lam.real - -0.487) <= 0.003
    assert [mo.name for mo in modes(m)] == ["dutch roll", "roll", "spiral"]


def test_concise_american_and_laplace_forms_agree():
    american = load_model(NAVION)
    concise = _concise_navion()
    lap = load_model(NAVION_LAPLACE)
    ref = np.sort_complex(american.poles())
    assert_allclose(np.sort_complex(concise.poles()), ref, rtol=FORMS_RTOL)
    lap_poles = np.sort_complex(lap.poles())
    assert np.min(np.abs(lap_poles)) < 1e-12  # the heading root
    assert_allclose(np.sort_complex(lap_poles[np.abs(lap_poles) > 1e-12]), ref, rtol=FORMS_RTOL)
    assert_allclose(american.A, concise.A, rtol=FORMS_RTOL, atol=1e-14)
    assert_allclose(american.B, concise.B, rtol=FORMS_RTOL, atol=1e-14)
    _same_tfs(american, concise, ("beta", "p", "r", "phi"))
    _same_tfs(american, lap, ("beta", "p", "r", "phi"))
    # v and beta forms are one system: v = V0 beta
    v = _concise_navion(sideslip="v")
    for s in S_POINTS:
        assert_allclose(
            _freq(v, "v", "zeta", s), V0 * _freq(concise, "beta", "zeta", s), rtol=FORMS_RTOL
        )


def _unprimed():
    return {
        "Ybeta": YB,
        "Lbeta": LB,
        "Lp": LP,
        "Lr": LR,
        "Nbeta": NB,
        "Np": NP,
        "Nr": NR,
        "Yzeta": YZ,
        "Lxi": LXI,
        "Lzeta": LZ,
        "Nxi": NXI,
        "Nzeta": NZ,
    }


def test_primed_and_unprimed_agree_and_laplace_with_ixz():
    """Unprimed data with Ixz solved in descriptor form = the primed formula's model =
    a Laplace form carrying the cross-inertia s² terms."""
    un = _unprimed()
    descriptor = from_american_lateral(un, V0=V0, g=G, Ix=IX, Iz=IZ, Ixz=IXZ, sideslip="beta")
    pr = dict(un)
    for a, b in (
        ("Lbeta", "Nbeta"),
        ("Lp", "Np"),
        ("Lr", "Nr"),
        ("Lxi", "Nxi"),
        ("Lzeta", "Nzeta"),
    ):
        pr[a], pr[b] = primed(un[a], un[b], IX, IZ, IXZ)
    formula = from_american_lateral(pr, V0=V0, g=G, primed=True, sideslip="beta")
    assert_allclose(descriptor.A, formula.A, rtol=FORMS_RTOL, atol=1e-14)
    assert_allclose(descriptor.B, formula.B, rtol=FORMS_RTOL, atol=1e-14)
    # Ixz really changes the model (the check is not vacuous)
    assert np.max(np.abs(descriptor.A - load_model(NAVION).A)) > 1e-2
    kx, kz = IXZ / IX, IXZ / IZ
    P = [
        [[1.0, -YB / V0], [-G / V0], [1.0, 0.0]],
        [[-LB], [1.0, -LP, 0.0], [-kx, -LR, 0.0]],
        [[-NB], [-kz, -NP, 0.0], [1.0, -NR, 0.0]],
    ]
    Q = [[[0.0], [YZ / V0]], [[LXI], [LZ]], [[NXI], [NZ]]]
    sys_ = laplace.check(
        P, Q, ["beta", "phi", "psi"], ["xi", "zeta"], rates={"p": "phi", "r": "psi"}
    )
    lap = laplace.realise(sys_, outputs=["beta", "p", "r", "phi"])
    _same_tfs(descriptor, lap, ("beta", "p", "r", "phi"))


def test_laplace_realisation_equals_cramers_rule_both_ways():
    """(1) Polynomials: Δ of the realisation = det P / its leading coefficient, each
    numerator = Cramer's determinant / the same; (2) values: C(sI−A)⁻¹B + D = N(s)/Δ(s)."""
    m = load_model(NAVION_LAPLACE)
    sys_ = m.condition["laplace"]
    den, nums = laplace.cramer(sys_)
    lead = den[0]
    assert len(den) - 1 == len(m.states) == 5
    sol = solve(m)
    assert_allclose(sol.denominator.coefficients, den / lead, rtol=1e-9, atol=1e-12)
    for x in ("beta", "phi", "psi"):
        for u in ("xi", "zeta"):
            got = sol.transfer_function(x, u).numerator.coefficients
            want = nums[(x, u)] / lead
            want = np.trim_zeros(want, "f")
            assert_allclose(
                got, want, rtol=1e-8, atol=1e-10 * np.max(np.abs(want)), err_msg=f"{x}/{u}"
            )
            for s in S_POINTS:
                assert_allclose(
                    _freq(m, x, u, s), np.polyval(nums[(x, u)], s) / np.polyval(den, s), rtol=1e-10
                )
    # the rates are the derivatives: p = s phi
    for s in S_POINTS:
        assert_allclose(_freq(m, "p", "xi", s), s * _freq(m, "phi", "xi", s), rtol=1e-10)


def test_laplace_any_degree_and_algebraic_unknowns():
    """A cubic entry, an algebraic unknown (degree 0 column) and a D term: the realisation
    still equals Cramer's rule, and an output at the highest derivative gets feed-through."""
    P = [[[1.0, 2.0, 3.0, 4.0], [1.0]], [[-1.0], [2.0]]]
    Q = [[[1.0]], [[0.5]]]
    sys_ = laplace.check(P, Q, ["x", "y"], ["u"], rates={"xd": "x"})
    m = laplace.realise(sys_, outputs=["x", "y", "xd"])
    assert m.states == ("x", "xd", "x_d2")
    den, nums = laplace.cramer(sys_)
    assert_allclose(np.poly(m.A), den / den[0], rtol=1e-12)
    for s in S_POINTS:
        for v in ("x", "y"):
            assert_allclose(
                _freq(m, v, "u", s), np.polyval(nums[(v, "u")], s) / np.polyval(den, s), rtol=1e-10
            )
    assert m.D[m.output_index("y"), 0] != 0  # y = (0.5 + x)/2: feed-through from u


def _write(tmp_path, body: str) -> Path:
    f = tmp_path / "lap.toml"
    f.write_text(body, encoding="utf-8")
    return f


@pytest.mark.parametrize(
    "body, key, reason",
    [
        ("P = [[[1.0, 1.0], [1.0]]]\nQ = [[[1.0]]]", "laplace.P", "square"),
        ("P = [[[1.0, 1.0], [1.0]], [[1.0]]]\nQ = [[[1.0]], [[1.0]]]", "laplace.P[1]", "square"),
        (
            "P = [[[1.0, 1.0], [0.0]], [[2.0, 2.0], [0.0]]]\nQ = [[[1.0]], [[1.0]]]",
            "laplace.P",
            "singular",
        ),
        (
            'P = [[[1.0, 1.0], "x"], [[0.0], [1.0]]]\nQ = [[[1.0]], [[1.0]]]',
            "laplace.P[0][1]",
            "coefficients",
        ),
        (
            "P = [[[1.0, 1.0], [0.0]], [[0.0], [1.0, 3.0]]]\nQ = [[[1.0, 0.0]], [[1.0]]]",
            "laplace.Q[0][0]",
            "constants",
        ),
        (
            "P = [[[1.0, 1.0], [0.0]], [[0.0], [1.0, 3.0]]]\nQ = [[[1.0]], [[1.0]]]\n"
            'outputs = ["a", "bogus"]',
            "laplace.outputs",
            "unknown output 'bogus'",
        ),
        (
            "P = [[[1.0, 1.0], [1.0, 0.0]], [[1.0, 2.0], [1.0, 3.0]]]\nQ = [[[1.0]], [[1.0]]]",
            "laplace.P[*][0]",
            "not column-reduced",
        ),
    ],
)
def test_laplace_errors_name_file_entry_and_reason(tmp_path, body, key, reason):
    f = _write(tmp_path, '[laplace]\nvariables = ["a", "b"]\ninputs = ["u"]\n' + body + "\n")
    with pytest.raises(ModelError) as exc:
        load_model(f)
    msg = str(exc.value)
    assert msg.startswith(f"{f}: {key}: "), msg
    assert reason in msg


def test_cli_tf_json_of_a_laplace_file_has_the_model_schema(capsys):
    assert main(["tf", str(NAVION_LAPLACE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {
        "name",
        "states",
        "inputs",
        "outputs",
        "units",
        "denominator",
        "transfer_functions",
        "modes",
    }
    assert [m["name"] for m in out["modes"]] == ["dutch roll", "roll", "spiral", "heading"]
    assert out["outputs"] == ["beta", "p", "r", "phi", "psi"]
    assert len(out["transfer_functions"]) == 10
    roll = next(m for m in out["modes"] if m["name"] == "roll")
    assert roll["eigenvalues"][0][0] == pytest.approx(-8.4346, abs=1e-4)


def test_mode_names_in_a_six_dof_model():
    """Block-diagonal 6-DoF model (F-104 longitudinal + Navion lateral + ψ): every mode keeps
    its name, the zero roots are height and heading."""
    from scipy.linalg import block_diag

    lon = load_model(EXAMPLES / "f104_example58.toml")
    lat = _concise_navion(heading=True)
    A = block_diag(lon.A, lat.A)
    B = block_diag(lon.B, lat.B)
    m = LinearModel.from_matrices(
        A, B, states=[*lon.states, *lat.states], inputs=[*lon.inputs, *lat.inputs]
    )
    names = [mo.name for mo in modes(m)]
    assert names[:5] == ["short period", "phugoid", "dutch roll", "roll", "spiral"]
    assert sorted(names[5:]) == ["heading", "height"]


def test_concise_lateral_derivatives_round_trip():
    m = load_model(NAVION)
    d = concise_lateral_derivatives(m)
    assert d["l_v"] == pytest.approx(LB / V0, rel=1e-12)
    assert d["y_r"] == pytest.approx(-V0, rel=1e-12)
    again = from_concise_lateral(d, V0=V0, sideslip="beta")
    assert_allclose(again.A, m.A, rtol=1e-12, atol=1e-15)


def test_lateral_builder_errors():
    with pytest.raises(ModelError, match="Lbeta"):
        from_american_lateral({"Lbeta": 1.0, "Lv": 0.1}, V0=V0)
    with pytest.raises(ModelError, match="Ix"):
        from_american_lateral({"Lp": -1.0}, V0=V0, Ixz=10.0)
    with pytest.raises(ModelError, match="did you mean"):
        from_concise_lateral({"l_pp": 1.0}, V0=V0)


def test_docs_mode_table_is_what_tf_prints(capsys):
    """docs/lateral.md quotes this table."""
    assert main(["tf", str(NAVION)]) == 0
    out = capsys.readouterr().out
    for line in (
        "dutch roll  -0.48945 ± 2.3353j  2.386        0.20513  2.6906      1.4162",
        "roll        -8.4346             8.4346       -        -           0.082179",
        "spiral      -0.0087509          0.0087509    -        -           79.209",
    ):
        assert line in out
    doc = (ROOT / "docs" / "lateral.md").read_text(encoding="utf-8")
    assert "dutch roll  -0.48945 ± 2.3353j  2.386        0.20513  2.6906      1.4162" in doc
