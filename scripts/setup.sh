# Shared install steps of run.sh and test.sh (sourced). Each step is skipped when already done.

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
