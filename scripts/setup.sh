# Shared install steps of run.sh and test.sh (sourced). Each step is skipped when already done,
# so a second run starts in seconds. System packages come from Debian's apt-get (as root, or
# through sudo); elsewhere each step says what to install by hand.

# Runs a command as root: directly when root already, else through sudo.
as_root() {
    if [ "$(id -u)" -eq 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo "$@"
    else
        echo "needs root (or sudo) for: $*" >&2
        return 1
    fi
}

setup_rust() {
    if ! command -v cargo >/dev/null 2>&1; then
        echo "cargo is missing: install Rust with rustup (https://rustup.rs) first" >&2
        exit 1
    fi
    # The module's panic locations name each dependency's source file by its path under cargo's
    # registry (/root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/rapier2d-0.36.1/...,
    # 181 of them): written from the crate's own folder on (rapier2d-0.36.1/src/...) they are
    # 10.7 kB less module (docs/benchmarks.md). Cargo adds these flags to .cargo/config.toml's
    # (+simd128). The folder's name is the one this toolchain (cargo 1.95) gives crates.io; where
    # a cargo names it otherwise, the flag matches nothing and the module is 10.7 kB larger.
    export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="--remap-path-prefix=${CARGO_HOME:-$HOME/.cargo}/registry/src/index.crates.io-1949cf8c6b5b557f/="
    if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
        echo "== installing the wasm32-unknown-unknown target"
        rustup target add wasm32-unknown-unknown
    fi
}

# The wasm-bindgen version pinned in Cargo.lock.
wasm_bindgen_version() {
    awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock
}

setup_wasm_tools() {
    export PATH="$HOME/.cargo/bin:$PATH"
    local want
    want=$(wasm_bindgen_version)
    if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$want" ]; then
        # wasm-pack cannot download it here; it uses the one on PATH when the versions agree.
        # (--locked fails for this crate on these machines.) About 10 minutes on 2 cores.
        echo "== installing wasm-bindgen-cli $want"
        cargo install wasm-bindgen-cli --version "$want"
    fi
    if ! command -v wasm-pack >/dev/null 2>&1; then
        echo "== installing wasm-pack"
        cargo install wasm-pack
    fi
}

build_pkg() {
    # pkg/ as the npm package: wasm-pack (+simd128 from .cargo/config.toml, without wasm-pack's
    # own wasm-opt: Debian's binaryen breaks the module), then npm's binaryen wasm-opt, cached
    # (scripts/wasm-opt.sh), the golden-digest check, README, LICENSE, the Node entry, policies.
    "$(dirname "${BASH_SOURCE[0]}")/package.sh"
}

setup_chromium() {
    local chromium="${CHROMIUM:-/usr/bin/chromium}"
    if [ -x "$chromium" ]; then
        return
    fi
    if [ -n "${CHROMIUM:-}" ] || ! command -v apt-get >/dev/null 2>&1; then
        echo "Chromium is missing at $chromium: install Chromium (or Chrome) by hand and point" >&2
        echo "CHROMIUM at its binary; the browser tests drive it headless with playwright-core" >&2
        exit 1
    fi
    echo "== installing Debian's chromium"
    as_root apt-get update
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
}

setup_node_packages() {
    if ! command -v node >/dev/null 2>&1; then
        echo "node is missing: install Node.js 20 or newer with npm (Debian: apt-get install nodejs npm)" >&2
        exit 1
    fi
    if [ ! -d tests/node_modules/playwright-core ] || [ tests/package-lock.json -nt tests/node_modules/.package-lock.json ]; then
        echo "== installing the test's npm packages"
        (cd tests && npm ci --no-audit --no-fund)
    fi
}
