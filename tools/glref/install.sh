#!/usr/bin/env bash
# Installs what tools/glref needs: a C compiler and Debian's Mesa OSMesa (llvmpipe, no GPU), so
# that tests/glref.rs can compare the core with a conformant OpenGL rasterizer.
# Idempotent and quiet: does nothing when the header and library are already there. Needs root
# (CI runs as root) or sudo for apt-get.
set -euo pipefail

have() {
    [ -f /usr/include/GL/osmesa.h ] &&
        { ldconfig -p 2>/dev/null | grep 'libOSMesa\.so ' >/dev/null; } &&
        command -v "${CC:-cc}" >/dev/null 2>&1
}

if have; then
    exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
    SUDO=()
elif command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
else
    echo "tools/glref/install.sh: need root (or sudo) to apt-get install libosmesa6-dev gcc" >&2
    exit 1
fi

export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# apt's chatter goes to the log, shown only if a step fails.
if ! { "${SUDO[@]}" apt-get update -qq &&
    "${SUDO[@]}" apt-get install -y -qq --no-install-recommends libosmesa6-dev gcc libc6-dev; } >"$log" 2>&1; then
    cat "$log" >&2
    echo "tools/glref/install.sh: apt-get failed installing libosmesa6-dev gcc libc6-dev" >&2
    exit 1
fi

if ! have; then
    echo "tools/glref/install.sh: libosmesa6-dev installed but GL/osmesa.h, libOSMesa.so or ${CC:-cc} is still missing" >&2
    exit 1
fi
