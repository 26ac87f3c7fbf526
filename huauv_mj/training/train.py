"""``huauv suite train``: Stable-Baselines3 PPO or SAC on a huauv task, resumable.

Needs the ``[rl]`` extra (stable-baselines3 and torch). The learner sees the Gymnasium
environment of :mod:`huauv_mj.gym` (for PPO, :data:`PPO_ENVS` of them in a
``DummyVecEnv``) and trains on the task's reward plus the dense bonus of
:mod:`huauv_mj.training.bonus`; every return it is scored on (the curve, ``eval_return_5``) is
the task's alone. torch runs on :data:`TORCH_THREADS` CPU thread(s). ``DIR`` receives:

* ``checkpoints/step_<N>.zip`` every :data:`CHECKPOINT_EVERY` steps, with the VecNormalize
  statistics beside it (a rerun with more ``--steps`` continues from the latest complete
  one; with as many or fewer it only rewrites the outputs; a rerun with another task or
  algorithm is refused). SAC's replay buffer is not checkpointed (about 100 MB): a resumed
  SAC starts its buffer afresh;
* ``curve.csv``: one row per finished training episode (``timesteps``, ``return``,
  ``length``, ``wall_s``), from SB3's Monitor;
* ``curve.png``: the return of each training episode (light) and its running mean over 50
  episodes, against timesteps (a training episode ends early when the vehicle flips or
  leaves the world, so its return is at most that of the full-length evaluation episode);
* ``policy.zip`` (the final policy, its observation normalisation folded in:
  :mod:`huauv_mj.training.folding`) and ``run.json`` (task, algorithm, seed, steps, wall time,
  the command, and ``eval_return_5``: the mean return of the deterministic policy over the
  dm_control task's seeds 0-4, as ``huauv suite bench`` scores it), written atomically.

Hyperparameters are SB3's defaults except those in :data:`HYPERPARAMETERS` (stated, not
searched, but for PPO's gamma: 0.995 against 0.99 on hover_water, the README says how they
did); the training bonus's form was chosen among four tried on hover_air with these
hyperparameters but gamma 0.99, on the observation before its body-frame fields
(:mod:`huauv_mj.training.bonus` says which and how they did).
The seed seeds SB3 (``seed=``: torch, numpy, the action noise) and the
environments (``reset(seed=seed + i)`` for environment i).
"""

from __future__ import annotations

import json
import shutil
import sys
import time
import zipfile
from pathlib import Path
from typing import Any

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.files import atomic_write
from huauv_mj.training import curve as learn_curve
from huauv_mj.training.baselines import ACTION_FILE, TASK_FILE, TORCH_THREADS, from_file, sb3

__all__ = ["ALGORITHMS", "HYPERPARAMETERS", "VEC_ENVS", "quiet", "train", "vec_envs"]

ALGORITHMS = ("ppo", "sac")
PPO_ENVS = 8
CHECKPOINT_EVERY = 100_000
NORMALIZE = {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0}  # SB3's VecNormalize
HYPERPARAMETERS = {
    "ppo": {
        "n_steps": 512,
        "batch_size": 256,
        "gamma": 0.995,  # 0.99 did not learn hover_water (a 1 s horizon for 2-3 s moves)
        "learning_rate": 3e-4,
        "policy_kwargs": {"log_std_init": -1.0, "net_arch": [128, 128]},
    },
    "sac": {
        "gamma": 0.99,
        "learning_rate": 3e-4,
        "buffer_size": 300_000,
        "train_freq": 4,
        "gradient_steps": 1,
        "policy_kwargs": {"net_arch": [128, 128]},
    },
}


VEC_ENVS = ("batch", "dummy")  # the batch vector env (default), or SB3's DummyVecEnv


