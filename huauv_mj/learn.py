"""``huauv suite train``: Stable-Baselines3 PPO or SAC on a huauv task, resumable.

Needs the ``[rl]`` extra (stable-baselines3 and torch). The learner sees the Gymnasium
environment of :mod:`huauv_mj.gym` (for PPO, :data:`PPO_ENVS` of them in a
``DummyVecEnv``); torch runs on :data:`TORCH_THREADS` CPU thread(s). ``DIR`` receives:

* ``checkpoints/step_<N>.zip`` every :data:`CHECKPOINT_EVERY` steps (a rerun with more
  ``--steps`` continues from the latest; with as many or fewer it only rewrites the outputs);
* ``curve.csv``: one row per finished training episode (``timesteps``, ``return``,
  ``length``, ``wall_s``), from SB3's Monitor;
* ``policy.zip`` (the final policy) and ``run.json`` (task, algorithm, seed, steps, wall time,
  the command), written atomically.

Hyperparameters are SB3's defaults except those in :data:`HYPERPARAMETERS` (stated, not
searched). The seed seeds SB3 (``seed=``: torch, numpy, the action noise) and the
environments (``reset(seed=seed + i)`` for environment i).
"""

from __future__ import annotations

import csv
import json
import shutil
import sys
import time
from pathlib import Path

from huauv_mj.log import atomic_write
from huauv_mj.params import ParameterError

__all__ = ["ALGORITHMS", "HYPERPARAMETERS", "load_policy", "train"]

ALGORITHMS = ("ppo", "sac")
PPO_ENVS = 8
TORCH_THREADS = 1
CHECKPOINT_EVERY = 100_000
HYPERPARAMETERS = {
    "ppo": {"n_steps": 512, "batch_size": 256, "gamma": 0.99, "learning_rate": 3e-4},
    "sac": {"gamma": 0.99, "learning_rate": 3e-4, "buffer_size": 300_000},
}


def _sb3():  # noqa: ANN202
    # torch's optional GPU compiler, triton, segfaults on import in a process that has
    # loaded mujoco (their bundled libraries clash); the CPU learners never need it, and
    # torch treats a module that cannot be imported as absent
    sys.modules.setdefault("triton", None)  # type: ignore[arg-type]
    try:
        import stable_baselines3
        import torch
    except ImportError as exc:
        raise ParameterError(
            f"training needs the [rl] extra (pip install 'huauv-mj[rl]'): {exc}"
        ) from None
    torch.set_num_threads(TORCH_THREADS)
    return stable_baselines3


def _envs(task: str, algo: str, seed: int, monitor: Path, start: int):  # noqa: ANN202
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from huauv_mj.gym import HuauvEnv

    n = PPO_ENVS if algo == "ppo" else 1

    def make(i: int):  # noqa: ANN202
        def build():  # noqa: ANN202
            env = Monitor(HuauvEnv(task), str(monitor / f"from{start:010d}_env{i}"))
            env.reset(seed=seed + i)
            return env

        return build

    venv = DummyVecEnv([make(i) for i in range(n)])
    venv.seed(seed)
    return venv


def _latest(checkpoints: Path) -> tuple[int, Path] | None:
    found = sorted((int(p.stem.split("_")[1]), p) for p in checkpoints.glob("step_*.zip"))
    return found[-1] if found else None


def _curve(monitor: Path) -> list[dict]:
    """The Monitor files' episodes: per training run (a resume starts another), merged in
    time order, with cumulative timesteps and wall time."""
    runs: dict[int, list[dict]] = {}
    for f in monitor.glob("from*_env*.monitor.csv"):
        start = int(f.name[4:14])
        lines = f.read_text().splitlines()[1:]  # the first line is Monitor's JSON header
        runs.setdefault(start, []).extend(csv.DictReader(lines))
    out, steps, wall = [], 0, 0.0
    for start in sorted(runs):
        rows = sorted(runs[start], key=lambda r: float(r["t"]))
        base = wall
        for r in rows:
            steps += int(r["l"])
            wall = base + float(r["t"])
            out.append({"timesteps": steps, "return": float(r["r"]), "length": int(r["l"]),
                        "wall_s": wall})  # fmt: skip
    return out


