"""A campaign with ``decompose = true`` end to end: each case's diagnosis is stored and the
report's "Diagnoses" page says it with its evidence (issue 28: in a campaign and the report)."""

import pytest

from linval.cli import main

pypdf = pytest.importorskip("pypdf")

CAMPAIGN = """[campaign]
name = "d"
decompose = true
[conditions.kink]
altitude_ft = 20000
mach = 0.6
[manoeuvres.s]
input = "throttle"
shape = "step"
[[matrix]]
aircraft = ["F80C"]
conditions = ["kink"]
manoeuvres = ["s"]
amplitudes = ["0.5%"]
"""


@pytest.mark.slow
def test_a_decomposed_campaign_reports_its_diagnoses(tmp_path, capsys):
    import pyarrow.parquet as pq

    (tmp_path / "d.toml").write_text(CAMPAIGN)
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "d.toml"), "--out", str(out)]) == 0
    (row,) = pq.read_table(out / "summary.parquet").to_pylist()
    assert row["diagnosis"] == "breakpoint" and row["w.diagnosis"] == "breakpoint"
    assert "not a model error" in row["w.evidence"]
    assert main(["report", str(out)]) == 0
    pages = [p.extract_text() for p in pypdf.PdfReader(out / "report.pdf").pages]
    (page,) = [p for p in pages if p.startswith("Diagnoses")]
    assert "F80C kink" in page and ": breakpoint" in page
    assert "w: breakpoint" in page and "IdleThrust" in page
