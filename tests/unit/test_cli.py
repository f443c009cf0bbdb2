"""The command line (linval.cli): hostile and mistaken inputs, --help, what it imports.

Every bad input is refused with exit status 2 (or a LinvalError from the Python API), one
line on stderr, no traceback, and nothing written where nothing should be. Issue 18 found 30
of 212 bad inputs giving a traceback. This suite keeps that at zero over campaign files (each
mutation of a valid file), command lines of ``run``, ``status``, ``report`` and the other
commands, and the Python API. The campaigns use the fake runner of
tests/helpers/campaign_fakes.py (no JSBSim), so the suite runs in seconds.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

import pytest

from linval import cli
from linval.campaign import ResultStore, campaign_from_mapping, load_campaign, run_campaign
from linval.campaign import dask as ex_mod
from linval.campaign.histories import read_histories
from linval.cli import build_parser, main
from linval.errors import LinvalError
from tests.helpers import ROOT
from tests.helpers.cli import _run

VALID = textwrap.dedent("""\
    [campaign]
    name = "fuzz"
    runner = "tests.helpers.campaign_fakes:run_case"
    duration = 10.0

    [conditions.low]
    altitude_ft = 5000
    mach = 0.5

    [manoeuvres.doublet]
    input = "elevator"
    shape = "doublet"

    [manoeuvres.step]
    input = "throttle"
    shape = "step"

    [[matrix]]
    aircraft = ["A4"]
    conditions = ["low"]
    manoeuvres = ["doublet", "step"]
    amplitudes = { elevator = ["1deg"], throttle = ["2%"] }
    """)


def sub(old: str, new: str):
    def f(text: str) -> str:
        assert old in text, old
        return text.replace(old, new, 1)

    return f


def add(line: str, after: str = "[campaign]\n"):
    return sub(after, after + line + "\n")


#: Mutations of VALID, each a mistake a user could make (or a hostile file).
CAMPAIGN_MUTATIONS = {
    # whole file
    "empty": lambda t: "",
    "not-toml": lambda t: "this is not toml = = =",
    "binary-junk": lambda t: "\x00\x01\x02",
    "only-comment": lambda t: "# nothing\n",
    "no-campaign-table": lambda t: t.replace("[campaign]\n", "[campaing]\n"),
    "unknown-section": add("[extra]\nx = 1", after=VALID.splitlines()[-1] + "\n"),
    "campaign-not-table": lambda t: "campaign = 5\n" + t.split("\n", 5)[-1],
    # [campaign]
    "no-name": sub('name = "fuzz"\n', ""),
    "name-empty": sub('name = "fuzz"', 'name = ""'),
    "name-number": sub('name = "fuzz"', "name = 5"),
    "name-path": sub('name = "fuzz"', 'name = "../escape"'),
    "name-slash": sub('name = "fuzz"', 'name = "a/b"'),
    "name-space": sub('name = "fuzz"', 'name = "a b"'),
    "unknown-campaign-key": add("nme = 1"),
    "kind-bad": add('kind = "validation"'),
    "kind-number": add("kind = 1"),
    "combine-bad": add('combine = "cross"'),
    "runner-no-colon": sub(
        'runner = "tests.helpers.campaign_fakes:run_case"', 'runner = "os.system"'
    ),
    "runner-bad-chars": sub(
        'runner = "tests.helpers.campaign_fakes:run_case"', 'runner = "os:system; rm -rf"'
    ),
    "runner-missing-module": sub("tests.helpers.campaign_fakes:run_case", "no_such_module_xyz:f"),
    "runner-missing-function": sub(
        "tests.helpers.campaign_fakes:run_case", "tests.helpers.campaign_fakes:nope"
    ),
    "runner-not-callable": sub(
        "tests.helpers.campaign_fakes:run_case", "tests.helpers.campaign_fakes:DT"
    ),
    "duration-zero": sub("duration = 10.0", "duration = 0"),
    "duration-negative": sub("duration = 10.0", "duration = -5"),
    "duration-huge": sub("duration = 10.0", "duration = 1e9"),
    "duration-string": sub("duration = 10.0", 'duration = "10 s"'),
    "duration-nan": sub("duration = 10.0", "duration = nan"),
    "duration-inf": sub("duration = 10.0", "duration = inf"),
    "duration-bool": sub("duration = 10.0", "duration = true"),
    "dt-zero": add("dt = 0"),
    "dt-negative": add("dt = -0.01"),
    "dt-huge": add("dt = 5.0"),
    "dt-string": add('dt = "fast"'),
    "timeout-zero": add("timeout_s = 0"),
    "timeout-negative": add("timeout_s = -1"),
    "timeout-string": add('timeout_s = "1 min"'),
    "description-number": add("description = 5"),
    "tolerance-unknown": add('tolerance = "part61"'),
    "tolerance-number": add("tolerance = 7"),
    # [conditions]
    "no-conditions": lambda t: t.replace("[conditions.low]\naltitude_ft = 5000\nmach = 0.5\n", ""),
    "condition-not-table": sub(
        "[conditions.low]\naltitude_ft = 5000\nmach = 0.5\n", "[conditions]\nlow = 5\n"
    ),
    "altitude-missing": sub("altitude_ft = 5000\n", ""),
    "altitude-typo": sub("altitude_ft = 5000", "altitude = 5000"),
    "altitude-negative": sub("altitude_ft = 5000", "altitude_ft = -5"),
    "altitude-huge": sub("altitude_ft = 5000", "altitude_ft = 200000"),
    "altitude-string": sub("altitude_ft = 5000", 'altitude_ft = "5000ft"'),
    "altitude-nan": sub("altitude_ft = 5000", "altitude_ft = nan"),
    "altitude-list": sub("altitude_ft = 5000", "altitude_ft = [5000]"),
    "mach-zero": sub("mach = 0.5", "mach = 0"),
    "mach-negative": sub("mach = 0.5", "mach = -0.5"),
    "mach-huge": sub("mach = 0.5", "mach = 9"),
    "mach-string": sub("mach = 0.5", 'mach = "fast"'),
    "two-speeds": sub("mach = 0.5", "mach = 0.5\nkcas = 250"),
    "no-speed": sub("mach = 0.5\n", ""),
    "kcas-negative": sub("mach = 0.5", "kcas = -100"),
    "ktas-huge": sub("mach = 0.5", "ktas = 1e6"),
    "gamma-steep": sub("mach = 0.5", "mach = 0.5\ngamma_deg = 45"),
    "gamma-string": sub("mach = 0.5", 'mach = 0.5\ngamma_deg = "up"'),
    "gear-bad": sub("mach = 0.5", 'mach = 0.5\ngear = "sideways"'),
    "gear-bool": sub("mach = 0.5", "mach = 0.5\ngear = true"),
    "flaps-over": sub("mach = 0.5", "mach = 0.5\nflaps = 2"),
    "flaps-negative": sub("mach = 0.5", "mach = 0.5\nflaps = -0.1"),
    "fuel-freeze-string": sub("mach = 0.5", 'mach = 0.5\nfuel_freeze = "yes"'),
    "condition-unknown-key": sub("mach = 0.5", "mach = 0.5\nweight = 10000"),
    # [manoeuvres]
    "no-manoeuvres": lambda t: (
        t.split("[manoeuvres.doublet]")[0] + "[[matrix]]" + t.split("[[matrix]]")[1]
    ),
    "input-missing": sub('input = "elevator"\n', ""),
    "input-bad": sub('input = "elevator"', 'input = "rudder"'),
    "input-number": sub('input = "elevator"', "input = 1"),
    "shape-missing": sub('shape = "doublet"\n', ""),
    "shape-bad": sub('shape = "doublet"', 'shape = "sine"'),
    "shape-number": sub('shape = "doublet"', "shape = 3"),
    "start-negative": sub('shape = "doublet"', 'shape = "doublet"\nstart = -1'),
    "start-string": sub('shape = "doublet"', 'shape = "doublet"\nstart = "soon"'),
    "start-after-end": sub('shape = "doublet"', 'shape = "doublet"\nstart = 50'),
    "width-string": sub('shape = "doublet"', 'shape = "doublet"\nwidth = "wide"'),
    "manoeuvre-duration-zero": sub('shape = "doublet"', 'shape = "doublet"\nduration = 0'),
    "manoeuvre-unknown-key": sub('shape = "doublet"', 'shape = "doublet"\namplitude = 1'),
    # [[matrix]]
    "no-matrix": lambda t: t.split("[[matrix]]")[0],
    "matrix-number": lambda t: t.split("[[matrix]]")[0] + "matrix = 5\n",
    "matrix-empty-list": lambda t: t.split("[[matrix]]")[0] + "matrix = []\n",
    "matrix-unknown-key": sub('conditions = ["low"]', 'conditions = ["low"]\nrepeat = 2'),
    "aircraft-missing": sub('aircraft = ["A4"]\n', ""),
    "aircraft-empty": sub('aircraft = ["A4"]', "aircraft = []"),
    "aircraft-number": sub('aircraft = ["A4"]', "aircraft = [4]"),
    "aircraft-unknown": sub('aircraft = ["A4"]', 'aircraft = ["A5"]'),
    "aircraft-dotdot": sub('aircraft = ["A4"]', 'aircraft = ["../A4"]'),
    "aircraft-abs": sub('aircraft = ["A4"]', 'aircraft = ["/usr/share/A4"]'),
    "aircraft-nested": sub('aircraft = ["A4"]', 'aircraft = ["A4/../c172p"]'),
    "aircraft-backslash": sub('aircraft = ["A4"]', 'aircraft = ["..\\\\A4"]'),
    "aircraft-empty-name": sub('aircraft = ["A4"]', 'aircraft = [""]'),
    "conditions-unknown": sub('conditions = ["low"]', 'conditions = ["high"]'),
    "conditions-empty": sub('conditions = ["low"]', "conditions = []"),
    "manoeuvres-unknown": sub('manoeuvres = ["doublet", "step"]', 'manoeuvres = ["pulse"]'),
    "manoeuvres-missing": sub('manoeuvres = ["doublet", "step"]\n', ""),
    "amplitudes-missing": sub('amplitudes = { elevator = ["1deg"], throttle = ["2%"] }\n', ""),
    "amplitude-zero": sub('"1deg"', '"0deg"'),
    "amplitude-zero-number": sub('"1deg"', "0"),
    "amplitude-bad-unit": sub('"1deg"', '"1parsec"'),
    "amplitude-huge": sub('"1deg"', '"90deg"'),
    "amplitude-nan": sub('"1deg"', "nan"),
    "amplitude-bool": sub('"1deg"', "true"),
    "amplitude-throttle-over": sub('"2%"', '"250%"'),
    "amplitude-throttle-deg": sub('"2%"', '"2deg"'),
    "amplitude-input-unknown": sub("throttle = [", "rudder = ["),
    "amplitudes-missing-input": sub(', throttle = ["2%"]', ""),
    "tolerance-file-missing": sub(
        'conditions = ["low"]', 'conditions = ["low"]\ntolerances = ["nope.toml"]'
    ),
    "tolerance-file-absolute": sub(
        'conditions = ["low"]', 'conditions = ["low"]\ntolerances = ["/etc/tight.toml"]'
    ),
    "tolerance-file-home": sub(
        'conditions = ["low"]', 'conditions = ["low"]\ntolerances = ["~/tight.toml"]'
    ),
    "tolerances-unknown-name": sub(
        'conditions = ["low"]', 'conditions = ["low"]\ntolerances = ["tighter"]'
    ),
    "zip-unequal": sub('conditions = ["low"]', 'conditions = ["low"]\ncombine = "zip"')
    and (
        lambda t: sub(
            'amplitudes = { elevator = ["1deg"]',
            'amplitudes = { elevator = ["1deg", "2deg", "3deg"]',
        )(sub('conditions = ["low"]', 'conditions = ["low"]\ncombine = "zip"')(t))
    ),
    "combine-block-bad": sub('conditions = ["low"]', 'conditions = ["low"]\ncombine = "all"'),
    # sweeps
    "sweep-without-kind": add(
        '[sweep]\namplitudes = ["1deg"]', after=VALID.splitlines()[-1] + "\n"
    ),
    "kind-sweep-without-table": add('kind = "sweep"'),
    # tolerance tables
    "tolerance-table-not-table": add(
        "[tolerances]\ntight = 5", after=VALID.splitlines()[-1] + "\n"
    ),
}


def _tree(root: Path) -> dict[str, tuple[int, int]]:
    """Every file and directory under ``root`` with its size and mtime."""
    out = {}
    for p in sorted(root.rglob("*")):
        st = p.lstat()
        out[str(p.relative_to(root))] = (st.st_size if p.is_file() else -1, st.st_mtime_ns)
    return out


def refused(argv: list[str], capsys, root: Path, *, rc: int = 2) -> str:
    """Run the CLI; assert exit 2, one line on stderr, no traceback, nothing written."""
    before = _tree(root)
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    out, err = capsys.readouterr()
    assert code == rc, (argv, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, (argv, err)
    assert "Traceback" not in out + err, err
    assert "error:" in lines[0], err
    assert _tree(root) == before, f"{argv} wrote something"
    return lines[0]


@pytest.fixture(autouse=True)
def _fakes(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setattr(ex_mod, "DASK_CONNECT_TIMEOUT", "1s")


def _write(tmp_path: Path, text: str | bytes, name: str = "c.toml") -> Path:
    d = tmp_path / "in"
    d.mkdir(exist_ok=True)
    path = d / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


@pytest.mark.parametrize("name", sorted(CAMPAIGN_MUTATIONS))
def test_bad_campaign_file_is_refused_by_run(name, tmp_path, capsys):
    path = _write(tmp_path, CAMPAIGN_MUTATIONS[name](VALID))
    line = refused(
        ["run", "--allow-runner", str(path), "--out", str(tmp_path / "out"), "--quiet"],
        capsys,
        tmp_path,
    )
    assert str(path) in line or "campaign" in line


@pytest.mark.parametrize("name", sorted(CAMPAIGN_MUTATIONS))
def test_bad_campaign_mapping_is_refused_by_the_python_api(name, tmp_path):
    text = CAMPAIGN_MUTATIONS[name](VALID)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        pytest.skip("not TOML: covered by the file test")
    before = _tree(tmp_path)
    with pytest.raises(LinvalError):
        camp = campaign_from_mapping(data, base_dir=tmp_path)
        # accepted by the spec: refused when run (a runner that does not resolve)
        run_campaign(camp, tmp_path / "out", progress=False, allow_runner=True)
    assert _tree(tmp_path) == before


def test_the_valid_campaign_runs(tmp_path, capsys):
    """The base of the mutations is itself valid: each refusal is due to its mutation."""
    path = _write(tmp_path, VALID)
    assert cli.main(
        [
            "run",
            "--allow-runner",
            str(path),
            "--out",
            str(tmp_path / "out"),
            "--quiet",
            "--workers",
            "1",
        ]
    ) in (0, 1)
    assert (tmp_path / "out" / "summary.parquet").is_file()


RAW_FILES = {
    "invalid-utf8": VALID.encode().replace(b'"fuzz"', b'"fu\xffzz"'),
    "latin1-comment": b"# caf\xe9\n" + VALID.encode(),
    "utf16": VALID.encode("utf-16"),
    "nul-bytes": b"\x00" * 64,
}


@pytest.mark.parametrize("name", sorted(RAW_FILES))
def test_undecodable_campaign_file(name, tmp_path, capsys):
    path = _write(tmp_path, RAW_FILES[name])
    refused(["run", "--allow-runner", str(path), "--out", str(tmp_path / "out")], capsys, tmp_path)


@pytest.fixture
def campaign(tmp_path):
    return _write(tmp_path, VALID)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A small finished results directory (shared read-only by the tests below)."""
    root = tmp_path_factory.mktemp("store")
    path = root / "c.toml"
    path.write_text(VALID)
    import sys

    sys.path.insert(0, str(ROOT))
    try:
        run_campaign(
            load_campaign(path), root / "out", workers=1, progress=False, allow_runner=True
        )
    finally:
        sys.path.remove(str(ROOT))
    return root / "out"