def train(
    task: str,
    algo: str,
    steps: int,
    seed: int,
    out: str | Path,
    progress: bool = True,
    command: str = "",
) -> Path:
    """Train ``algo`` on ``task`` for ``steps`` environment steps in all; ``DIR/policy.zip``."""
    from huauv_mj import suite
    from huauv_mj.experiments import check_writable

    if task not in suite.SUITE:
        raise ParameterError(f"unknown task {task!r}; valid names: {', '.join(suite.SUITE)}")
    if algo not in ALGORITHMS:
        raise ParameterError(f"unknown algorithm {algo!r}; valid: {', '.join(ALGORITHMS)}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ParameterError(f"steps must be an integer >= 1, got {steps!r}")
    path = check_writable(out)
    sb3 = _sb3()
    from stable_baselines3.common.callbacks import CheckpointCallback

    cls = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]
    checkpoints, monitor = path / "checkpoints", path / "monitor"
    checkpoints.mkdir(exist_ok=True)
    monitor.mkdir(exist_ok=True)
    latest = _latest(checkpoints)
    began = time.perf_counter()
    done = latest[0] if latest else 0
    if latest is None:
        shutil.rmtree(monitor)
        monitor.mkdir()
    env = _envs(task, algo, seed + done, monitor, done)
    if latest is not None:
        model = cls.load(latest[1], env=env, device="cpu")
    else:
        model = cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0,
                    **HYPERPARAMETERS[algo])  # fmt: skip
    remaining = steps - model.num_timesteps
    if remaining > 0:
        every = max(CHECKPOINT_EVERY // env.num_envs, 1)
        saver = CheckpointCallback(every, str(checkpoints), name_prefix="step")
        model.learn(remaining, callback=saver, reset_num_timesteps=latest is None,
                    progress_bar=progress and sys.stderr.isatty())  # fmt: skip
        model.save(checkpoints / f"step_{model.num_timesteps}.zip")
    wall = time.perf_counter() - began
    env.close()
    tmp = path / "policy.tmp.zip"
    model.save(tmp)
    tmp.replace(path / "policy.zip")
    curve = _curve(monitor)
    buf = ["timesteps,return,length,wall_s"] + [
        f"{r['timesteps']},{r['return']:.6g},{r['length']},{r['wall_s']:.3f}" for r in curve
    ]
    atomic_write(path / "curve.csv", lambda f: f.write(("\n".join(buf) + "\n").encode()))
    previous = {}
    if (path / "run.json").exists():
        previous = json.loads((path / "run.json").read_text())
    meta = {"task": task, "algo": algo, "seed": seed, "steps": int(model.num_timesteps),
            "wall_s": round(previous.get("wall_s", 0.0) + wall, 1), "command": command,
            "hyperparameters": HYPERPARAMETERS[algo], "torch_threads": TORCH_THREADS}  # fmt: skip
    atomic_write(path / "run.json", lambda f: f.write(json.dumps(meta, indent=1).encode()))
    return path / "policy.zip"


def load_policy(path: str | Path, task: str):  # noqa: ANN201
    """The SB3 policy at ``path``, checked against ``task``'s observation and action spaces
    (ParameterError naming both if it was trained for another task)."""
    sb3 = _sb3()
    from stable_baselines3.common.base_class import BaseAlgorithm

    from huauv_mj.gym import HuauvEnv

    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"no policy file at {str(path)!r}")
    algo = "sac" if "sac" in path.stem.lower() else "ppo"
    cls: type[BaseAlgorithm] = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]
    try:
        model = cls.load(path, device="cpu")
    except (ValueError, KeyError):
        model = ({"ppo": sb3.SAC, "sac": sb3.PPO}[algo]).load(path, device="cpu")
    env = HuauvEnv(task)
    try:
        if model.observation_space != env.observation_space:
            raise ParameterError(
                f"the policy {str(path)!r} was trained for another task: its observation space "
                f"{model.observation_space} is not {task}'s {env.observation_space}"
            )
    finally:
        env.close()
    return model
