#!/usr/bin/env bash
# Runs every test of pushwork: formatting, lints, the wasm32 build, the Rust tests, the wasm
# facade under Node, the npm package, the static site, the browser lab end to end in headless
# Chromium, and the Python package. Installs what is missing first (wasm32 target,
# wasm-bindgen-cli, wasm-pack, chromium, the npm packages with binaryen, the Python venv).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
setup_rust
setup_wasm_tools
setup_chromium
setup_node_packages

echo "== cargo fmt --check"
cargo fmt --all --check
echo "== cargo clippy"
cargo clippy --all-targets --locked -- -D warnings
echo "== clippy for wasm32 (the facade)"
cargo clippy --locked --target wasm32-unknown-unknown -p pushwork --lib --tests --release -- -D warnings
echo "== wasm32 build of the core"
cargo build --locked --target wasm32-unknown-unknown -p pushwork --lib
echo "== cargo test"
cargo test --locked
echo "== wasm-pack test --node"
wasm-pack test --node crate --release
build_pkg
echo "== the JS boundary under random values, the npm package, the README's JS, the embed page, the lab's model and URL"
(cd tests && node --test boundary.test.mjs package.test.mjs readme.test.mjs embed.test.mjs lab.test.mjs url.test.mjs)
echo "== the static site (dist/ served alone)"
SKIP_PACKAGE=1 scripts/static-site.sh
(cd tests && node --test static.test.mjs)
echo "== end to end in headless Chromium"
(cd tests && node --test e2e.test.mjs)
echo "== the Python package (maturin wheel, Gymnasium, the Ray grid)"
scripts/test-python.sh
