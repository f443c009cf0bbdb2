"""Durable writes (linval.campaign.durable): atomic replacement, fsync before the
rename and of the directory after, files that follow the umask.

These use the fake runners of tests/helpers/campaign_fakes.py (python-control models, no
JSBSim), so they test the batch machinery itself; tests/jsbsim/campaign/ runs the real one.
"""

from __future__ import annotations

import os
import stat

import pyarrow as pa
import pytest

from linval.campaign import load_campaign
from linval.campaign import store as store_mod
from tests.helpers.campaign_fakes import campaign_file, run

pytestmark = pytest.mark.usefixtures("fakes_on_pythonpath")


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "summary.parquet"
    one = pa.table({"a": [1]})
    store_mod.atomic_write_batches(path, one.schema, [one])
    before = path.read_bytes()

    def broken():
        yield pa.table({"a": [2]})  # a first row group written, then the "kill"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        store_mod.atomic_write_batches(path, one.schema, broken())
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.parquet"]


# -- files -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_files_follow_the_umask(tmp_path, mask):
    old = os.umask(mask)
    try:
        camp = load_campaign(campaign_file(tmp_path, aircraft=("A4",), elevator=("1deg",)))
        res = run(camp, tmp_path / "out", workers=1)
    finally:
        os.umask(old)
    files = [
        res.summary_path,
        res.out_dir / "manifest.json",
        *(res.out_dir / "cases").iterdir(),
        *(res.out_dir / "histories").iterdir(),
    ]
    modes = {stat.S_IMODE(p.stat().st_mode) for p in files}
    assert modes == {0o666 & ~mask}  # before: 0600 whatever the umask


def test_atomic_writes_fsync_the_file_before_the_rename_and_the_directory_after(
    tmp_path, monkeypatch
):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        calls.append(("fsync", stat.S_ISDIR(os.fstat(fd).st_mode)))
        real_fsync(fd)

    def replace(a, b):
        calls.append(("replace", None))
        real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    store_mod.atomic_write_bytes(tmp_path / "x.json", b"{}")
    assert calls == [("fsync", False), ("replace", None), ("fsync", True)]
