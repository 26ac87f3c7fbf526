#!/usr/bin/env bash
# Remake requirements.lock: the newest versions the package's ranges admit (with the test,
# ray and rl extras), resolved in a fresh virtual environment, frozen exactly.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install -q --disable-pip-version-check ".[test,ray,rl]"
{
    sed -n '1,3p' requirements.lock
    "$tmp/venv/bin/python" -m pip freeze --exclude-editable | grep -v '^huauv'
} > "$tmp/lock"
mv "$tmp/lock" requirements.lock
echo "lock: requirements.lock remade; run the checks of scripts/newer.sh to see what changed" >&2