RUN_ARGS = {
    "workers-zero": ["--workers", "0"],
    "workers-negative": ["--workers", "-2"],
    "workers-word": ["--workers", "two"],
    "workers-float": ["--workers", "1.5"],
    "timeout-zero": ["--case-timeout", "0"],
    "timeout-negative": ["--case-timeout", "-3"],
    "timeout-nan": ["--case-timeout", "nan"],
    "timeout-word": ["--case-timeout", "soon"],
    "retry-without-resume": ["--retry-failed"],
    "resume-and-force": ["--resume", "--force"],
    "scheduler-not-address": ["--scheduler", "notanaddress"],
    "scheduler-empty": ["--scheduler", ""],
    "scheduler-no-port-scheme": ["--scheduler", "127.0.0.1:8786"],
    "scheduler-path": ["--scheduler", "tcp://host/path"],
    "scheduler-spaces": ["--scheduler", "tcp://a b:1"],
    "scheduler-unreachable": ["--scheduler", "tcp://127.0.0.1:1"],
    "unknown-option": ["--fast"],
    "no-allow-runner": None,  # the fake runner is not declared by any installed package
}


@pytest.mark.parametrize("name", sorted(RUN_ARGS))
def test_bad_run_options(name, campaign, tmp_path, capsys):
    extra = RUN_ARGS[name]
    argv = ["run", str(campaign), "--out", str(tmp_path / "out"), "--quiet"]
    argv += ["--allow-runner", *extra] if extra is not None else []
    refused(argv, capsys, tmp_path)


