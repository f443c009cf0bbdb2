"""Running ``linval``'s command line in-process, as the tests read it."""

from __future__ import annotations

from linval.cli import main


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def _one_line_error(capsys, argv) -> str:
    """Run the command line; assert exit 2 and one line on stderr, no traceback; return it."""
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors (an option typed wrong)
        rc = exc.code
    cap = capsys.readouterr()
    err = cap.err.strip()
    assert rc == 2, (argv, cap.out, err)
    assert "\n" not in err and "Traceback" not in err, err
    return err
