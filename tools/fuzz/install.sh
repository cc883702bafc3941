#!/usr/bin/env bash
# Installs cargo-fuzz (from crates.io) for the bounded fuzz runs in .ci/run. Idempotent and quiet.
# The fuzz targets need the nightly toolchain that these machines carry; without it, nothing to do.
set -euo pipefail
if ! rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
    echo "tools/fuzz/install.sh: no nightly toolchain; the fuzz runs will be skipped" >&2
    exit 0
fi
if command -v cargo-fuzz >/dev/null 2>&1; then
    exit 0
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! cargo install cargo-fuzz --locked >"$log" 2>&1; then
    cat "$log" >&2
    exit 1
fi