def test_run_out_is_a_file(campaign, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    refused(["run", "--allow-runner", str(campaign), "--out", str(f)], capsys, tmp_path)
    refused(["run", "--allow-runner", str(campaign), "--out", str(f / "sub")], capsys, tmp_path)


@pytest.mark.parametrize("what", ["missing", "directory", "empty-name"])
def test_run_campaign_path_is_not_a_file(what, tmp_path, capsys):
    path = {"missing": str(tmp_path / "nope.toml"), "directory": str(tmp_path), "empty-name": ""}[
        what
    ]
    refused(["run", "--allow-runner", path, "--out", str(tmp_path / "out")], capsys, tmp_path)


def test_run_without_resume_on_results_and_other_runner(store, tmp_path, capsys):
    path = _write(tmp_path, VALID)
    root = store.parent
    refused(["run", "--allow-runner", str(path), "--out", str(store)], capsys, root)
    other = _write(tmp_path, VALID.replace("fakes:run_case", "fakes:slow"), "o.toml")
    refused(["run", "--allow-runner", str(other), "--out", str(store), "--resume"], capsys, root)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in read-only directories")
def test_read_only_out_and_store(store, tmp_path, capsys):  # pragma: no cover - not as root
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    path = _write(tmp_path, VALID)
    try:
        refused(["run", "--allow-runner", str(path), "--out", str(ro / "out")], capsys, tmp_path)
    finally:
        ro.chmod(0o755)


def test_read_only_store_is_refused_in_one_line(store, tmp_path, capsys, monkeypatch):
    """As root nothing is read-only: the kernel's answer is simulated (EROFS on every write)."""
    import errno

    from linval.campaign import durable

    def refuse(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system", str(store / "x"))

    monkeypatch.setattr(durable.tempfile, "mkstemp", refuse)
    path = _write(tmp_path, VALID)
    files = {p: p.stat().st_size for p in store.rglob("*") if p.is_file()}
    line = refused(
        ["run", "--allow-runner", str(path), "--out", str(store), "--resume"], capsys, tmp_path
    )
    assert "Read-only file system" in line
    assert {p: p.stat().st_size for p in store.rglob("*") if p.is_file()} == files


def test_report_into_an_unwritable_place_is_one_line(store, tmp_path, capsys, monkeypatch):
    """As root nothing is read-only: PdfPages is made to meet what a read-only store gives."""
    from linval.report import pdf

    def refuse(path, **kw):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(pdf, "PdfPages", refuse)
    line = refused(["report", str(store), "--no-models", "--no-png"], capsys, tmp_path)
    assert "Permission denied" in line


STATUS_ARGS = {
    "missing-dir": lambda tmp, store: [str(tmp / "nope")],
    "a-file": lambda tmp, store: [str(_write(tmp, "x", "f.txt"))],
    "not-a-store": lambda tmp, store: [str(tmp)],
    "unknown-option": lambda tmp, store: [str(store), "--fast"],
    "no-dir": lambda tmp, store: [],
}


@pytest.mark.parametrize("name", sorted(STATUS_ARGS))
def test_bad_status(name, store, tmp_path, capsys):
    argv = ["status", *STATUS_ARGS[name](tmp_path, store)]
    refused(argv, capsys, tmp_path)


REPORT_ARGS = {
    "missing-dir": lambda tmp, store: [str(tmp / "nope")],
    "not-a-store": lambda tmp, store: [str(tmp)],
    "worst-negative": lambda tmp, store: [str(store), "--worst", "-1"],
    "worst-word": lambda tmp, store: [str(store), "--worst", "many"],
    "nothing": lambda tmp, store: [str(store), "--no-pdf", "--no-png"],
    "pdf-missing-dir": lambda tmp, store: [str(store), "--pdf", str(tmp / "no/such/dir/r.pdf")],
    "pdf-is-dir": lambda tmp, store: [str(store), "--pdf", str(tmp)],
    "png-dir-is-file": lambda tmp, store: [str(store), "--png-dir", str(_write(tmp, "x", "f.png"))],
    "empty-store": lambda tmp, store: [str(_empty_store(tmp))],
}


def _empty_store(tmp: Path) -> Path:
    d = tmp / "in" / "empty"
    (d / "cases").mkdir(parents=True)
    return d


@pytest.mark.parametrize("name", sorted(REPORT_ARGS))
def test_bad_report(name, store, tmp_path, capsys):
    argv = ["report", *REPORT_ARGS[name](tmp_path, store), "--no-models"]
    before = _tree(store)
    refused(argv, capsys, tmp_path)
    assert _tree(store) == before


OTHER_COMMANDS = {
    "tf-digits-negative": ["tf", "examples/f104_example58.toml", "--digits", "-3"],
    "tf-digits-zero": ["tf", "examples/f104_example58.toml", "--digits", "0"],
    "tf-missing-file": ["tf", "no/such/model.toml"],
    "tf-not-toml": ["tf", "README.md"],
    "no-command-option": ["--bogus"],
    "unknown-command": ["frobnicate"],
    "validate-png-missing-dir": [
        "validate",
        "A4",
        "--altitude",
        "15000",
        "--mach",
        "0.7",
        "--amplitude",
        "1deg",
        "--png",
        "no/dir/x.png",
    ],
    "trim-unknown-aircraft": ["trim", "A5", "--altitude", "1000", "--mach", "0.3"],
    "trim-negative-altitude": ["trim", "A4", "--altitude", "-100", "--mach", "0.3"],
    "trim-two-speeds": ["trim", "A4", "--altitude", "1000", "--mach", "0.3", "--kcas", "200"],
}


@pytest.mark.parametrize("name", sorted(OTHER_COMMANDS))
def test_bad_other_commands(name, tmp_path, capsys):
    root = ROOT
    argv = [
        a if not a.startswith(("examples/", "README")) else str(root / a)
        for a in OTHER_COMMANDS[name]
    ]
    refused(argv, capsys, tmp_path)


def test_jsbsim_model_out_is_a_file(tmp_path, capsys):
    root = ROOT
    tables = sorted((root / "examples" / "derivatives").glob("*.toml"))
    if not tables:
        pytest.skip("no derivative tables shipped")
    f = tmp_path / "afile"
    f.write_text("x")
    refused(["jsbsim-model", str(tables[0]), "--out", str(f)], capsys, tmp_path)


def test_pytest_check_file_with_defaults_array(pytester):
    pytester.makefile(
        ".toml",
        linval_checks=(
            '[[defaults]]\naircraft = "A4"\n[[check]]\nname = "a"\naltitude_ft = 1000\n'
        ),
    )
    res = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    text = res.stdout.str() + res.stderr.str()
    assert "defaults: must be a table" in text
    assert "TypeError" not in text and "ValueError" not in text


API_CALLS = {
    "load-missing": lambda tmp, camp: load_campaign(tmp / "nope.toml"),
    "load-directory": lambda tmp, camp: load_campaign(tmp),
    "mapping-not-mapping": lambda tmp, camp: campaign_from_mapping([1, 2]),
    "mapping-empty": lambda tmp, camp: campaign_from_mapping({}),
    "workers-zero": lambda tmp, camp: run_campaign(
        camp, tmp / "o", workers=0, progress=False, allow_runner=True
    ),
    "workers-negative": lambda tmp, camp: run_campaign(
        camp, tmp / "o", workers=-1, progress=False, allow_runner=True
    ),
    "resume-and-force": lambda tmp, camp: run_campaign(
        camp, tmp / "o", resume=True, force=True, progress=False, allow_runner=True
    ),
    "scheduler-garbage": lambda tmp, camp: run_campaign(
        camp, tmp / "o", scheduler="x y", progress=False, allow_runner=True
    ),
    "timeout-zero": lambda tmp, camp: run_campaign(
        camp, tmp / "o", case_timeout=0, progress=False, allow_runner=True
    ),
    "timeout-nan": lambda tmp, camp: run_campaign(
        camp, tmp / "o", case_timeout=float("nan"), progress=False, allow_runner=True
    ),
    "runner-not-allowed": lambda tmp, camp: run_campaign(camp, tmp / "o", progress=False),
    "out-is-file": lambda tmp, camp: run_campaign(
        camp, _write(tmp, "x", "f"), progress=False, allow_runner=True
    ),
    "histories-missing": lambda tmp, camp: read_histories(tmp / "nope.parquet"),
    "histories-not-parquet": lambda tmp, camp: read_histories(_write(tmp, "x", "h.parquet")),
    "record-missing": lambda tmp, camp: ResultStore(tmp).read_record("0" * 16),
    "manifest-damaged": lambda tmp, camp: (
        _write(tmp, "{", "m"),
        ResultStore(tmp / "in").manifest_path.write_text("{"),
        ResultStore(tmp / "in").read_manifest(),
    ),
}


@pytest.mark.parametrize("name", sorted(API_CALLS))
def test_bad_python_api_calls_raise_linval_errors(name, tmp_path):
    camp = campaign_from_mapping(tomllib.loads(VALID), base_dir=tmp_path)
    with pytest.raises(LinvalError) as info:
        API_CALLS[name](tmp_path, camp)
    assert "\n" not in str(info.value)


def test_fuzz_suite_counts_at_least_150_bad_inputs():
    """The number docs/campaigns.md quotes (``what survives what``)."""
    n = (
        2 * len(CAMPAIGN_MUTATIONS)
        + len(RAW_FILES)
        + len(RUN_ARGS)
        + 2
        + 3
        + 2
        + len(STATUS_ARGS)
        + len(REPORT_ARGS)
        + len(OTHER_COMMANDS)
        + 1
        + 1
        + 1
        + len(API_CALLS)
    )
    assert n >= 150
    print(json.dumps({"bad_inputs": n}))


@pytest.mark.usefixtures("no_user_aircraft")
def test_a_missing_aircraft_path_is_a_one_line_error(capsys, tmp_path):
    code, _, err = _run(capsys, "aircraft", "--aircraft-path", str(tmp_path / "nope"))
    assert code == 2 and "is not a directory" in err and len(err.strip().splitlines()) == 1


# -- start-up -------------------------------------------------------------------------------------
@pytest.mark.usefixtures("no_user_aircraft")
def test_pytest_plugin_and_help_import_neither_numpy_nor_jsbsim():
    code = (
        "import sys, linval.pytest_plugin\n"
        "from linval.cli import build_parser\n"
        "build_parser().format_help()\n"
        "heavy = [m for m in ('numpy', 'jsbsim', 'control', 'scipy', 'pandas', "
        "'matplotlib', 'pyarrow') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


@pytest.mark.usefixtures("no_user_aircraft")
def test_help_states_each_default_once():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.choices and isinstance(a.choices, dict))
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "(default: None)" not in text, name
        for action in p._actions:
            help_text = p.formatter_class(prog="x")._get_help_string(action)
            n = help_text.lower().count("default")
            assert n <= 1 or "default:" in help_text.lower(), (name, action.dest, help_text)
    tf = sub.choices["tf"].format_help()
    assert "(default 5)" in tf and "default: 5" not in tf


@pytest.mark.usefixtures("no_user_aircraft")
def test_sweep_help_states_the_real_point_limit():
    from linval.commands import validate as cmd
    from linval.inputs import MAX_SWEEP_POINTS

    assert cmd._MAX_SWEEP_POINTS == MAX_SWEEP_POINTS


def test_cli_linearize_errors(capsys):
    assert main(["linearize", "A44", "--altitude", "15000", "--mach", "0.7"]) == 2
    assert "'A4'" in capsys.readouterr().err
    assert main(["linearize", "A4", "--altitude", "-5", "--mach", "0.7"]) == 2
    assert "altitude" in capsys.readouterr().err


def test_cli_errors_are_one_line(capsys):
    rc = main(["validate", "A44", "--altitude", "15000", "--mach", "0.7", "--amplitude", "0.1deg"])
    err = capsys.readouterr().err
    assert rc == 2 and "A4" in err and "Traceback" not in err
