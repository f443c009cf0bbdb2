"""Campaign files (linval.campaign.spec): checking, expansion (product / zip), stable
case ids; aircraft names that are not paths, tolerance files beside the campaign, frequency
manoeuvres, the shipped examples.
"""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from linval.campaign import campaign_from_mapping, case_id, load_campaign
from linval.errors import ConfigError
from linval.values import canonical_json
from tests.helpers import ROOT
from tests.helpers.campaign_fakes import campaign_file
from tests.helpers.frequency import CAMPAIGN

pytestmark = pytest.mark.usefixtures("fakes_on_pythonpath")

EXAMPLES = ROOT / "examples" / "campaigns"

BASE = """
[campaign]
name = "t"
runner = "tests.helpers.campaign_fakes:run_case"

[conditions.low]
altitude_ft = 5000
mach = 0.5

[conditions.high]
altitude_ft = 25000
mach = 0.7

[manoeuvres.doublet]
input = "elevator"
shape = "doublet"
width = 0.5

[manoeuvres.step]
input = "throttle"
shape = "step"

[[matrix]]
aircraft = ["A4", "c172p"]
conditions = ["low", "high"]
manoeuvres = ["doublet", "step"]
amplitudes = { elevator = ["0.5deg", "1deg"], throttle = ["2%"] }
"""


