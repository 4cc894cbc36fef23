#!/usr/bin/env bash
# The Python package's tests: sets up the venv and the wheel (scripts/setup-python.sh), lints the
# extension crate (python/, a member of the root workspace but not a default one), builds the
# native CLI the tests compare against, then runs pytest on python/tests. Run from anywhere:
#   scripts/test-python.sh [pytest args...]
# A test whose prerequisite (Ray, the CLI) is missing skips; with PUSHWORK_NO_SKIP=1 (./test.sh
# sets it) it fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/setup-python.sh
source "$root/scripts/setup-python.sh"
setup_python
export PATH="$HOME/.cargo/bin:$PATH"
(cd "$root" && PYO3_PYTHON="$PUSHWORK_PY" nice -n 10 cargo clippy --locked --quiet -p pushwork-python --all-targets -- -D warnings)
(cd "$root" && nice -n 10 cargo build --release --locked --quiet --bin pushwork)
export PUSHWORK_BIN="$root/target/release/pushwork"
export RAY_USAGE_STATS_ENABLED=0
cd "$root/python"
exec "$PUSHWORK_PY" -m pytest -q -p no:cacheprovider tests "$@"
