import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """The native `pushwork` CLI: $PUSHWORK_BIN, else target/release/pushwork (test-python.sh builds it)."""
    path = os.environ.get("PUSHWORK_BIN") or str(ROOT / "target" / "release" / "pushwork")
    if not os.path.exists(path):
        pytest.skip(f"no native CLI at {path}: run `cargo build --release --bin pushwork` (scripts/test-python.sh does)")
    return path


def shipped_policies():
    d = ROOT / "web" / "policies"
    return sorted(p for p in d.glob("*.json") if p.name != "index.json") if d.exists() else []
