#!/usr/bin/env bash
# Build the wheel, install it (not editable) into a fresh virtual environment, and run from a
# directory outside the checkout: a scenario, a short mission, a Gymnasium environment, with
# the plugin built on first use into an empty cache. Exits non-zero at the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
quietly() {  # the command's output only if it fails
    "$@" >"$tmp/out.log" 2>&1 || { cat "$tmp/out.log"; return 1; }
}
mkdir "$tmp/src"  # built from a copy, so that the checkout gains no build/ folder
git ls-files -co --exclude-standard -z | xargs -0 cp --parents -t "$tmp/src"
quietly "$PYTHON" -m pip wheel -q --disable-pip-version-check --no-deps -w "$tmp/dist" "$tmp/src"
"$PYTHON" -m venv "$tmp/venv"
quietly "$tmp/venv/bin/python" -m pip install -q --disable-pip-version-check \
    -c requirements.lock "$tmp"/dist/huauv_mj-*.whl
mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
export HUAUV_NATIVE_CACHE="$tmp/cache" MUJOCO_GL="${MUJOCO_GL:-osmesa}"
"$tmp/venv/bin/huauv" run hover-air --controller robust --duration 5 --out runs
"$tmp/venv/bin/huauv" mission --duration 60 --out mission --quiet >/dev/null
"$tmp/venv/bin/python" - <<'PY'
import gymnasium
import huauv_mj.gym  # noqa: F401 - registers the IDs

env = gymnasium.make("huauv/HoverAir-v0")
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
print(f"wheel: HoverAir-v0 steps: reward {reward:.3f}, distance {info['distance']:.3f} m")
import huauv_mj
assert "site-packages" in huauv_mj.__file__, huauv_mj.__file__  # the wheel, not the checkout
PY
ls "$tmp"/cache/huauv_*.so >/dev/null  # the plugin, built on first use
test -f runs/hover-air_robust.npz && test -f mission/metrics.csv
echo "wheel: installed outside the checkout; run, mission, gymnasium.make and the plugin build work"
