"""The pytest plugin (linval.pytest_plugin): a bad check file is named with its key
and reason at collection.
"""


def test_bad_check_file_names_file_key_and_reason(pytester):
    pytester.makefile(
        ".toml",
        linval_bad='[[check]]\naircraft = "A4"\naltitude = 1000\n'
        'mach = 0.5\namplitude = "0.1deg"\nshap = "doublet"\n',
    )
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    # a bad file is a collection error (exit 2, like linval's own), not a failed check
    result.assert_outcomes(errors=1)
    assert result.ret == 2
    out = result.stdout.str()
    assert "linval_bad.toml: shap: unknown check key 'shap'; did you mean 'shape'" in out
    assert "Traceback" not in out
