#!/usr/bin/env bash
# Install everything huauv-mj needs on a fresh Debian machine: libosmesa6 (offscreen
# rendering), gcc (the huauv.fluid plugin and the control-rate divider are built with it on
# first use), xvfb, libx11-6 and libxtst6 (a virtual display, with key presses, for the
# viewer tests), a virtual environment in .venv,
# the exact versions of requirements.lock (with the test, ray and rl extras; rl:
# stable-baselines3 and torch, about 3 GB of wheels with the CUDA libraries PyPI's torch
# brings), and the package itself, editable.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON="${PYTHON:-python3}"
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "setup: huauv-mj needs Python >= 3.11 (found $("$PYTHON" --version 2>&1))" >&2
    exit 1
fi

MISSING=""
# ldconfig lives in /sbin, which a user's PATH may lack
ldconfig() { command ldconfig "$@" 2>/dev/null || /sbin/ldconfig "$@"; }
ldconfig -p 2>/dev/null | grep -q 'libOSMesa\.so' || MISSING="$MISSING libosmesa6"
command -v gcc >/dev/null || command -v cc >/dev/null || MISSING="$MISSING gcc"
command -v Xvfb >/dev/null || MISSING="$MISSING xvfb"
# the viewer test's screenshots and key presses: Xlib and its XTest extension
ldconfig -p 2>/dev/null | grep -q 'libX11\.so\.6' || MISSING="$MISSING libx11-6"
ldconfig -p 2>/dev/null | grep -q 'libXtst\.so\.6' || MISSING="$MISSING libxtst6"
if [ -n "$MISSING" ]; then
    SUDO=""
    if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
    echo "setup: installing$MISSING (Debian)" >&2
    $SUDO apt-get update -qq
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $MISSING >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
pip_quietly() {  # pip's build warnings only if it fails
    .venv/bin/python -m pip install -q --disable-pip-version-check "$@" >"$log" 2>&1 \
        || { cat "$log" >&2; exit 1; }
}
pip_quietly --upgrade pip
pip_quietly -r requirements.lock
pip_quietly --no-deps -e .
echo "setup: ready (.venv)" >&2
