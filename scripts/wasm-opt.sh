# binaryen's wasm-opt on the module (sourced by scripts/setup.sh and scripts/package.sh).
#
#   optimise_wasm pkg/pushwork_bg.wasm
#
# First scripts/wasm-snip.mjs removes the code of rapier's soft bodies, multibody joints and voxel
# shapes, which the world never creates (421 kB; WASM_SNIP=0 keeps it, e.g. to measure it).
# It needs the module's name section and pkg/'s JS glue beside the module, as wasm-pack leaves them.
# Uses npm's binaryen (tests/node_modules/binaryen, pinned in tests/package-lock.json; it runs in
# Node), never Debian's: its wasm-opt 108 produces a module that fails to load. The output
# is cached in target/wasm-opt-cache/ under the sha256 of the input module, the flags, the
# binaryen version and scripts/wasm-snip.mjs, so that rebuilding unchanged code skips the minutes
# wasm-snip and wasm-opt take. The result
# is validated by Node's WebAssembly before it replaces the input.
# WASM_OPT_LEVEL (default -O1), WASM_OPT_PASSES (the passes after it, below) and WASM_OPT_CACHE
# (the cache folder) may be set.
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
    # After the level, passes that fold repeated code (functions alike but for constants, identical
    # functions, dead arguments, identical tails): 20,356 bytes less with the speed and the digests
    # unchanged (docs/benchmarks.md, 2026-12-25). WASM_OPT_PASSES= (empty) leaves them out.
    local passes
    read -r -a passes <<< "${WASM_OPT_PASSES---merge-similar-functions --duplicate-function-elimination --dae-optimizing --code-folding}"
    local flags=("${WASM_OPT_LEVEL:--O1}" "${passes[@]}" --enable-simd --enable-bulk-memory --enable-sign-ext
        --enable-nontrapping-float-to-int --enable-mutable-globals)
    local version key cache out snip="${WASM_SNIP:-1}"
    version="$(node -p "require('$root/tests/node_modules/binaryen/package.json').version")" || return 1
    key="$({ sha256sum "$wasm" | cut -d' ' -f1; echo "${flags[*]}"; echo "binaryen $version"; echo "snip $snip"
        sha256sum "$root/scripts/wasm-snip.mjs" | cut -d' ' -f1; } | sha256sum | cut -d' ' -f1)"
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
    local input="$wasm"
    if [ "$snip" != 0 ]; then
        nice -n 10 node "$root/scripts/wasm-snip.mjs" "$wasm" "$out.snipped" || { rm -f "$out.snipped"; return 1; }
        input="$out.snipped"
    fi
    nice -n 10 node "$bin" "${flags[@]}" "$input" -o "$out.tmp" || { rm -f "$out.tmp" "$out.snipped"; return 1; }
    rm -f "$out.snipped"
    if ! node -e "process.exit(WebAssembly.validate(require('fs').readFileSync(process.argv[1])) ? 0 : 1)" "$out.tmp"; then
        echo "optimise_wasm: wasm-opt's output does not validate" >&2
        rm -f "$out.tmp"
        return 1
    fi
    mv "$out.tmp" "$out"
    cp "$out" "$wasm"
    echo "== wasm-opt: $before -> $(stat -c %s "$wasm") bytes in $((SECONDS - start)) s"
}
