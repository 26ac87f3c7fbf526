#!/usr/bin/env bash
# Install everything huauv-mj needs on a fresh Debian machine: libosmesa6 (offscreen
# rendering), a virtual environment in .venv, and the package with its test extras.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON="${PYTHON:-python3}"
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "setup: huauv-mj needs Python >= 3.11 (found $("$PYTHON" --version 2>&1))" >&2
    exit 1
fi

if ! ldconfig -p 2>/dev/null | grep -q 'libOSMesa\.so'; then
    SUDO=""
    if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
    echo "setup: installing libosmesa6 (Debian) for offscreen rendering" >&2
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libosmesa6 >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
.venv/bin/python -m pip install -q --disable-pip-version-check -e ".[test,ray]"
echo "setup: ready (.venv)" >&2
