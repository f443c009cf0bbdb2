"""A campaign with the real runner (linval.campaign.cases:run_case): JSBSim through the whole
store."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from linval.campaign import load_campaign, read_histories, run_campaign
from linval.campaign.manifest import hash_directory

pytest.importorskip("linval.validation.validator")

CAMPAIGN = """
[campaign]
name = "e2e"
duration = 10.0

[conditions.cruise]
altitude_ft = 15000
mach = 0.7

[manoeuvres.doublet]
input = "elevator"
shape = "doublet"

[manoeuvres.step]
input = "throttle"
shape = "step"

[[matrix]]
aircraft = ["A4"]
conditions = ["cruise"]
manoeuvres = ["doublet", "step"]
amplitudes = { elevator = ["0.5deg"], throttle = ["2%"] }
"""


@pytest.mark.jsbsim
def test_real_runner_campaign_stores_consistent_results(tmp_path):
    path = tmp_path / "e2e.toml"
    path.write_text(textwrap.dedent(CAMPAIGN))
    camp = load_campaign(path)
    assert camp.runner == "linval.campaign.cases:run_case"
    res = run_campaign(camp, tmp_path / "out", workers=1, progress=False)
    df = pd.read_parquet(res.summary_path)
    assert len(df) == 2 and set(df["status"]) == {"ok"}, df[["status", "error"]]
    for _, row in df.iterrows():
        h = read_histories(res.out_dir / row["histories"])
        # the metric in the table is the peak of |nonlinear - linear| in the stored histories
        for ch in ("q", "theta"):
            peak = np.max(np.abs(h[f"nonlinear.{ch}"] - h[f"linear.{ch}"]))
            assert_allclose(row[f"{ch}.peak_error"], peak, rtol=1e-9, atol=1e-15)
        inp = "input." + row["manoeuvre.input"]
        assert_allclose(np.max(np.abs(h[inp])), row["manoeuvre.amplitude"], rtol=1e-9)
    doublet = df[df["manoeuvre.input"] == "eta"].iloc[0]
    assert_allclose(doublet["manoeuvre.amplitude"], math.radians(0.5), rtol=1e-15)

    # manifest: the A4 hash is that of the directory JSBSim itself would load it from
    import jsbsim

    a4 = Path(jsbsim.get_default_root_dir()) / "aircraft" / "A4"
    man = json.loads((res.out_dir / "manifest.json").read_text())
    if man["aircraft"]["A4"]["paths"] == [str(a4)]:  # not overridden by jsbsim_models/
        import hashlib

        expect = hashlib.sha256(hash_directory(a4)["sha256"].encode()).hexdigest()
        assert man["aircraft"]["A4"]["sha256"] == expect
    assert man["jsbsim"] == jsbsim.__version__
