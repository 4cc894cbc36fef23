#!/usr/bin/env bash
# Sets up what is missing and runs pushwork's main job. Until the browser lab lands, that is the
# native benchmark: env speed against bare rapier, allocations per step, and a 1M-step soak.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
setup_rust
cargo build --locked --release -p pushwork
exec ./target/release/pushwork bench "$@"