def vec_envs(task: str, algo: str, seed: int, monitor: Path, start: int, stats: Path | None,
             gamma: float, vec: str = "batch", action: str = "rotors",
             residual_law: str = "robust"):  # fmt: skip
    """The learner's environments: PPO's eight (SAC's one) ``Bonus(Monitor(HuauvEnv))``,
    seeded ``seed + i``, their Monitor files under ``monitor``, on the batch vector env or
    DummyVecEnv (``vec``), under VecNormalize (from the checkpoint's ``stats`` on resume)."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from huauv_mj.gym import HuauvEnv
    from huauv_mj.training.bonus import Bonus

    n = PPO_ENVS if algo == "ppo" else 1

    def make(i: int):
        def build():
            # Monitor records the task's reward; the learner gets the bonus on top
            base = HuauvEnv(task, action=action, residual_law=residual_law)
            env = Bonus(Monitor(base, str(monitor / f"from{start:010d}_env{i}")))
            env.reset(seed=seed + i)
            return env

        return build

    if vec == "batch":  # the same environments, stepped together on mujoco.batch
        from huauv_mj.training.batch_vec import BatchVecEnv

        venv = BatchVecEnv(task, n, monitor=str(monitor / f"from{start:010d}_env"),
                           action=action, residual_law=residual_law)  # fmt: skip
    else:
        venv = DummyVecEnv([make(i) for i in range(n)])
    venv.seed(seed)
    if stats is not None:  # resuming: the running statistics go on from the checkpoint's
        return VecNormalize.load(str(stats), venv)
    return VecNormalize(venv, gamma=gamma, **NORMALIZE)


def _owned(path: Path, resuming: bool, task: str, algo: str, gamma: float | None,
           action: str = "rotors") -> dict:  # fmt: skip
    """The hyperparameters of the run in ``path``, recorded in its ``training.json``: a
    resumed run keeps its gamma (another is refused), and must be of the same task,
    algorithm and training reward (a run from before the bonus trained on the task's alone)."""
    from huauv_mj.gym.env import observation_size
    from huauv_mj.training.bonus import DESCRIPTION

    size_now = observation_size(task)
    own = path / "training.json"
    default = HYPERPARAMETERS[algo]["gamma"]
    if resuming and own.exists():
        was = json.loads(own.read_text())
        if (was["task"], was["algo"]) != (task, algo):
            raise ParameterError(
                f"--out {str(path)!r} holds a {was['algo']} run on {was['task']!r}, not "
                f"{algo} on {task!r}: give another directory"
            )
        if was.get("action", "rotors") != action:
            raise ParameterError(
                f"--out {str(path)!r} holds a run in the action space "
                f"{was.get('action', 'rotors')!r}, not {action!r}: give another directory"
            )
        kept = was.get("gamma", default)
        if gamma is not None and gamma != kept:
            raise ParameterError(
                f"--out {str(path)!r} holds a run with gamma {kept}, not {gamma}: give "
                "another directory"
            )
        gamma = kept
        size = was.get("observation", 22)  # a run that records no size observed 22 values
        if size != size_now:
            raise ParameterError(
                f"--out {str(path)!r} holds a run on a {size}-value observation (an older "
                f"version's), not this version's {size_now}: give another directory"
            )
        reward = was.get("training_reward", "task")
        if reward != DESCRIPTION:
            raise ParameterError(
                f"--out {str(path)!r} holds a run trained on the reward {reward!r}, not "
                f"{DESCRIPTION!r}: give another directory"
            )
    hyper = {**HYPERPARAMETERS[algo], "gamma": default if gamma is None else gamma}
    owned = {"task": task, "algo": algo, "gamma": hyper["gamma"], "training_reward": DESCRIPTION,
             "observation": size_now, "action": action}  # fmt: skip
    atomic_write(own, lambda f: f.write(json.dumps(owned).encode()))
    return hyper


def _latest(checkpoints: Path) -> tuple[int, Path] | None:
    """The newest checkpoint that has its VecNormalize statistics beside it (a run killed
    between the two files resumes from the one before)."""
    found = sorted((int(p.stem.split("_")[1]), p) for p in checkpoints.glob("step_*.zip"))
    whole = [
        (n, p) for n, p in found if (checkpoints / f"step_vecnormalize_{n}_steps.pkl").exists()
    ]
    return whole[-1] if whole else None


def quiet(model: Any) -> Any:
    """``model`` with Stable-Baselines3's logger writing nowhere (its values still kept): left
    to itself, each ``learn`` at ``verbose=0`` makes an empty ``SB3-<time>`` folder in the
    temporary directory."""
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(None, []))
    return model


