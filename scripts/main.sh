#!/usr/bin/env bash
# Install what is needed, then run the main job: the paper's figure 8 and 3000 s mission with
# every controller, in parallel (logs, metrics.csv/.md and plots in results/mission/), then
# the clips (huauv_mj/pictures/clips.py: OSMesa renders at 1280x720, 30 fps, of the dive, the
# takeoff, PID | robust on the takeoff, and a hover in waves; a still of each) in
# results/renders/. Everything it makes is under results/; `huauv clips --out renders`
# refreshes the committed clips.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
.venv/bin/huauv mission --out results/mission "$@"
.venv/bin/huauv clips --out results/renders
