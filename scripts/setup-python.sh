# shellcheck shell=bash
# Sourced by test.sh / setup.sh (and scripts/test-python.sh): defines `setup_python`, which makes
# the Python side ready and skips what is already there:
#   * the venv python/.venv (gitignored), from python3 >= 3.9;
#   * maturin, gymnasium, numpy, ray and pytest at the versions pinned below, installed only when
#     missing or at another version;
#   * the `pushwork` wheel (abi3, one wheel for CPython 3.9+) built with maturin into
#     target/wheels (python/ is a member of the root Cargo workspace: one target/, one Cargo.lock)
#     and installed into the venv when it changed.
# After it, $PUSHWORK_PY is the venv's python. PUSHWORK_PY_NO_RAY=1 leaves ray out (the Ray grid
# tests then skip when run alone, and fail under ./test.sh, which sets PUSHWORK_NO_SKIP=1).

PUSHWORK_PY_PINS=(maturin==1.16.0 gymnasium==1.4.0 numpy==2.4.6 pytest==9.2.0)
PUSHWORK_PY_RAY_PIN=ray==2.61.0

setup_python() {
  local root
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  local venv="$root/python/.venv"
  local py="$venv/bin/python"
  export PATH="$HOME/.cargo/bin:$PATH"
  if ! "$py" -c 'import sys; assert sys.version_info >= (3, 9)' 2>/dev/null; then
    local base
    base="$(command -v python3 || true)"
    if [ -z "$base" ] || ! "$base" -c 'import sys; assert sys.version_info >= (3, 9)'; then
      echo "setup_python: needs python3 >= 3.9 on PATH (Debian: apt-get install python3 python3-venv; elsewhere python.org's installer)" >&2
      return 1
    fi
    echo "setup_python: creating $venv"
    rm -rf "$venv"
    "$base" -m venv "$venv" || { echo "setup_python: python3 -m venv failed (Debian: apt-get install python3-venv)" >&2; return 1; }
  fi
  local pins=("${PUSHWORK_PY_PINS[@]}")
  [ "${PUSHWORK_PY_NO_RAY:-0}" = 1 ] || pins+=("$PUSHWORK_PY_RAY_PIN")
  local missing
  missing="$("$py" - "${pins[@]}" <<'PY'
import sys
from importlib import metadata
for pin in sys.argv[1:]:
    name, want = pin.split("==")
    try:
        have = metadata.version(name)
    except metadata.PackageNotFoundError:
        have = None
    if have != want:
        print(pin)
PY
)"
  if [ -n "$missing" ]; then
    echo "setup_python: installing $(echo "$missing" | tr '\n' ' ')"
    # shellcheck disable=SC2086
    "$py" -m pip install --disable-pip-version-check -q $missing || return 1
  fi
  # Build the wheel (cargo is incremental; nothing to do takes a few seconds) and install it when it changed.
  local wheels="$root/target/wheels"
  mkdir -p "$wheels"
  local log="$root/target/maturin-build.log"
  if ! (cd "$root/python" && nice -n 10 "$venv/bin/maturin" build --release --locked --out "$wheels" >"$log" 2>&1); then
    tail -n 40 "$log" >&2
    echo "setup_python: maturin build failed (log: $log)" >&2
    return 1
  fi
  local wheel
  wheel="$(ls -t "$wheels"/pushwork-*-abi3-*.whl | head -n1)"
  local sum stamp="$venv/.pushwork-wheel.sha256"
  sum="$(sha256sum "$wheel" | cut -d' ' -f1)"
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$sum" ] || ! "$py" -c 'import pushwork' 2>/dev/null; then
    "$py" -m pip install --disable-pip-version-check -q --force-reinstall --no-deps "$wheel" || return 1
    echo "$sum" >"$stamp"
    echo "setup_python: installed $(basename "$wheel")"
  fi
  export PUSHWORK_PY="$py"
}
