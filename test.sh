#!/usr/bin/env bash
# Runs every test of pushwork: formatting, lints, the Rust tests, and the wasm32 build.
# Installs what is missing first (the wasm32 target).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
setup_rust

echo "== cargo fmt --check"
cargo fmt --all --check
echo "== cargo clippy"
cargo clippy --all-targets --locked -- -D warnings
echo "== wasm32 build of the core"
cargo build --locked --target wasm32-unknown-unknown -p pushwork
echo "== cargo test"
cargo test --locked
