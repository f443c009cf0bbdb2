"""A store of real lateral cases through `linval report`: lateral pages, rebuilt model equal."""

from __future__ import annotations

import math

import pytest

from linval.campaign import ResultStore
from linval.campaign.spec import load_campaign

pypdf = pytest.importorskip("pypdf")
pytestmark = pytest.mark.jsbsim

COND = {"altitude_ft": 30000, "mach": 0.78}


def test_report_of_aileron_and_rudder_cases(tmp_path, capsys):
    from linval.campaign.worker import execute_case
    from linval.cli import main

    store = ResultStore(tmp_path / "store")
    store.prepare()
    ids = []
    for k, inp in enumerate(("xi", "zeta")):
        case = {
            "kind": "validate",
            "aircraft": "737",
            "condition": COND,
            "manoeuvre": {
                "input": inp,
                "shape": "doublet",
                "amplitude": math.radians(0.2),
                "start": 1.0,
                "width": 1.0,
            },
            "duration": 12.0,
            "dt": None,
            "tolerance": "part60",
            "sweep": None,
        }
        ids.append(f"lat{k:013d}")
        rec = execute_case(
            ids[-1], case, "linval.campaign.cases:run_case", str(store.histories_dir)
        )
        assert rec["status"] == "ok", rec
        rec.update(
            case=case, labels={"condition_name": "cruise", "manoeuvre_name": f"{inp}_doublet"}
        )
        store.write_record(rec)
    store.compact(ids)
    store.write_manifest({"linval": "0.2.0", "campaign": {"name": "lateral"}})
    pdf = tmp_path / "out.pdf"
    assert main(["report", str(store.root), "--pdf", str(pdf), "--no-png"]) == 0
    capsys.readouterr()
    text = "\n".join(p.extract_text() for p in pypdf.PdfReader(pdf).pages)
    assert "rebuilt model differs" not in text  # the lateral block rebuilt bit-identically
    for word in ("dutch roll", "spiral", "heading", "aileron", "rudder", "roll rate p", "sideslip"):
        assert word in text, word


def test_lateral_example_campaign_loads():
    from pathlib import Path

    spec = load_campaign(Path(__file__).parents[1] / "examples" / "campaigns" / "lateral.toml")
    assert len(spec.cases) == 12
    assert {c.content["manoeuvre"]["input"] for c in spec.cases} == {"xi", "zeta"}
    assert {c.content["aircraft"] for c in spec.cases} == {"737", "B747", "nelson_navion"}
