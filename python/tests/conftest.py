import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def missing(what, install):
    """A prerequisite is missing. Run alone, the test skips; under ./test.sh (which installs every
    prerequisite and sets PUSHWORK_NO_SKIP=1, as CI does) it fails, saying what to install."""
    message = f"{what} is missing: {install}"
    if os.environ.get("PUSHWORK_NO_SKIP") == "1":
        pytest.fail(f"{message} (PUSHWORK_NO_SKIP=1: a missing prerequisite fails)", pytrace=False)
    pytest.skip(message)


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """The native `pushwork` CLI: $PUSHWORK_BIN, else target/release/pushwork (test-python.sh builds it)."""
    path = os.environ.get("PUSHWORK_BIN") or str(ROOT / "target" / "release" / "pushwork")
    if not os.path.exists(path):
        missing(f"the native CLI at {path}", "run `cargo build --release --bin pushwork` (scripts/test-python.sh does)")
    return path


@pytest.fixture(scope="session")
def ray():
    """The `ray` module."""
    try:
        import ray
    except ImportError:
        missing("Ray", "`pip install ray==2.61.0` into the venv (scripts/setup-python.sh installs it)")
    return ray


def shipped_policies():
    d = ROOT / "web" / "policies"
    return sorted(p for p in d.glob("*.json") if p.name != "index.json") if d.exists() else []
