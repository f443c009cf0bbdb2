"""Manifests (linval.campaign.manifest): versions and aircraft hashes recorded,
conflicts named.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from importlib import metadata

import linval
from linval.campaign import manifest as manifest_mod
from tests.helpers.campaign_fakes import _campaign


def test_directory_hash_sees_content_and_names(tmp_path):
    d = tmp_path / "plane"
    (d / "Engines").mkdir(parents=True)
    (d / "plane.xml").write_text("<fdm_config/>")
    (d / "Engines" / "e.xml").write_text("<engine/>")
    h1 = manifest_mod.hash_directory(d)
    # independent reference: the same recipe written out by hand
    ref = hashlib.sha256()
    for rel in ("Engines/e.xml", "plane.xml"):
        ref.update(rel.encode() + b"\0")
        ref.update(hashlib.sha256((d / rel).read_bytes()).digest())
    assert h1 == {"sha256": ref.hexdigest(), "files": 2}
    (d / "plane.xml").write_text("<fdm_config />")
    h2 = manifest_mod.hash_directory(d)["sha256"]
    assert h2 != h1["sha256"]
    shutil.move(d / "Engines" / "e.xml", d / "Engines" / "f.xml")  # same bytes, new name
    assert manifest_mod.hash_directory(d)["sha256"] != h2


def test_manifest_records_versions_and_aircraft_hashes():
    man = manifest_mod.build_manifest(_campaign())
    assert man["linval"] == linval.__version__
    assert man["jsbsim"] == metadata.version("jsbsim")
    assert set(man["aircraft"]) == {"A4", "c172p"}
    for info in man["aircraft"].values():
        assert info["files"] >= 1 and len(info["sha256"]) == 64
    assert man["campaign"]["cases"] == 2
    json.dumps(man)  # plain JSON


def test_manifest_conflicts_name_what_changed():
    old = manifest_mod.build_manifest(_campaign())
    new = json.loads(json.dumps(old))
    assert manifest_mod.manifest_conflicts(old, new) == []
    new["aircraft"]["A4"]["sha256"] = "0" * 64
    new["jsbsim"] = "9.9.9"
    found = manifest_mod.manifest_conflicts(old, new)
    assert any("jsbsim" in f for f in found) and any("aircraft A4" in f for f in found)
