#!/usr/bin/env bash
# Install what is needed, then run the main job. Until the paper's mission exists, the main
# job is a dive from air to water with every controller, reported on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
for controller in pid backstepping robust; do
    .venv/bin/huauv dive --controller "$controller" --out results/dive --quiet
done
