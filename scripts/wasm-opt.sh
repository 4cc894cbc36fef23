# binaryen's wasm-opt on the module (sourced by scripts/setup.sh and scripts/package.sh).
#
#   optimise_wasm pkg/pushwork_bg.wasm
#
# Uses npm's binaryen (tests/node_modules/binaryen, pinned in tests/package-lock.json; it runs in
# Node), never Debian's: its wasm-opt 108 produces a module that fails to load in Node 20
# (`WebAssembly.Table.set(): Argument 1 is invalid`). The output
# is cached in target/wasm-opt-cache/ under the sha256 of the input module, the flags and the
# binaryen version, so that rebuilding unchanged code skips the minutes wasm-opt takes. The result
# is validated by Node's WebAssembly before it replaces the input.
# WASM_OPT_LEVEL (default -O1) and WASM_OPT_CACHE (the cache folder) may be set.
#
# Why -O1 (measured 2026-12-15 on the same module, env steps per CPU second in Node, see
# docs/benchmarks.md): without wasm-opt 1,978,803 bytes (name section stripped) and 27.9k/21.9k
# steps/s (friction/mass); -O1 1,893,066 bytes and 27.3k/21.5k; -O3 1,871,675 bytes and
# 24.9k/19.7k; -Oz 1,844,535 bytes and 25.1k/19.9k. -O3 and -Oz cost a tenth of the speed for 1.5
# to 2.5% of size more than -O1 gives.

optimise_wasm() {
    local wasm="$1"
    local root
    root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
    local bin="$root/tests/node_modules/binaryen/bin/wasm-opt"
    if [ ! -f "$wasm" ]; then
        echo "optimise_wasm: no module at $wasm" >&2
        return 1
    fi
    if [ ! -f "$bin" ]; then
        echo "== installing the test's npm packages (binaryen's wasm-opt)"
        (cd "$root/tests" && npm ci --no-audit --no-fund) || return 1
    fi
    local flags=("${WASM_OPT_LEVEL:--O1}" --enable-simd --enable-bulk-memory --enable-sign-ext
        --enable-nontrapping-float-to-int --enable-mutable-globals)
    local version key cache out
    version="$(node -p "require('$root/tests/node_modules/binaryen/package.json').version")" || return 1
    key="$({ sha256sum "$wasm" | cut -d' ' -f1; echo "${flags[*]}"; echo "binaryen $version"; } | sha256sum | cut -d' ' -f1)"
    cache="${WASM_OPT_CACHE:-$root/target/wasm-opt-cache}"
    out="$cache/$key.wasm"
    local before
    before=$(stat -c %s "$wasm")
    if [ -f "$out" ]; then
        cp "$out" "$wasm"
        echo "== wasm-opt ${flags[0]}: cached ($before -> $(stat -c %s "$wasm") bytes)"
        return 0
    fi
    mkdir -p "$cache"
    echo "== wasm-opt ${flags[0]} (binaryen $version; a few minutes, cached by the module's sha256)"
    local start=$SECONDS
    nice -n 10 node "$bin" "${flags[@]}" "$wasm" -o "$out.tmp" || { rm -f "$out.tmp"; return 1; }
    if ! node -e "process.exit(WebAssembly.validate(require('fs').readFileSync(process.argv[1])) ? 0 : 1)" "$out.tmp"; then
        echo "optimise_wasm: wasm-opt's output does not validate" >&2
        rm -f "$out.tmp"
        return 1
    fi
    mv "$out.tmp" "$out"
    cp "$out" "$wasm"
    echo "== wasm-opt: $before -> $(stat -c %s "$wasm") bytes in $((SECONDS - start)) s"
}
