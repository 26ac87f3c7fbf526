#!/usr/bin/env bash
# Install what is needed, then run the main job: the paper's figure 8 and 3000 s mission with
# every controller, in parallel, writing logs, metrics.csv/.md and plots to results/mission/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
.venv/bin/huauv mission --out results/mission "$@"
# the clips in renders/ (huauv_mj/pictures/clips.py): offscreen OSMesa renders at 1280x720, 30 fps,
# of the dive, the takeoff, PID | robust on the takeoff, and a hover in waves; a still of each
.venv/bin/huauv clips --out renders
