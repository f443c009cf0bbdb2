"""The local pool with JSBSim's own problems: a malformed aircraft XML fails its
cases only.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pandas as pd
import pytest

pytestmark = pytest.mark.usefixtures("fakes_on_pythonpath")


# -- a malformed aircraft ------------------------------------------------------------------------
@pytest.mark.slow
def test_a_malformed_aircraft_xml_fails_its_cases_only(tmp_path, monkeypatch):
    """Before: the fork server's warm-up raised ParseError and the A4 case never ran."""
    models = tmp_path / "models"
    (models / "Broken").mkdir(parents=True)
    (models / "Broken" / "Broken.xml").write_text(
        '<?xml version="1.0"?>\n<fdm_config name="Broken" version="2.0">\n <metrics>\n'
    )
    monkeypatch.setenv("LINVAL_MODELS", str(models))
    path = tmp_path / "c.toml"
    path.write_text(
        textwrap.dedent("""
        [campaign]
        name = "broken"
        duration = 5.0
        [conditions.cruise]
        altitude_ft = 15000
        mach = 0.7
        [manoeuvres.doublet]
        input = "elevator"
        shape = "doublet"
        [[matrix]]
        aircraft = ["A4", "Broken"]
        conditions = ["cruise"]
        manoeuvres = ["doublet"]
        amplitudes = ["0.5deg"]
        """)
    )
    # a fresh process, so that its fork server warms the campaign's aircraft (Broken too)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "linval.cli",
            "run",
            str(path),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "1",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stderr  # some failed; none hung, no EOFError
    assert "Traceback" not in proc.stderr
    df = pd.read_parquet(tmp_path / "out" / "summary.parquet").set_index("aircraft")
    assert df.loc["A4", "status"] == "ok"
    assert df.loc["Broken", "status"] == "failed"
    assert "Broken" in df.loc["Broken", "error"]
