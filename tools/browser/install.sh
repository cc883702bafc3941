#!/usr/bin/env bash
# Installs Debian's Chromium for tests/browser.rs (headless page check of the report) and
# tests/browser_serve.rs (the explorer driven over the DevTools protocol; CI sets
# SHADELAB_REQUIRE_BROWSER=1, so both fail rather than skip without it).
# Idempotent and quiet: does nothing when a Chromium is already installed. Needs root (CI is).
set -euo pipefail
if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "tools/browser/install.sh: no apt-get here; install Chromium by hand (tests/browser*.rs skip without it unless SHADELAB_REQUIRE_BROWSER=1)" >&2
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >/dev/null
apt-get install -y -qq chromium >/dev/null
command -v chromium >/dev/null
