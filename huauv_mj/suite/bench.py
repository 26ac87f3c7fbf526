"""``huauv suite bench``: baseline returns on every task, and environment steps per second."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from huauv_mj import suite
from huauv_mj.suite.policies import POLICIES

__all__ = ["evaluate", "steps_per_second", "table"]


def _episode(task: str, policy_name: str, seed: int) -> float:
    env = suite.load(task, task_kwargs={"random": seed})
    try:
        policy = POLICIES[policy_name](env.action_spec(), seed)
        ts, total = env.reset(), 0.0
        while not ts.last():
            ts = env.step(policy(ts))
            total += ts.reward
        return total
    finally:
        env.physics.free()


def evaluate(
    tasks: Sequence[str], episodes: int, policies: Sequence[str] = tuple(POLICIES)
) -> dict[tuple[str, str], tuple[float, float]]:
    """Mean and standard deviation of the episode return over seeds 0 .. episodes-1."""
    out = {}
    for task in tasks:
        for name in policies:
            returns = [_episode(task, name, seed) for seed in range(episodes)]
            out[(task, name)] = (float(np.mean(returns)), float(np.std(returns)))
    return out


def steps_per_second(env, steps: int = 3000, seed: int = 0) -> float:  # noqa: ANN001
    """Environment steps per second under uniform random actions (resets not timed)."""
    spec = env.action_spec()
    rng = np.random.default_rng(seed)
    actions = rng.uniform(spec.minimum, spec.maximum, (steps, *spec.shape))
    env.reset()
    elapsed = 0.0
    for a in actions:
        t = time.perf_counter()
        ts = env.step(a)
        elapsed += time.perf_counter() - t
        if ts.last():
            env.reset()
    return steps / elapsed


def cartpole_steps_per_second(steps: int = 3000) -> float:
    from dm_control import suite as dm_suite

    env = dm_suite.load("cartpole", "swingup", task_kwargs={"random": 0})
    return steps_per_second(env, steps)


def table(tasks: Sequence[str], episodes: int, steps: int = 3000) -> str:
    """The Markdown tables that ``huauv suite bench`` prints."""
    scores = evaluate(tasks, episodes)
    names = list(POLICIES)
    lines = [
        f"Mean episode return ± std over {episodes} seeds (reward per step in [0, 1]):",
        "",
        "| task | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for task in tasks:
        cells = [f"{scores[(task, n)][0]:.1f} ± {scores[(task, n)][1]:.1f}" for n in names]
        lines.append(f"| {task} | " + " | ".join(cells) + " |")
    reference = cartpole_steps_per_second(steps)
    lines += [
        "",
        f"Environment steps per second (random actions; dm_control cartpole/swingup: "
        f"{reference:.0f} in the same run):",
        "",
        "| task | steps/s | ratio to cartpole |",
        "|---|---|---|",
    ]
    for task in tasks:
        env = suite.load(task, task_kwargs={"random": 0})
        rate = steps_per_second(env, steps)
        env.physics.free()
        lines.append(f"| {task} | {rate:.0f} | {rate / reference:.2f} |")
    return "\n".join(lines) + "\n"
