"""Training throughput, part of ``huauv bench``: PPO as ``huauv suite train`` runs it (its
eight environments, hyperparameters, VecNormalize and training bonus), learner and
environments together, on the batch vector env and on SB3's DummyVecEnv, timed in turn in
one run. Without the ``[rl]`` extra the figures are absent."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

__all__ = ["training_rates"]


def training_rates(steps: int = 8192, task: str = "hover_air") -> dict:
    """Training steps per second with each vector env (``steps`` environment steps each,
    after one rollout of warm-up)."""
    try:
        from huauv_mj.training import baselines

        lib = baselines.sb3()
    except Exception:  # noqa: BLE001 - no [rl] extra: nothing to measure
        return {}
    from huauv_mj.training import train as learn

    out: dict = {"training_task": task, "training_steps": steps}
    hyper = dict(learn.HYPERPARAMETERS["ppo"])
    rollout = learn.PPO_ENVS * hyper["n_steps"]
    with tempfile.TemporaryDirectory() as tmp:
        for vec in ("batch", "dummy"):
            env = learn.vec_envs(task, "ppo", 0, Path(tmp), 0, None, hyper["gamma"], vec)
            model = learn.quiet(lib.PPO("MlpPolicy", env, seed=0, device="cpu", verbose=0, **hyper))
            model.learn(rollout)  # warm-up: numba, torch
            t = time.perf_counter()
            model.learn(max(steps, rollout), reset_num_timesteps=False)
            out[f"training_{vec}_steps_per_s"] = max(steps, rollout) / (time.perf_counter() - t)
            env.close()
    out["training_batch_speedup"] = (
        out["training_batch_steps_per_s"] / out["training_dummy_steps_per_s"]
    )
    return out
