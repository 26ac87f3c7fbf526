#!/usr/bin/env bash
# Install what is needed, then run the default test suite (slow tests excluded) on two
# worker processes (pytest-xdist; -n 0 runs it in one).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
.venv/bin/python -m pytest -m "not slow" -q -n 2 "$@"