def write(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_product_expands_every_combination(tmp_path):
    c = load_campaign(write(tmp_path, BASE))
    # 2 aircraft x 2 conditions x (doublet at 2 amplitudes + step at 1)
    assert len(c) == 2 * 2 * (2 + 1)
    assert c.aircraft == ("A4", "c172p")
    doublets = [k.content for k in c.cases if k.content["manoeuvre"]["shape"] == "doublet"]
    amps = sorted({d["manoeuvre"]["amplitude"] for d in doublets})
    assert_allclose(amps, [math.radians(0.5), math.radians(1.0)], rtol=1e-15)
    steps = [k.content for k in c.cases if k.content["manoeuvre"]["shape"] == "step"]
    assert {s["manoeuvre"]["input"] for s in steps} == {"epsilon"}
    assert {s["manoeuvre"]["amplitude"] for s in steps} == {0.02}
    assert {s["manoeuvre"]["width"] for s in steps} == {None}  # a step has no width


def test_case_content_is_canonical_json_with_explicit_units(tmp_path):
    case = load_campaign(write(tmp_path, BASE)).cases[0]
    assert case.content["condition"] == {
        "altitude_ft": 5000.0,
        "mach": 0.5,
        "kcas": None,
        "ktas": None,
        "gamma_deg": 0.0,
        "gear": "up",
        "flaps": 0.0,
        "fuel_freeze": True,
    }
    assert case.content["duration"] == 20.0 and case.content["dt"] is None
    assert case.content["tolerance"] == "part60" and case.content["sweep"] is None
    assert case.case_id == case_id(case.content)
    assert len(case.case_id) == 16


def test_ids_do_not_depend_on_order_or_names(tmp_path):
    a = load_campaign(write(tmp_path, BASE, "a.toml"))
    # Same content: tables in another order, lists reversed, conditions renamed.
    shuffled = """
    [[matrix]]
    amplitudes = { throttle = ["2%"], elevator = ["1deg", "0.5deg"] }
    manoeuvres = ["step", "doublet"]
    conditions = ["HIGH", "LOW"]
    aircraft = ["c172p", "A4"]

    [manoeuvres.step]
    shape = "step"
    input = "epsilon"

    [manoeuvres.doublet]
    width = 0.5
    shape = "doublet"
    input = "eta"

    [conditions.HIGH]
    mach = 0.7
    altitude_ft = 25000.0

    [conditions.LOW]
    mach = 0.5
    altitude_ft = 5000

    [campaign]
    runner = "tests.helpers.campaign_fakes:run_case"
    name = "other"
    """
    b = load_campaign(write(tmp_path, shuffled, "b.toml"))
    assert set(a.ids) == set(b.ids)
    assert a.ids != b.ids  # the order did change: the sets are equal for the right reason


def test_any_change_of_content_changes_the_id(tmp_path):
    a = load_campaign(write(tmp_path, BASE, "a.toml"))
    b = load_campaign(write(tmp_path, BASE.replace("width = 0.5", "width = 0.6"), "b.toml"))
    changed = set(a.ids) ^ set(b.ids)
    # the 8 doublet cases change id (old and new), the 4 steps keep theirs
    assert len(changed) == 2 * 8
    assert len(set(a.ids) & set(b.ids)) == 4


def test_canonical_json_sorts_keys_and_rejects_nan():
    assert canonical_json({"b": 1, "a": [1.0, None]}) == '{"a":[1.0,null],"b":1}'
    with pytest.raises(ValueError):
        canonical_json({"x": float("nan")})


def test_zip_pairs_axes_and_broadcasts_length_one(tmp_path):
    text = (
        BASE.replace("[[matrix]]", '[[matrix]]\ncombine = "zip"')
        .replace('manoeuvres = ["doublet", "step"]', 'manoeuvres = ["doublet"]')
        .replace(
            'amplitudes = { elevator = ["0.5deg", "1deg"], throttle = ["2%"] }',
            'amplitudes = ["0.5deg", "1deg"]',
        )
    )
    c = load_campaign(write(tmp_path, text))
    assert len(c) == 2
    pairs = [
        (
            k.content["aircraft"],
            k.labels["condition_name"],
            round(math.degrees(k.content["manoeuvre"]["amplitude"]), 9),
        )
        for k in c.cases
    ]
    assert pairs == [("A4", "low", 0.5), ("c172p", "high", 1.0)]


def test_zip_with_unequal_axes_is_rejected(tmp_path):
    text = BASE.replace("[[matrix]]", '[[matrix]]\ncombine = "zip"').replace(
        '["0.5deg", "1deg"]', '["0.5deg", "1deg", "2deg"]'
    )
    with pytest.raises(ConfigError, match=r"amplitudes\.eta has 3") as info:
        load_campaign(write(tmp_path, text))
    assert info.value.key == "matrix[0]"


def test_duplicates_run_once(tmp_path):
    text = (
        BASE
        + """
    [[matrix]]
    aircraft = ["A4"]
    conditions = ["low"]
    manoeuvres = ["step"]
    amplitudes = ["2%"]
    """
    )
    c = load_campaign(write(tmp_path, text))
    assert len(c) == 12 and c.duplicates == 1


@pytest.mark.parametrize(
    ("old", "new", "key", "message"),
    [
        (
            "altitude_ft = 5000",
            "altitude = 5000",
            "conditions.low.altitude",
            "did you mean 'altitude_ft'",
        ),
        ("mach = 0.5", "mach = -0.5", "conditions.low.mach", "must be > 0"),
        ("mach = 0.5", "mach = 0.5\nktas = 300", "conditions.low", "exactly one of mach"),
        (
            'shape = "doublet"',
            'shape = "dublet"',
            "manoeuvres.doublet.shape",
            "did you mean 'doublet'",
        ),
        ('"0.5deg"', '"0.5%"', "matrix[0].amplitudes.elevator[0]", "not valid for input 'eta'"),
        ('"2%"', '"2deg"', "matrix[0].amplitudes.throttle[0]", "not valid for input 'epsilon'"),
        ('"2%"', '"0%"', "matrix[0].amplitudes.throttle[0]", "non-zero"),
        (
            'aircraft = ["A4", "c172p"]',
            'aircraft = ["A4", "c172"]',
            "matrix[0].aircraft[1]",
            "c172p",
        ),
        (
            'conditions = ["low", "high"]',
            'conditions = ["low", "hihg"]',
            "matrix[0].conditions[1]",
            "did you mean 'high'",
        ),
        ('name = "t"', 'name = "t"\nworkers = 4', "campaign.workers", "unknown key"),
        ('name = "t"', 'name = "my campaign"', "campaign.name", "not a valid name"),
        ("width = 0.5", "width = 15", "manoeuvres.doublet", "after the flight ends"),
        ("[[matrix]]", '[[matrix]]\ntolerances = ["part6"]', "matrix[0].tolerances[0]", "part60"),
    ],
)
def test_bad_files_name_file_key_and_reason(tmp_path, old, new, key, message):
    path = write(tmp_path, BASE.replace(old, new, 1))
    with pytest.raises(ConfigError) as info:
        load_campaign(path)
    err = info.value
    assert err.file == str(path)
    assert err.key == key
    assert message in err.reason
    assert str(path) in str(err) and key in str(err)


def test_inline_tolerance_table_is_checked_and_carried(tmp_path):
    text = (
        BASE
        + """
    [tolerances.tight]
    based_on = "part60"
    [tolerances.tight.channels.q]
    peak_deg = 0.5
    """
    )
    text = text.replace("[[matrix]]", '[[matrix]]\ntolerances = ["tight", "fit95"]')
    c = load_campaign(write(tmp_path, text))
    assert len(c) == 24
    tight = [k for k in c.cases if k.labels["tolerance_name"] == "tight"]
    assert tight[0].content["tolerance"]["channels"]["q"]["peak_deg"] == 0.5
    bad = text.replace("peak_deg = 0.5", "peak_dg = 0.5")
    with pytest.raises(ConfigError, match="peak_deg"):
        load_campaign(write(tmp_path, bad, "bad.toml"))


def test_sweep_campaign_carries_the_amplitude_range(tmp_path):
    text = (
        BASE.replace('name = "t"', 'name = "t"\nkind = "sweep"').replace(
            'amplitudes = { elevator = ["0.5deg", "1deg"], throttle = ["2%"] }\n', ""
        )
        + """
    [sweep]
    amplitudes = { elevator = { min = "0.1deg", max = "4deg", n = 6 }, throttle = ["1%", "5%"] }
    both_signs = false
    """
    )
    c = load_campaign(write(tmp_path, text))
    assert len(c) == 2 * 2 * 2
    eta = next(k.content for k in c.cases if k.content["manoeuvre"]["input"] == "eta")
    assert eta["kind"] == "sweep"
    assert_allclose(
        [eta["sweep"]["amplitudes"]["min"], eta["sweep"]["amplitudes"]["max"]],
        [math.radians(0.1), math.radians(4.0)],
        rtol=1e-15,
    )
    assert eta["sweep"]["amplitudes"]["n"] == 6 and eta["sweep"]["both_signs"] is False
    assert_allclose(eta["manoeuvre"]["amplitude"], math.radians(4.0), rtol=1e-15)
    eps = next(k.content for k in c.cases if k.content["manoeuvre"]["input"] == "epsilon")
    assert eps["sweep"]["amplitudes"] == [0.01, 0.05]


def test_missing_matrix_and_mapping_form():
    data = {
        "campaign": {"name": "x"},
        "conditions": {"c": {"altitude_ft": 0, "kcas": 100}},
        "manoeuvres": {"m": {"input": "eta", "shape": "pulse"}},
    }
    with pytest.raises(ConfigError, match=r"\[\[matrix\]\]"):
        campaign_from_mapping(data)
    data["matrix"] = [
        {"aircraft": "c172p", "conditions": "c", "manoeuvres": "m", "amplitudes": "0.01rad"}
    ]
    c = campaign_from_mapping(data)
    assert len(c) == 1 and c.cases[0].content["condition"]["kcas"] == 100.0


@pytest.mark.parametrize("name", ["quick", "lateral", "wide"])
def test_shipped_examples_load(name):
    c = load_campaign(EXAMPLES / f"{name}.toml")
    assert c.name == name and c.runner == "linval.campaign.cases:run_case"
    assert len(c) >= {"quick": 4, "lateral": 10, "wide": 100}[name]
    assert len(set(c.ids)) == len(c)


@pytest.mark.parametrize(
    "name", ["../A4", "A4/../c172p", "..", "a/b", "a\\b", "/etc", "./A4", "~/A4"]
)
def test_aircraft_names_are_names_not_paths(tmp_path, name):
    path = campaign_file(tmp_path)
    path.write_text(
        path.read_text().replace('aircraft = ["A4", "c172p"]', f"aircraft = [{json.dumps(name)}]")
    )
    with pytest.raises(ConfigError, match="is not an aircraft name"):
        load_campaign(path)


def test_tolerance_files_resolve_from_the_campaign_file_never_absolute(tmp_path, monkeypatch):
    (tmp_path / "tight.toml").write_text('based_on = "part60"\n[channels.q]\npeak_deg = 1.0\n')
    path = campaign_file(tmp_path, tolerances='tolerances = ["tight.toml"]')
    monkeypatch.chdir(tmp_path.parent)  # elsewhere: still found beside the campaign
    camp = load_campaign(path)
    assert {c.labels["tolerance_name"] for c in camp.cases} == {"tight"}
    path.write_text(
        path.read_text().replace('"tight.toml"', json.dumps(str(tmp_path / "tight.toml")))
    )
    with pytest.raises(ConfigError, match="relative to the campaign file"):
        load_campaign(path)


def test_campaign_frequency_manoeuvre_errors(tmp_path):
    from linval.campaign import load_campaign
    from linval.errors import ConfigError

    bad = CAMPAIGN.replace("band = [1.0, 10.0]", "band = [10.0, 1.0]")
    path = tmp_path / "bad.toml"
    path.write_text(textwrap.dedent(bad))
    with pytest.raises(ConfigError, match="band"):
        load_campaign(path)
    path.write_text(textwrap.dedent(CAMPAIGN.replace('shape = "chirp"', 'shape = "doublet"')))
    with pytest.raises(ConfigError, match="chirp, multisine, sinestream"):
        load_campaign(path)


pypdf = pytest.importorskip("pypdf")


def test_lateral_example_campaign_loads():

    spec = load_campaign(ROOT / "examples" / "campaigns" / "lateral.toml")
    assert len(spec.cases) == 12
    assert {c.content["manoeuvre"]["input"] for c in spec.cases} == {"xi", "zeta"}
    assert {c.content["aircraft"] for c in spec.cases} == {"737", "B747", "nelson_navion"}
