#!/usr/bin/env bash
# Which documented figures change under the newest versions the package's ranges admit
# (MuJoCo first of all): a fresh virtual environment with `pip install .` (not the lock),
# then a fresh mission and the claims, each compared with its block of the docs. Prints the
# versions and the stale blocks; exits 1 if any figure changed. About six minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install -q --disable-pip-version-check --upgrade .
"$tmp/venv/bin/python" -c 'import mujoco, dm_control, numpy; print(f"newer: mujoco {mujoco.__version__}, numpy {numpy.__version__}")'
grep -E '^(mujoco|dm_control|numpy)==' requirements.lock | sed 's/^/locked: /'
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
cd "$tmp"
"$tmp/venv/bin/huauv" mission --out "$tmp/mission" --quiet >/dev/null
"$tmp/venv/bin/huauv" claims --out "$tmp/claims" >/dev/null
cd - >/dev/null
"$tmp/venv/bin/python" scripts/docs.py --check --mission "$tmp/mission" --claims "$tmp/claims" \
    && echo "newer: every documented figure is reproduced"
