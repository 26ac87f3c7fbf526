#!/usr/bin/env bash
# Install what is needed, then run the default test suite (slow tests excluded).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
.venv/bin/python -m pytest -m "not slow" -q "$@"
