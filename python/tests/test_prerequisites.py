"""A missing prerequisite fails under ./test.sh instead of skipping: pytest runs a test that needs
it, with it hidden, once alone (it skips, saying what to install) and once with PUSHWORK_NO_SKIP=1,
as ./test.sh and CI run (it fails with the same words)."""

import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


def run_hidden(test, no_skip, **env):
    e = {k: v for k, v in os.environ.items() if k != "PUSHWORK_NO_SKIP"}
    e.update(env)
    if no_skip:
        e["PUSHWORK_NO_SKIP"] = "1"
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rs", test],
        cwd=HERE, env=e, capture_output=True, text=True, timeout=300,
    )


def assert_skipped_or_failed(r, no_skip, message):
    """Alone: exit 0, one test skipped; under PUSHWORK_NO_SKIP=1: a failing exit, one error. Both
    say `message`."""
    out = r.stdout + r.stderr
    assert message in out, out
    if no_skip:
        assert r.returncode != 0 and "1 error" in out, out
    else:
        assert r.returncode == 0 and "1 skipped" in out, out


@pytest.mark.parametrize("no_skip", [False, True])
def test_a_hidden_ray_skips_alone_and_fails_under_test_sh(tmp_path, no_skip):
    # A `ray` package first on the path that cannot be imported hides the installed one.
    (tmp_path / "ray").mkdir()
    (tmp_path / "ray" / "__init__.py").write_text("raise ImportError('ray hidden by the test')\n")
    path = os.pathsep.join([str(tmp_path)] + [p for p in [os.environ.get("PYTHONPATH")] if p])
    r = run_hidden("test_grid.py::test_ray_grid_is_byte_identical_to_the_local_run", no_skip,
                   PYTHONPATH=path)
    assert_skipped_or_failed(r, no_skip, "Ray is missing: `pip install ray==2.61.0`")


@pytest.mark.parametrize("no_skip", [False, True])
def test_a_missing_cli_skips_alone_and_fails_under_test_sh(tmp_path, no_skip):
    r = run_hidden("test_train.py::test_train_writes_the_cli_files_byte_for_byte", no_skip,
                   PUSHWORK_BIN=str(tmp_path / "no-such-pushwork"))
    assert_skipped_or_failed(r, no_skip, "is missing: run `cargo build --release --bin pushwork`")