def train(
    task: str,
    algo: str,
    steps: int,
    seed: int,
    out: str | Path,
    progress: bool = True,
    command: str = "",
    gamma: float | None = None,
    vec: str = "batch",
    action: str = "rotors",
    residual_law: str = "robust",
) -> Path:
    """Train ``algo`` on ``task`` for ``steps`` environment steps in all; ``DIR/policy.zip``.

    ``gamma`` replaces the discount of :data:`HYPERPARAMETERS` (the learner's and
    VecNormalize's); a resumed run keeps the one it was started with. ``vec`` steps the
    environments on the batch vector env (:mod:`huauv_mj.training.batch_vec`) or SB3's
    DummyVecEnv ("dummy"): the same trajectories. ``action`` is the tasks' action space
    (:mod:`huauv_mj.suite.actions`), recorded in the policy file."""
    from huauv_mj import suite
    from huauv_mj.experiments.runs import check_writable
    from huauv_mj.training.bonus import DESCRIPTION

    if task not in suite.SUITE:
        raise ParameterError(f"unknown task {task!r}; valid names: {', '.join(suite.SUITE)}")
    if algo not in ALGORITHMS:
        raise ParameterError(f"unknown algorithm {algo!r}; valid: {', '.join(ALGORITHMS)}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ParameterError(f"steps must be an integer >= 1, got {steps!r}")
    if gamma is not None and not 0.0 < gamma < 1.0:
        raise ParameterError(f"gamma must lie in (0, 1), got {gamma!r}")
    if vec not in VEC_ENVS:
        raise ParameterError(f"unknown vector env {vec!r}; valid: {', '.join(VEC_ENVS)}")
    from huauv_mj.suite.actions import check_action

    check_action(action, residual_law)
    path = check_writable(out)
    lib = sb3()
    from stable_baselines3.common.callbacks import CheckpointCallback

    cls = {"ppo": lib.PPO, "sac": lib.SAC}[algo]
    checkpoints, monitor = path / "checkpoints", path / "monitor"
    checkpoints.mkdir(exist_ok=True)
    monitor.mkdir(exist_ok=True)
    latest = _latest(checkpoints)
    hyper = _owned(path, latest is not None, task, algo, gamma, action)
    began = time.perf_counter()
    done = latest[0] if latest else 0
    if latest is None:
        shutil.rmtree(monitor)
        monitor.mkdir()
    stats = checkpoints / f"step_vecnormalize_{done}_steps.pkl" if latest else None
    env = vec_envs(task, algo, seed + done, monitor, done, stats, hyper["gamma"], vec, action,
                   residual_law)  # fmt: skip
    if latest is not None:
        model = quiet(cls.load(latest[1], env=env, device="cpu"))
    else:
        model = quiet(cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **hyper))
    remaining = steps - model.num_timesteps
    if remaining > 0:
        every = max(CHECKPOINT_EVERY // env.num_envs, 1)
        saver = CheckpointCallback(every, str(checkpoints), name_prefix="step",
                                   save_vecnormalize=True)  # fmt: skip
        model.learn(remaining, callback=saver, reset_num_timesteps=latest is None,
                    progress_bar=progress and sys.stderr.isatty())  # fmt: skip
        model.save(checkpoints / f"step_{model.num_timesteps}.zip")
        env.save(str(checkpoints / f"step_vecnormalize_{model.num_timesteps}_steps.pkl"))
    rms = env.obs_rms
    norm = {"mean": rms.mean.tolist(), "var": rms.var.tolist(), "clip": env.clip_obs,
            "epsilon": env.epsilon}  # fmt: skip
    wall = time.perf_counter() - began
    env.close()
    from huauv_mj.training.folding import fold

    fold(model, norm)  # PPO.load(policy.zip) alone then acts as trained
    tmp = path / "policy.tmp.zip"
    model.save(tmp)
    with zipfile.ZipFile(tmp, "a") as z:  # the task it was trained for (SB3 ignores the file)
        z.writestr(TASK_FILE, task)
        z.writestr(ACTION_FILE, action if action != "residual" else f"residual:{residual_law}")
    tmp.replace(path / "policy.zip")
    curve = learn_curve.episodes(monitor, int(model.num_timesteps))
    learn_curve.write(curve, path, f"{algo.upper()} on {task}")
    trained_for = curve[-1]["wall_s"] if curve else 0.0  # also runs that were interrupted
    from huauv_mj.suite import score

    factory = from_file(path / "policy.zip", task)
    evals = [score.episode(task, factory, s)[0] for s in range(5)]
    previous = {}
    if (path / "run.json").exists():
        previous = json.loads((path / "run.json").read_text())
    meta = {"task": task, "algo": algo, "action": action, "seed": seed,
            "steps": int(model.num_timesteps),
            "wall_s": round(max(previous.get("wall_s", 0.0) + wall, trained_for), 1),
            "command": command,
            "hyperparameters": hyper, "torch_threads": TORCH_THREADS,
            "training_reward": DESCRIPTION, "eval_return_5": sum(evals) / len(evals)}  # fmt: skip
    if action == "residual":
        meta["residual_law"] = residual_law
    if previous and previous.get("steps", 0) < meta["steps"]:  # a resumed run: what it went on from
        earlier = {k: previous.get(k) for k in ("steps", "wall_s", "command", "eval_return_5")}
        meta["earlier"] = [*previous.get("earlier", []), earlier]
    atomic_write(path / "run.json", lambda f: f.write(json.dumps(meta, indent=1).encode()))
    return path / "policy.zip"
