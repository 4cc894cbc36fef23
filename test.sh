#!/usr/bin/env bash
# Runs the tests of pushwork, installing what is missing first (scripts/setup.sh: the wasm32
# target, wasm-bindgen-cli, wasm-pack, Debian's chromium, the npm packages with binaryen and
# TypeScript, the Python venv with Ray). Every prerequisite is installed, so a test that finds one
# missing fails (PUSHWORK_NO_SKIP=1) instead of skipping.
#
#   ./test.sh            every stage, in this order (what CI runs: .ci/run)
#   ./test.sh STAGE...   only these stages:
#     rust    cargo fmt --check, clippy (native), cargo test (the crate: no Python needed)
#     wasm    clippy and build for wasm32, wasm-pack test --node, pkg/ (scripts/package.sh), the JS
#             boundary under random values, the npm package, the README's JS, the embed page, the
#             lab's model and URL (Node)
#     web     the static site (dist/ served alone) and the lab end to end in headless Chromium
#             (builds pkg/ too)
#     python  clippy of the extension, the maturin wheel, pytest on python/tests (Gymnasium, the
#             vector env, training, the Ray grid)
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
export PUSHWORK_NO_SKIP=1

STAGES=(rust wasm web python)
if [ $# -eq 0 ]; then
    set -- "${STAGES[@]}"
fi
for stage in "$@"; do
    case " ${STAGES[*]} " in
        *" $stage "*) ;;
        *)
            echo "test.sh: unknown stage \`$stage\`; the stages are: ${STAGES[*]}" >&2
            exit 2
            ;;
    esac
done

stage_rust() {
    setup_rust
    echo "== cargo fmt --check"
    cargo fmt --all --check
    echo "== cargo clippy"
    cargo clippy --all-targets --locked -- -D warnings
    echo "== cargo test"
    cargo test --locked
}

stage_wasm() {
    setup_rust
    setup_wasm_tools
    # The embed page's tests (embed.test.mjs) drive Chromium.
    setup_chromium
    setup_node_packages
    echo "== clippy for wasm32 (the facade)"
    cargo clippy --locked --target wasm32-unknown-unknown -p pushwork --lib --tests --release -- -D warnings
    echo "== wasm32 build of the core"
    cargo build --locked --target wasm32-unknown-unknown -p pushwork --lib
    echo "== wasm-pack test --node"
    wasm-pack test --node crate --release
    build_pkg
    echo "== the JS boundary under random values, the npm package, the README's JS, the embed page, the lab's model and URL"
    (cd tests && node --test boundary.test.mjs package.test.mjs prerequisite.test.mjs readme.test.mjs embed.test.mjs lab.test.mjs url.test.mjs)
}

stage_web() {
    setup_rust
    setup_wasm_tools
    setup_chromium
    setup_node_packages
    build_pkg
    echo "== the static site (dist/ served alone)"
    SKIP_PACKAGE=1 scripts/static-site.sh
    (cd tests && node --test static.test.mjs)
    echo "== end to end in headless Chromium"
    (cd tests && node --test e2e.test.mjs)
}

stage_python() {
    setup_rust
    echo "== the Python package (clippy, the maturin wheel, Gymnasium, the Ray grid)"
    scripts/test-python.sh
}

for stage in "$@"; do
    "stage_$stage"
done
