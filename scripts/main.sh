#!/usr/bin/env bash
# Install what is needed, then run the main job: the paper's figure 8 and 3000 s mission with
# every controller, in parallel, writing logs, metrics.csv/.md and plots to results/mission/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL="${MUJOCO_GL:-osmesa}"
.venv/bin/huauv mission --out results/mission "$@"
# the clips in renders/: offscreen OSMesa renders of the dive and the takeoff
render() { .venv/bin/huauv render "$@" --duration 12 --width 480 --height 270 --fps 24; }
render air-to-water --controller robust --out renders/dive.mp4
render water-to-air --controller robust --out renders/takeoff.mp4
render water-to-air --controller pid,robust --out renders/compare_takeoff.mp4
