"""The aircraft catalogue (linval.nonlinear.catalogue): name resolution, the
search order, what is read from the XML; nothing is loaded into JSBSim.
"""

from __future__ import annotations

import json
import os
import shutil

import pytest

from linval.nonlinear.catalogue import list_aircraft, models_dir, resolve
from linval.paths import AIRCRAFT_PATH_ENV, data_dir


@pytest.mark.usefixtures("no_user_aircraft")
def test_a_folder_of_aircraft_folders_shadows_linval_and_bundled(tmp_path, monkeypatch):
    from linval.nonlinear.catalogue import list_aircraft, resolve

    planes = tmp_path / "planes"
    shutil.copytree(data_dir("jsbsim_models") / "cook_f104", planes / "cook_f104")
    monkeypatch.setenv(AIRCRAFT_PATH_ENV, os.pathsep.join([str(tmp_path / "none"), str(planes)]))
    info = resolve("cook_f104")
    assert info.source == "user" and info.path == str(
        planes.resolve() / "cook_f104" / "cook_f104.xml"
    )
    row = {a.name: a for a in list_aircraft()}["cook_f104"]
    assert row.shadows == (str(data_dir("jsbsim_models") / "cook_f104" / "cook_f104.xml"),)
    # linval's fixed f104 still hides the bundled one
    assert resolve("f104").source == "jsbsim_models"


def test_case_insensitive_match_resolves_to_the_real_name():
    assert resolve("b747").name == "B747"


def test_jsbsim_models_shadow_the_bundled_copies():
    info = {a.name: a for a in list_aircraft()}
    for name in ("f104", "fokker100"):
        assert info[name].source == "jsbsim_models"
        assert info[name].based_on == name
    assert info["A4"].source == "bundled"


def test_models_dir_env_override(tmp_path, monkeypatch):
    monkeypatch.setenv("LINVAL_MODELS", str(tmp_path))
    assert models_dir() == tmp_path.resolve()
    # without linval's fixed copy the bundled f104 is found again
    assert resolve("f104").source == "bundled"


def test_pitch_channel_class_read_from_the_fcs_xml():
    info = {a.name: a.pitch_channel for a in list_aircraft()}
    for direct in ("c172p", "A4", "B747", "737", "f104"):
        assert info[direct] == "direct", (direct, info[direct])
    assert "fly-by-wire" in info["f16"]
    assert "rate-limited" in info["f15"]
    assert "scheduled gain" in info["T38"]
    assert "autopilot" in info["c310"]


def test_aircraft_command_marks_non_direct_pitch_channels(capsys):
    from linval.cli import main

    assert main(["aircraft"]) == 0
    lines = {ln.split()[0]: ln for ln in capsys.readouterr().out.splitlines()[2:] if ln}
    assert "*" not in lines["A4"] and "direct" in lines["A4"]
    assert "*fly-by-wire" in lines["f16"]
    assert "jsbsim_models" in lines["f104"]
    assert main(["aircraft", "--direct", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows and all(r["pitch_channel"] == "direct" for r in rows)
