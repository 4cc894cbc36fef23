#!/usr/bin/env bash
# Sets up whatever is missing (wasm32 target, wasm-bindgen-cli at the version in Cargo.lock,
# wasm-pack, the npm packages with binaryen's wasm-opt), builds pkg/, and serves the browser lab
# on 127.0.0.1.
# Usage: ./run.sh [port]   (default 8000)
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
setup_rust
setup_wasm_tools
build_pkg
port="${1:-8000}"
echo "pushwork lab: http://127.0.0.1:${port}/web/"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory .
