# Shared install steps of run.sh and test.sh (sourced). Each step is skipped when already done,
# so a second run starts in seconds.

setup_rust() {
    if ! command -v cargo >/dev/null 2>&1; then
        echo "cargo is missing: install Rust with rustup first" >&2
        exit 1
    fi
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
    if [ ! -x /usr/bin/chromium ]; then
        echo "== installing Debian's chromium"
        apt-get update
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
    fi
}

setup_node_packages() {
    if ! command -v node >/dev/null 2>&1; then
        echo "node is missing" >&2
        exit 1
    fi
    if [ ! -d tests/node_modules/playwright-core ] || [ tests/package-lock.json -nt tests/node_modules/.package-lock.json ]; then
        echo "== installing the test's npm packages"
        (cd tests && npm ci --no-audit --no-fund)
    fi
}
